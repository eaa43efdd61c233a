//! The stateful planner: the current leg, the mission status and the last commands.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::algorithm::Guide;
use crate::extensions::{
    layer_bits, line_of_sight, Arrival, ArrivalStep, Guard, GuardInput, TrackConfig,
};
use crate::forces::{
    assemble_forces, command_from_resultant, Command, Forces, PlaneMagnitude, FORCE_EPSILON,
};
use crate::geometry::{Leg, ObstacleGeometry, TrackGeometry};
use crate::input::{ObstacleInput, VehicleInput};
use crate::situation::Situation;
use crate::MAX_OBSTACLES;
use crate::{PlannerConfig, PlannerConfigError};

/// Where the mission stands.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum MissionStatus {
    /// Following a leg.
    #[default]
    Running,
    /// The last leg is finished. Final: the planner stays here and repeats its last commands.
    Complete,
    /// A waypoint was missed as often as the arrival layer allows: the mission ends. Final,
    /// like `Complete`.
    Missed,
}

/// One considered obstacle (inside the avoidance onset) and its repulsive force.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct ObstacleTerm {
    /// The obstacle seen from the vehicle, including its id.
    pub geometry: ObstacleGeometry,
    /// gamma_i, the magnitude the algorithm chose.
    pub gamma: PlaneMagnitude,
    /// F_ri = gamma_i e_ri, NED.
    pub force: Vector3<f64>,
}

/// The planner's output for one cycle: the commands and everything that explains them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Guidance {
    /// Running or Complete.
    pub status: MissionStatus,
    /// psi_d, rad, in (-pi, pi]: 0 north, positive toward east.
    pub heading_cmd_rad: f64,
    /// theta_d, rad, positive nose up (climbing); within the configured limit.
    pub pitch_cmd_rad: f64,
    /// Current leg: leg `i` runs from waypoint `i` to waypoint `i + 1` (0-based).
    pub leg_index: usize,
    /// Index of the waypoint the vehicle is heading for, `leg_index + 1`.
    pub target_waypoint_index: usize,
    /// The vehicle relative to the current leg: cross-track error (vector, magnitude, signed
    /// right/down components, rates), along-track position, distance to the target waypoint,
    /// e_a and e_p. All zero except the leg's own figures in the output before the first valid
    /// vehicle input.
    pub track: TrackGeometry,
    /// F_a, F_p, F_r (sum over obstacles) and R, NED. Zero when Complete.
    pub forces: Forces,
    /// alpha as used this cycle (VFF: the constant `attract_magnitude` in both planes).
    pub alpha: PlaneMagnitude,
    /// beta as used this cycle (VFF: the constant `track_magnitude` in both planes).
    pub beta: PlaneMagnitude,
    /// Number of valid entries at the front of `obstacles`.
    pub obstacle_count: usize,
    /// The obstacles inside the avoidance onset, in input order, with their gamma and force.
    pub obstacles: [ObstacleTerm; MAX_OBSTACLES],
    /// Obstacles ignored this cycle because a number was not finite or the radius negative.
    pub obstacles_invalid: usize,
    /// Obstacles ignored this cycle because the input held more than [`MAX_OBSTACLES`]: only
    /// the first [`MAX_OBSTACLES`] entries are read.
    pub obstacles_over_capacity: usize,
    /// The vehicle input was not finite: this output repeats the previous one (every field),
    /// with this flag set. Before any valid input the previous output is the initial one:
    /// heading and pitch of the first leg.
    pub vehicle_input_rejected: bool,
    /// The resultant had no horizontal part: the previous heading command was kept. Also set
    /// when Complete.
    pub heading_held: bool,
    /// The resultant was zero: the previous pitch command was kept. Also set when Complete.
    pub pitch_held: bool,
    /// The pitch command was clamped to `max_pitch_cmd_deg`.
    pub pitch_limited: bool,
    /// The extension layers that changed this cycle's commands
    /// ([`layer_bits`](crate::extensions::layer_bits)).
    pub layers: u32,
    /// How often the target waypoint has been missed so far (the arrival layer).
    pub misses: u32,
}

impl Guidance {
    /// The considered obstacles.
    pub fn active_obstacles(&self) -> &[ObstacleTerm] {
        &self.obstacles[..self.obstacle_count.min(MAX_OBSTACLES)]
    }

