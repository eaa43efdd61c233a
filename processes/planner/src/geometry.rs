//! The geometry every force-field algorithm works from: where the vehicle is relative to the
//! track ([`TrackGeometry`]) and where each obstacle is relative to the vehicle
//! ([`ObstacleGeometry`]). The fuzzy MVFF takes its inputs from here.
//!
//! # Conventions
//!
//! * World frame NED: x north, y east, z down, metres.
//! * Each leg has a right-handed path frame `(t, n_right, n_down)`: `t` along the leg,
//!   `n_right` horizontal and to the right of `t` (starboard when looking along the leg),
//!   `n_down` = `t x n_right`, perpendicular to the leg in its vertical plane and pointing
//!   downward. For a vertical leg (no horizontal direction) `n_right` is east.
//! * Cross-track components are the **vehicle's** coordinates in that frame (Fossen's path
//!   frame convention): [`TrackGeometry::cross_track_right_m`] is positive when the vehicle is
//!   to the right of the track (the track then lies to its left, looking along the leg),
//!   [`TrackGeometry::cross_track_down_m`] is positive when the vehicle is below the track.
//! * Angles relative to the vehicle are in (-pi, pi]. Horizontal angles are measured from the
//!   heading, positive to starboard (right), like yaw in NED. Vertical angles are measured in
//!   the vertical plane that contains the heading, from the nose, positive up (like pitch):
//!   0 is ahead, +pi/2 above, +-pi behind.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::input::{ObstacleInput, VehicleInput};

pub use auv_stage_config::planner::LENGTH_EPSILON_M;
/// Speeds at or below this are treated as zero (a numerical threshold, not a tunable), m/s.
pub const SPEED_EPSILON_MPS: f64 = 1e-9;

/// East, the right-hand normal of a vertical leg.
const EAST: Vector3<f64> = Vector3::new(0.0, 1.0, 0.0);
/// Down in NED.
const DOWN: Vector3<f64> = Vector3::new(0.0, 0.0, 1.0);

/// Wraps an angle into (-pi, pi].
pub use auv_vocabulary::wrap_angle_rad as wrap_angle;

/// One straight leg of the track, from one waypoint to the next, with its path frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Leg {
    start_m: Vector3<f64>,
    end_m: Vector3<f64>,
    direction: Vector3<f64>,
    length_m: f64,
    right_unit: Vector3<f64>,
    down_unit: Vector3<f64>,
}

impl Leg {
    /// The leg from `start_m` to `end_m` (NED, m); `None` if a coordinate is not finite or the
    /// two points coincide (length at most [`LENGTH_EPSILON_M`]).
    pub fn new(start_m: Vector3<f64>, end_m: Vector3<f64>) -> Option<Leg> {
        let delta = end_m - start_m;
        let length_m = delta.norm();
        if !length_m.is_finite() || length_m <= LENGTH_EPSILON_M {
            return None;
        }
        let direction = delta / length_m;
        let right_unit = DOWN
            .cross(&direction)
            .try_normalize(LENGTH_EPSILON_M)
            .unwrap_or(EAST);
        let down_unit = direction.cross(&right_unit);
        Some(Leg {
            start_m,
            end_m,
            direction,
            length_m,
            right_unit,
            down_unit,
        })
    }

    /// The start waypoint, NED, m.
    pub fn start_m(&self) -> Vector3<f64> {
        self.start_m
    }
    /// The end waypoint (the target while on this leg), NED, m.
    pub fn end_m(&self) -> Vector3<f64> {
        self.end_m
    }
    /// Unit vector `t` from start to end.
    pub fn direction(&self) -> Vector3<f64> {
        self.direction
    }
    /// Length, m.
    pub fn length_m(&self) -> f64 {
        self.length_m
    }
    /// Unit vector `n_right`: horizontal, to the right of the leg.
    pub fn right_unit(&self) -> Vector3<f64> {
        self.right_unit
    }
    /// Unit vector `n_down` = `t x n_right`: perpendicular to the leg, downward.
    pub fn down_unit(&self) -> Vector3<f64> {
        self.down_unit
    }
    /// Position of `point_m` along the leg, measured from its start, m (negative before the
    /// start, above [`length_m`](Self::length_m) past the end).
    pub fn along_track_m(&self, point_m: &Vector3<f64>) -> f64 {
        (point_m - self.start_m).dot(&self.direction)
    }
}