    /// The output before the first cycle: commands along the first leg.
    fn initial(leg: &Leg, command: Command) -> Guidance {
        Guidance {
            status: MissionStatus::Running,
            heading_cmd_rad: command.heading_cmd_rad,
            pitch_cmd_rad: command.pitch_cmd_rad,
            leg_index: 0,
            target_waypoint_index: 1,
            track: TrackGeometry {
                leg_index: 0,
                leg_direction: leg.direction(),
                leg_right_unit: leg.right_unit(),
                leg_down_unit: leg.down_unit(),
                leg_length_m: leg.length_m(),
                ..TrackGeometry::default()
            },
            forces: Forces::default(),
            alpha: PlaneMagnitude::ZERO,
            beta: PlaneMagnitude::ZERO,
            obstacle_count: 0,
            obstacles: [ObstacleTerm::default(); MAX_OBSTACLES],
            obstacles_invalid: 0,
            obstacles_over_capacity: 0,
            vehicle_input_rejected: false,
            heading_held: false,
            pitch_held: false,
            pitch_limited: command.pitch_limited,
            layers: 0,
            misses: 0,
        }
    }
}

/// The guidance layer: call [`Planner::step`] once per control cycle.
///
/// State: the current leg and the mission status, the leg flown toward its waypoint (the
/// mission's, or a re-approach's), the guard's committed sides, and the last output (which is
/// what it repeats when it cannot compute a new one). Deterministic: the same inputs in the
/// same order give the same outputs.
#[derive(Debug, Clone)]
pub struct Planner {
    config: PlannerConfig,
    guide: Guide,
    legs: Vec<Leg>,
    max_pitch_rad: f64,
    leg_index: usize,
    /// The leg flown this cycle: the mission's, or one of a re-approach.
    active_leg: Leg,
    status: MissionStatus,
    arrival: Option<Arrival>,
    track_layer: Option<TrackConfig>,
    guard: Option<Guard>,
    last: Guidance,
}

impl Planner {
    /// A planner at the start of the first leg, after validating `config`.
    pub fn new(config: PlannerConfig) -> Result<Planner, PlannerConfigError> {
        config.validate()?;
        let guide = Guide::new(&config.algorithm)?;
        let legs = config
            .waypoints_m
            .windows(2)
            .enumerate()
            .map(|(index, pair)| {
                Leg::new(Vector3::from(pair[0]), Vector3::from(pair[1]))
                    .ok_or(PlannerConfigError::DuplicateWaypoint { index })
            })
            .collect::<Result<Vec<Leg>, PlannerConfigError>>()?;
        let first = *legs.first().ok_or(PlannerConfigError::TooFewWaypoints {
            count: config.waypoints_m.len(),
        })?;
        let max_pitch_rad = config.max_pitch_cmd_rad();
        let along_first_leg = command_from_resultant(&first.direction(), 0.0, 0.0, max_pitch_rad);
        let arrival = config.extensions.arrival().cloned().map(Arrival::new);
        let track_layer = config.extensions.track().cloned();
        let guard = config
            .extensions
            .guard()
            .cloned()
            .map(|g| Guard::new(g, config.max_pitch_cmd_rad()));
        Ok(Planner {
            config,
            guide,
            legs,
            max_pitch_rad,
            leg_index: 0,
            active_leg: first,
            status: MissionStatus::Running,
            arrival,
            track_layer,
            guard,
            last: Guidance::initial(&first, along_first_leg),
        })
    }

    /// The configuration in use.
    pub fn config(&self) -> &PlannerConfig {
        &self.config
    }

    /// The algorithm in use, compiled.
    pub fn algorithm(&self) -> &Guide {
        &self.guide
    }

    /// The legs of the track, in order.
    pub fn legs(&self) -> &[Leg] {
        &self.legs
    }

    /// The current leg's index.
    pub fn leg_index(&self) -> usize {
        self.leg_index
    }

    /// Running or Complete.
    pub fn status(&self) -> MissionStatus {
        self.status
    }

    /// The last output (the initial one before the first step).
    pub fn last_guidance(&self) -> &Guidance {
        &self.last
    }