/// The vehicle relative to the current leg.
///
/// The closest point is the foot of the perpendicular on the leg's **line**: inside the leg
/// that is the closest point of the leg; before its start or past its end it lies on the leg's
/// extension, so that `e_p` stays perpendicular to the track as the paper defines it.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct TrackGeometry {
    /// Index of the leg: leg `i` runs from waypoint `i` to waypoint `i + 1`.
    pub leg_index: usize,
    /// Unit vector along the leg, `t`.
    pub leg_direction: Vector3<f64>,
    /// The leg's right-hand normal `n_right` (horizontal).
    pub leg_right_unit: Vector3<f64>,
    /// The leg's downward normal `n_down`.
    pub leg_down_unit: Vector3<f64>,
    /// Length of the leg, m.
    pub leg_length_m: f64,
    /// Along-track position from the leg's start, m.
    pub along_track_m: f64,
    /// Rate of `along_track_m` (speed along the track), m/s.
    pub along_track_rate_mps: f64,
    /// Foot of the perpendicular from the vehicle on the leg's line, NED, m.
    pub closest_point_m: Vector3<f64>,
    /// Cross-track error vector: from the vehicle to `closest_point_m`, perpendicular to the
    /// leg, m.
    pub cross_track_m: Vector3<f64>,
    /// Magnitude of `cross_track_m`: the shortest distance to the track line, m.
    pub cross_track_error_m: f64,
    /// Rate of `cross_track_error_m` (negative while closing on the track), m/s.
    pub cross_track_error_rate_mps: f64,
    /// Horizontal component: the vehicle's offset along `n_right`; positive when the vehicle is
    /// to the right of the track, m.
    pub cross_track_right_m: f64,
    /// Rate of `cross_track_right_m`, m/s.
    pub cross_track_right_rate_mps: f64,
    /// Vertical component: the vehicle's offset along `n_down`; positive when the vehicle is
    /// below (deeper than) the track, m.
    pub cross_track_down_m: f64,
    /// Rate of `cross_track_down_m`, m/s.
    pub cross_track_down_rate_mps: f64,
    /// Distance from the vehicle to the leg's end waypoint (the target), m.
    pub distance_to_target_m: f64,
    /// `e_a`: unit vector from the vehicle toward the target waypoint (the leg direction if the
    /// vehicle sits on the waypoint).
    pub e_a: Vector3<f64>,
    /// `e_p`: unit vector from the vehicle toward the closest point, perpendicular to the
    /// track; zero when the vehicle is on the track line.
    pub e_p: Vector3<f64>,
}

impl TrackGeometry {
    /// The geometry of `vehicle` relative to `leg` (whose index is `leg_index`).
    pub fn compute(leg_index: usize, leg: &Leg, vehicle: &VehicleInput) -> TrackGeometry {
        let p = vehicle.position_m;
        let v = vehicle.velocity_mps;
        let t = leg.direction;
        let along_track_m = leg.along_track_m(&p);
        let closest_point_m = leg.start_m + t * along_track_m;
        let cross_track_m = closest_point_m - p;
        let cross_track_error_m = cross_track_m.norm();
        let offset = -cross_track_m;
        let (e_p, cross_track_error_rate_mps) = if cross_track_error_m > LENGTH_EPSILON_M {
            (
                cross_track_m / cross_track_error_m,
                offset.dot(&v) / cross_track_error_m,
            )
        } else {
            // On the line the distance can only grow: its one-sided rate is the speed
            // across the track.
            (Vector3::zeros(), (v - t * v.dot(&t)).norm())
        };
        let to_target = leg.end_m - p;
        let distance_to_target_m = to_target.norm();
        let e_a = if distance_to_target_m > LENGTH_EPSILON_M {
            to_target / distance_to_target_m
        } else {
            t
        };
        TrackGeometry {
            leg_index,
            leg_direction: t,
            leg_right_unit: leg.right_unit,
            leg_down_unit: leg.down_unit,
            leg_length_m: leg.length_m,
            along_track_m,
            along_track_rate_mps: v.dot(&t),
            closest_point_m,
            cross_track_m,
            cross_track_error_m,
            cross_track_error_rate_mps,
            cross_track_right_m: offset.dot(&leg.right_unit),
            cross_track_right_rate_mps: v.dot(&leg.right_unit),
            cross_track_down_m: offset.dot(&leg.down_unit),
            cross_track_down_rate_mps: v.dot(&leg.down_unit),
            distance_to_target_m,
            e_a,
            e_p,
        }
    }
}