    /// One control cycle.
    ///
    /// * A non-finite `vehicle` yields the previous output with
    ///   [`Guidance::vehicle_input_rejected`] set; the state does not change.
    /// * Legs are switched first: while the vehicle is within `acceptance_radius_m` of the
    ///   current leg's end, or its along-track position has reached the leg's length, the next
    ///   leg becomes current (several in one cycle if need be); after the last leg the mission
    ///   is Complete. With the arrival layer only the acceptance radius finishes a leg; passing
    ///   the plane outside it starts a re-approach, or ends the mission as Missed.
    /// * When Complete the commands of the last Running cycle are repeated; forces and
    ///   obstacles are not computed (zero / empty), the track figures still follow the vehicle
    ///   relative to the last leg.
    /// * Otherwise: of the first [`MAX_OBSTACLES`] entries of `obstacles`, the invalid ones are
    ///   counted and ignored, the valid ones with a centre distance below
    ///   `avoidance_radius_m` are considered; the algorithm chooses the magnitudes, the forces
    ///   are assembled and the commands taken from the resultant (previous heading kept when
    ///   it has no horizontal part; pitch clamped).
    pub fn step(&mut self, vehicle: &VehicleInput, obstacles: &[ObstacleInput]) -> Guidance {
        if !vehicle.is_finite() {
            let mut held = self.last.clone();
            held.vehicle_input_rejected = true;
            return held;
        }
        self.advance_legs(vehicle);
        let leg = self.active_leg;
        let track = TrackGeometry::compute(self.leg_index, &leg, vehicle);
        let guidance = match self.status {
            MissionStatus::Complete | MissionStatus::Missed => self.complete(track),
            MissionStatus::Running => self.guide(vehicle, obstacles, track),
        };
        self.last = guidance.clone();
        guidance
    }

    fn leg_finished(&self, leg: &Leg, position_m: &Vector3<f64>) -> bool {
        (leg.end_m() - position_m).norm() <= self.config.acceptance_radius_m
            || leg.along_track_m(position_m) >= leg.length_m()
    }

    /// On the last leg toward the last waypoint, the time left to it at the vehicle's speed, s;
    /// infinite otherwise (a re-approach's outbound leg included).
    fn mission_left_s(&self, vehicle: &VehicleInput, track: &TrackGeometry) -> f64 {
        let last = self.legs.len() - 1;
        let final_waypoint = self.legs[last].end_m();
        let speed = vehicle.velocity_mps.norm();
        if self.leg_index == last && self.active_leg.end_m() == final_waypoint && speed > 0.0 {
            track.distance_to_target_m / speed
        } else {
            f64::INFINITY
        }
    }

    fn next_leg(&mut self) {
        if self.leg_index + 1 < self.legs.len() {
            self.leg_index += 1;
            self.active_leg = self.legs[self.leg_index];
        } else {
            self.status = MissionStatus::Complete;
        }
    }

    fn advance_legs(&mut self, vehicle: &VehicleInput) {
        let position_m = &vehicle.position_m;
        if self.arrival.is_none() {
            // The paper's rule: the acceptance radius or the leg's end plane.
            while self.status == MissionStatus::Running
                && self.leg_finished(&self.legs[self.leg_index], position_m)
            {
                self.next_leg();
            }
            return;
        }
        while self.status == MissionStatus::Running {
            let mission_leg = self.legs[self.leg_index];
            let Some(arrival) = self.arrival.as_mut() else {
                return;
            };
            match arrival.step(
                &mission_leg,
                position_m,
                &vehicle.velocity_mps,
                self.config.acceptance_radius_m,
            ) {
                ArrivalStep::Fly(leg) => {
                    self.active_leg = leg;
                    return;
                }
                ArrivalStep::GaveUp => self.status = MissionStatus::Missed,
                ArrivalStep::Reached => {
                    if let Some(guard) = self.guard.as_mut() {
                        guard.reset();
                    }
                    self.next_leg()
                }
            }
        }
    }

    fn complete(&self, track: TrackGeometry) -> Guidance {
        Guidance {
            status: self.status,
            heading_cmd_rad: self.last.heading_cmd_rad,
            pitch_cmd_rad: self.last.pitch_cmd_rad,
            leg_index: self.leg_index,
            target_waypoint_index: self.leg_index + 1,
            track,
            forces: Forces::default(),
            alpha: PlaneMagnitude::ZERO,
            beta: PlaneMagnitude::ZERO,
            obstacle_count: 0,
            obstacles: [ObstacleTerm::default(); MAX_OBSTACLES],
            obstacles_invalid: 0,
            obstacles_over_capacity: 0,
            vehicle_input_rejected: false,
            heading_held: true,
            pitch_held: true,
            pitch_limited: false,
            layers: 0,
            misses: self.arrival.as_ref().map_or(0, Arrival::misses),
        }
    }