/// One obstacle relative to the vehicle: the paper's d_rel, its rate, theta_obs and phi_obs in
/// the horizontal and the vertical plane, and the repulsion direction e_r.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct ObstacleGeometry {
    /// The obstacle's track id.
    pub id: u32,
    /// The obstacle's sphere radius, m.
    pub radius_m: f64,
    /// The standard deviation of its velocity, m/s (see [`ObstacleInput::velocity_std_mps`]).
    pub velocity_std_mps: f64,
    /// Obstacle centre minus vehicle position, NED, m.
    pub relative_position_m: Vector3<f64>,
    /// Obstacle velocity minus vehicle velocity, NED, m/s.
    pub relative_velocity_mps: Vector3<f64>,
    /// d_rel: distance between the vehicle and the obstacle's centre, m.
    pub d_rel_m: f64,
    /// Delta d_rel: rate of `d_rel_m`, d/dt |p_obs - p_veh|, m/s. Negative while closing. At
    /// coincident centres it is the one-sided rate, the relative speed (the distance can only
    /// grow).
    pub d_rel_rate_mps: f64,
    /// `d_rel_m - radius_m - vehicle_radius_m`: negative means the vehicle circle meets the
    /// obstacle sphere (the paper's collision), m.
    pub clearance_m: f64,
    /// e_r: unit vector away from the obstacle (from its centre through the vehicle).
    pub e_r: Vector3<f64>,
    /// True when the centres coincide (d_rel at most [`LENGTH_EPSILON_M`]): e_r is then the
    /// leg's right-hand normal, a horizontal escape to starboard that keeps the depth and turns
    /// the way the collision regulations turn.
    pub e_r_fallback: bool,
    /// theta_obs, horizontal: bearing of the obstacle from the heading, positive to starboard,
    /// rad; 0 if the obstacle is straight above or below.
    pub theta_obs_horizontal_rad: f64,
    /// theta_obs, vertical: angle of the obstacle from the nose in the vertical plane of the
    /// heading, positive up, rad; 0 if the obstacle lies straight abeam (no component in
    /// that plane).
    pub theta_obs_vertical_rad: f64,
    /// phi_obs, horizontal: direction of the obstacle's motion relative to the vehicle (the
    /// relative velocity, i.e. the motion seen in a frame attached to the vehicle, the paper's
    /// reading), from the heading, positive to starboard, rad. 0 if there is no horizontal
    /// relative motion. A static obstacle ahead of a vehicle moving forward gives pi.
    pub phi_obs_horizontal_rad: f64,
    /// phi_obs, vertical: the same direction in the vertical plane of the heading, from the
    /// nose, positive up, rad. 0 if there is no relative motion in that plane.
    pub phi_obs_vertical_rad: f64,
    /// |relative velocity|, m/s.
    pub relative_speed_mps: f64,
    /// Direction of the obstacle's own velocity over ground, from the heading, positive to
    /// starboard, rad; 0 if it does not move horizontally (see `obstacle_speed_mps`).
    pub own_course_horizontal_rad: f64,
    /// Direction of the obstacle's own velocity in the vertical plane of the heading, from the
    /// nose, positive up, rad; 0 if it has no motion in that plane.
    pub own_course_vertical_rad: f64,
    /// |obstacle velocity|, m/s.
    pub obstacle_speed_mps: f64,
}

/// Yaw and pitch of the vehicle as the rotations that bring world vectors into its heading
/// frames.
#[derive(Debug, Clone, Copy)]
struct Attitude {
    sin_yaw: f64,
    cos_yaw: f64,
    sin_pitch: f64,
    cos_pitch: f64,
}