    fn guide(
        &mut self,
        vehicle: &VehicleInput,
        obstacles: &[ObstacleInput],
        track: TrackGeometry,
    ) -> Guidance {
        let mut considered = [ObstacleGeometry::default(); MAX_OBSTACLES];
        let mut obstacle_count = 0;
        // What the guard watches (when there is one): every valid obstacle within its own
        // radius, at least the avoidance onset.
        let mut watched = [ObstacleGeometry::default(); MAX_OBSTACLES];
        let mut watched_count = 0;
        let watch_radius_m = self.guard.as_ref().map(|g| {
            g.config()
                .watch_radius_m
                .max(self.config.avoidance_radius_m)
        });
        let mut obstacles_invalid = 0;
        for obstacle in obstacles.iter().take(MAX_OBSTACLES) {
            if !obstacle.is_valid() {
                obstacles_invalid += 1;
                continue;
            }
            let geometry =
                ObstacleGeometry::compute(vehicle, obstacle, &track, self.config.vehicle_radius_m);
            // At most MAX_OBSTACLES entries are read, so the slots exist.
            if geometry.d_rel_m < self.config.avoidance_radius_m {
                considered[obstacle_count] = geometry;
                obstacle_count += 1;
            }
            if watch_radius_m.is_some_and(|r| geometry.d_rel_m < r) {
                watched[watched_count] = geometry;
                watched_count += 1;
            }
        }
        let considered = &considered[..obstacle_count];
        let watched = &watched[..watched_count];
        let magnitudes = self.guide.magnitudes(&Situation {
            vehicle,
            track: &track,
            obstacles: considered,
        });
        let (mut forces, mut each) = assemble_forces(&track, considered, &magnitudes);
        if let Some(guard) = &self.guard {
            let scale = guard.config().repulsion_scale;
            each.iter_mut().for_each(|f| *f *= scale);
            forces.repulse *= scale;
            forces.resultant = forces.attract + forces.track + forces.repulse;
        }
        let mut layers = 0;
        if let Some(layer) = &self.track_layer {
            let (track_force, vertical, horizontal) =
                line_of_sight(layer, &track, &(forces.attract + forces.track));
            forces.resultant = track_force + forces.repulse;
            if vertical {
                layers |= layer_bits::TRACK_VERTICAL;
            }
            if horizontal {
                layers |= layer_bits::TRACK_HORIZONTAL;
            }
        }
        let mut command = command_from_resultant(
            &forces.resultant,
            self.last.heading_cmd_rad,
            self.last.pitch_cmd_rad,
            self.max_pitch_rad,
        );
        let mission_left_s = self.mission_left_s(vehicle, &track);
        if let Some(guard) = self.guard.as_mut() {
            let t = track.leg_direction;
            let leg_course_rad = if t.x.hypot(t.y) > FORCE_EPSILON {
                t.y.atan2(t.x)
            } else {
                command.heading_cmd_rad
            };
            let decision = guard.decide(&GuardInput {
                velocity_mps: &vehicle.velocity_mps,
                obstacles: watched,
                vehicle_radius_m: self.config.vehicle_radius_m,
                proposed_heading_rad: command.heading_cmd_rad,
                proposed_pitch_rad: command.pitch_cmd_rad,
                max_pitch_rad: self.max_pitch_rad,
                leg_course_rad,
                leg_pitch_rad: (-t.z).clamp(-1.0, 1.0).asin(),
                mission_left_s,
            });
            if decision.replaced {
                layers |= layer_bits::GUARD;
                command.heading_cmd_rad = decision.heading_rad;
                command.pitch_cmd_rad = decision.pitch_rad;
            }
            if decision.no_safe {
                layers |= layer_bits::GUARD_NO_SAFE;
            }
        }
        let misses = match &self.arrival {
            Some(arrival) => {
                if arrival.reapproaching() {
                    layers |= layer_bits::REAPPROACH;
                }
                arrival.misses()
            }
            None => 0,
        };
        let mut terms = [ObstacleTerm::default(); MAX_OBSTACLES];
        for (((term, geometry), gamma), force) in terms
            .iter_mut()
            .zip(considered)
            .zip(&magnitudes.gamma)
            .zip(&each)
        {
            *term = ObstacleTerm {
                geometry: *geometry,
                gamma: *gamma,
                force: *force,
            };
        }
        Guidance {
            status: MissionStatus::Running,
            heading_cmd_rad: command.heading_cmd_rad,
            pitch_cmd_rad: command.pitch_cmd_rad,
            leg_index: self.leg_index,
            target_waypoint_index: self.leg_index + 1,
            track,
            forces,
            alpha: magnitudes.alpha,
            beta: magnitudes.beta,
            obstacle_count,
            obstacles: terms,
            obstacles_invalid,
            obstacles_over_capacity: obstacles.len().saturating_sub(MAX_OBSTACLES),
            vehicle_input_rejected: false,
            heading_held: command.heading_held,
            pitch_held: command.pitch_held,
            pitch_limited: command.pitch_limited,
            layers,
            misses,
        }
    }
}