impl Attitude {
    fn new(vehicle: &VehicleInput) -> Self {
        let (sin_yaw, cos_yaw) = vehicle.yaw_rad.sin_cos();
        let (sin_pitch, cos_pitch) = vehicle.pitch_rad.sin_cos();
        Attitude {
            sin_yaw,
            cos_yaw,
            sin_pitch,
            cos_pitch,
        }
    }

    /// (forward, right) components of the horizontal projection of `v`.
    fn horizontal(&self, v: &Vector3<f64>) -> (f64, f64) {
        (
            v.x * self.cos_yaw + v.y * self.sin_yaw,
            -v.x * self.sin_yaw + v.y * self.cos_yaw,
        )
    }

    /// Angle from the heading, positive to starboard; 0 when the horizontal part is below
    /// `epsilon`.
    fn horizontal_angle(&self, v: &Vector3<f64>, epsilon: f64) -> f64 {
        let (forward, right) = self.horizontal(v);
        if forward.hypot(right) <= epsilon {
            0.0
        } else {
            wrap_angle(right.atan2(forward))
        }
    }

    /// Angle from the nose in the vertical plane of the heading, positive up; 0 when the
    /// part in that plane is below `epsilon`.
    fn vertical_angle(&self, v: &Vector3<f64>, epsilon: f64) -> f64 {
        let (forward, _) = self.horizontal(v);
        let up = -v.z;
        let nose = forward * self.cos_pitch + up * self.sin_pitch;
        let over = -forward * self.sin_pitch + up * self.cos_pitch;
        if nose.hypot(over) <= epsilon {
            0.0
        } else {
            wrap_angle(over.atan2(nose))
        }
    }
}

impl ObstacleGeometry {
    /// The geometry of `obstacle` seen from `vehicle`. `track` supplies the fallback escape
    /// direction for coincident centres; `vehicle_radius_m` the clearance.
    pub fn compute(
        vehicle: &VehicleInput,
        obstacle: &ObstacleInput,
        track: &TrackGeometry,
        vehicle_radius_m: f64,
    ) -> ObstacleGeometry {
        let relative_position_m = obstacle.position_m - vehicle.position_m;
        let relative_velocity_mps = obstacle.velocity_mps - vehicle.velocity_mps;
        let d_rel_m = relative_position_m.norm();
        let relative_speed_mps = relative_velocity_mps.norm();
        let (e_r, e_r_fallback, d_rel_rate_mps) = if d_rel_m > LENGTH_EPSILON_M {
            (
                -relative_position_m / d_rel_m,
                false,
                relative_position_m.dot(&relative_velocity_mps) / d_rel_m,
            )
        } else {
            (track.leg_right_unit, true, relative_speed_mps)
        };
        let attitude = Attitude::new(vehicle);
        ObstacleGeometry {
            id: obstacle.id,
            radius_m: obstacle.radius_m,
            velocity_std_mps: obstacle.velocity_std_mps,
            relative_position_m,
            relative_velocity_mps,
            d_rel_m,
            d_rel_rate_mps,
            clearance_m: d_rel_m - obstacle.radius_m - vehicle_radius_m,
            e_r,
            e_r_fallback,
            theta_obs_horizontal_rad: attitude
                .horizontal_angle(&relative_position_m, LENGTH_EPSILON_M),
            theta_obs_vertical_rad: attitude.vertical_angle(&relative_position_m, LENGTH_EPSILON_M),
            phi_obs_horizontal_rad: attitude
                .horizontal_angle(&relative_velocity_mps, SPEED_EPSILON_MPS),
            phi_obs_vertical_rad: attitude
                .vertical_angle(&relative_velocity_mps, SPEED_EPSILON_MPS),
            relative_speed_mps,
            own_course_horizontal_rad: attitude
                .horizontal_angle(&obstacle.velocity_mps, SPEED_EPSILON_MPS),
            own_course_vertical_rad: attitude
                .vertical_angle(&obstacle.velocity_mps, SPEED_EPSILON_MPS),
            obstacle_speed_mps: obstacle.velocity_mps.norm(),
        }
    }
}
