//! The run's metrics (DESIGN.md, "Metrics for every run"), computed from the samples alone.
//!
//! [`Metrics`] is fed the samples of each cycle in cycle order and yields a [`Summary`]. It reads
//! samples, not processes, so a log read back gives the same numbers as the live run.

use ipc_types::{
    FinCommand, Guidance, NavState, Obstacle, ObstacleTracks, ObstacleTruth, MAX_OBSTACLES,
};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

pub use crate::cycle::Cycle;

/// Fixed facts of the run the metrics need.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MetricsSetup {
    /// The track's waypoints, NED, m.
    pub waypoints_m: Vec<[f64; 3]>,
    /// Fin deflection limit, rad.
    pub fin_limit_rad: f64,
    /// Radius of the vehicle's circle, m (paper: 20 m): a clearance below it means the
    /// vehicle's circle met the obstacle's sphere.
    pub vehicle_radius_m: f64,
    /// Control period, s.
    pub period_s: f64,
    /// The planner's acceptance radius, m: the mission reached its goal when the vehicle ends
    /// within this distance of the last waypoint.
    pub acceptance_radius_m: f64,
    /// The planner's avoidance onset (centre to centre), m: an obstacle whose closest approach
    /// stays beyond it never made the planner react.
    pub avoidance_radius_m: f64,
}

/// How close to its least distance from an obstacle the vehicle still counts as passing it,
/// m (see [`Clearance::passed_at_s`]). A straight pass at 3 m/s and 90 m leaves this band
/// 4.5 s after the closest approach.
pub const PASSING_BAND_M: f64 = 1.0;

/// The band about the track that counts as "back on the track" after an avoidance, m: the
/// paper's Fig. 17 claim (the vehicle returns to the track) made measurable; 5 m is a vehicle
/// length, well inside the 20 m vehicle circle.
pub const TRACK_BAND_M: f64 = 5.0;

/// Closest approach to one obstacle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Clearance {
    pub obstacle_id: u32,
    /// The obstacle's sphere radius, m.
    pub radius_m: f64,
    /// Least centre-to-centre distance over the run (the closest point of approach), m.
    pub cpa_distance_m: f64,
    /// Minimum over the run of centre distance minus obstacle radius, m. Negative: the vehicle
    /// was inside the sphere (a collision in the paper's sense).
    pub min_clearance_m: f64,
    /// `min_clearance_m` minus the vehicle's circle radius, m; negative when the circles met.
    pub margin_m: f64,
    /// Simulation time of the closest approach, s.
    pub at_time_s: f64,
    /// When the vehicle had passed the obstacle: the last time it was within
    /// [`PASSING_BAND_M`] of the closest approach, s. A vehicle that rounds an obstacle at a
    /// constant distance (as a velocity-obstacle guard does, on the edge of its safe set)
    /// passes it at the end of that arc, not at its start.
    pub passed_at_s: f64,
}

impl Clearance {
    /// The vehicle entered the obstacle's sphere (a collision in the paper's sense).
    pub fn collided(&self) -> bool {
        self.min_clearance_m < 0.0
    }

    /// The vehicle's circle met the obstacle's sphere.
    pub fn circles_met(&self) -> bool {
        self.margin_m < 0.0
    }
}

/// Error statistics of one series.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub struct ErrorStats {
    pub rms_m: f64,
    pub max_m: f64,
    pub samples: u64,
}

/// Activity of one fin.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub struct FinActivity {
    /// Mean absolute deflection, deg.
    pub mean_abs_deg: f64,
    /// Time at the deflection limit, s.
    pub saturated_s: f64,
    /// Mean absolute commanded rate of change, deg/s.
    pub mean_abs_cmd_rate_dps: f64,
}

/// What a run achieved.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    pub cycles: u64,
    pub sim_time_s: f64,
    pub clearances: Vec<Clearance>,
    /// True when the vehicle entered an obstacle's sphere.
    pub collision: bool,
    /// True when the vehicle's circle met an obstacle's sphere.
    pub circles_met: bool,
    /// Distance to the track polyline over the whole run.
    pub cross_track: ErrorStats,
    /// The same, over cycles where the planner avoided nothing ([`avoiding`] false).
    pub cross_track_outside_avoidance: ErrorStats,
    /// The same, over cycles where it avoided an obstacle ([`avoiding`]).
    pub cross_track_inside_avoidance: ErrorStats,
    pub path_length_m: f64,
    /// Simulation time when the planner reported the last waypoint reached, s.
    pub time_to_last_waypoint_s: Option<f64>,
    /// Distance from the vehicle's last position to the last waypoint, m.
    pub final_distance_to_goal_m: f64,
    /// The vehicle ended within the acceptance radius of the last waypoint.
    pub goal_reached: bool,
    /// The swing of the vehicle's heading, unwrapped, over the run (largest less smallest),
    /// deg: 360 or more means the vehicle turned a full circle at some point.
    pub course_swing_deg: f64,
    /// How long after passing the last obstacle that came within the avoidance onset
    /// ([`Clearance::passed_at_s`]) the vehicle was back within [`TRACK_BAND_M`] of the track
    /// for good, s (0 when it never left the band after it). `None`: no such obstacle, or the
    /// vehicle was outside the band at the end.
    pub track_regained_s: Option<f64>,
    pub rudder: FinActivity,
    pub stern: FinActivity,
    /// How far the obstacle estimates the planner acted on were from the truth.
    pub estimation: Vec<EstimationError>,
}

impl Summary {
    /// The least clearance over every obstacle, m (`None`: no obstacle).
    pub fn least_clearance_m(&self) -> Option<f64> {
        self.clearances
            .iter()
            .map(|c| c.min_clearance_m)
            .reduce(f64::min)
    }
}

/// Error of the confirmed tracks attributed to one obstacle (each counts for the true obstacle
/// nearest to it in the same cycle). Coasting tracks, predicted without a fresh detection, and
/// tentative ones are left out.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EstimationError {
    pub obstacle_id: u32,
    /// Track position minus true position, m.
    pub position: ErrorStats,
    /// Track velocity minus true velocity, m/s (in the fields named `_m`).
    pub velocity: ErrorStats,
}

#[derive(Default, Clone, Copy)]
struct SquareSum {
    sum_sq: f64,
    max: f64,
    n: u64,
}

impl SquareSum {
    fn add(&mut self, value: f64) {
        self.sum_sq += value * value;
        self.max = self.max.max(value);
        self.n += 1;
    }
    fn stats(&self) -> ErrorStats {
        ErrorStats {
            rms_m: if self.n == 0 {
                0.0
            } else {
                (self.sum_sq / self.n as f64).sqrt()
            },
            max_m: self.max,
            samples: self.n,
        }
    }
}

/// An angle unwrapped across the +-pi seam, with the range it covered.
#[derive(Default, Clone, Copy)]
struct Unwrapped {
    last_rad: Option<f64>,
    value_rad: f64,
    min_rad: f64,
    max_rad: f64,
}

impl Unwrapped {
    fn add(&mut self, angle_rad: f64) {
        if let Some(last) = self.last_rad {
            self.value_rad += auv_vocabulary::wrap_angle_rad(angle_rad - last);
            self.min_rad = self.min_rad.min(self.value_rad);
            self.max_rad = self.max_rad.max(self.value_rad);
        }
        self.last_rad = Some(angle_rad);
    }

    fn swing_rad(&self) -> f64 {
        self.max_rad - self.min_rad
    }
}

#[derive(Default, Clone, Copy)]
struct FinSum {
    abs_sum_rad: f64,
    saturated_cycles: u64,
    n: u64,
    rate_abs_sum_radps: f64,
    rate_n: u64,
    last_cmd_rad: Option<f64>,
}

/// Accumulates a run's metrics.
pub struct Metrics {
    setup: MetricsSetup,
    clearances: Vec<Clearance>,
    last_position: Option<Vector3<f64>>,
    path_length_m: f64,
    cross_track: SquareSum,
    cross_track_outside: SquareSum,
    cross_track_inside: SquareSum,
    heading: Unwrapped,
    /// Simulation time of the last cycle outside the track band, s.
    last_outside_band_s: Option<f64>,
    rudder: FinSum,
    stern: FinSum,
    cycles: u64,
    sim_time_s: f64,
    complete_at_s: Option<f64>,
    /// Position and velocity errors of the tracks, per obstacle id.
    estimation: std::collections::BTreeMap<u32, (SquareSum, SquareSum)>,
}

/// A tolerance for "at the limit": fins are saturated when within this of the limit, rad.
const SATURATION_TOLERANCE_RAD: f64 = 1e-4;

impl Metrics {
    pub fn new(setup: MetricsSetup) -> Metrics {
        Metrics {
            setup,
            clearances: Vec::new(),
            last_position: None,
            path_length_m: 0.0,
            cross_track: SquareSum::default(),
            cross_track_outside: SquareSum::default(),
            cross_track_inside: SquareSum::default(),
            heading: Unwrapped::default(),
            last_outside_band_s: None,
            rudder: FinSum::default(),
            stern: FinSum::default(),
            cycles: 0,
            sim_time_s: 0.0,
            complete_at_s: None,
            estimation: std::collections::BTreeMap::new(),
        }
    }

    /// Adds cycle `k`: its navigation state, obstacle truth, guidance and fin command.
    /// `guidance` and `fin` may be missing for a cycle a stage skipped or a dead stage never
    /// answered (a real-time run with a fault); such a cycle counts as inside avoidance for
    /// the cross-track statistics only when its guidance says so.
    pub fn observe(
        &mut self,
        nav: &NavState,
        truth: &ObstacleTruth,
        guidance: Option<&Guidance>,
        fin: Option<&FinCommand>,
    ) {
        let p = Vector3::from(nav.position_m);
        if let Some(last) = self.last_position {
            self.path_length_m += (p - last).norm();
        }
        self.last_position = Some(p);
        let e = distance_to_polyline(&p, &self.setup.waypoints_m);
        self.cross_track.add(e);
        match guidance.map(avoiding) {
            Some(false) => self.cross_track_outside.add(e),
            Some(true) => self.cross_track_inside.add(e),
            None => {}
        }
        if e > TRACK_BAND_M {
            self.last_outside_band_s = Some(nav.header.sim_time_s);
        }
        self.heading.add(nav.euler_rad[2]);
        self.cycles = self.cycles.max(nav.header.cycle + 1);
        self.sim_time_s = self.sim_time_s.max(nav.header.sim_time_s);
        for o in truth.active().iter().take(MAX_OBSTACLES) {
            let clearance = clearance_m(&p, o);
            let entry = match self
                .clearances
                .iter_mut()
                .position(|c| c.obstacle_id == o.id)
            {
                Some(i) => &mut self.clearances[i],
                None => {
                    self.clearances.push(Clearance {
                        obstacle_id: o.id,
                        radius_m: o.radius_m,
                        cpa_distance_m: f64::INFINITY,
                        min_clearance_m: f64::INFINITY,
                        margin_m: f64::INFINITY,
                        at_time_s: 0.0,
                        passed_at_s: 0.0,
                    });
                    let last = self.clearances.len() - 1;
                    &mut self.clearances[last]
                }
            };
            let t = truth.header.sim_time_s;
            if clearance < entry.min_clearance_m {
                entry.min_clearance_m = clearance;
                entry.cpa_distance_m = clearance + o.radius_m;
                entry.margin_m = clearance - self.setup.vehicle_radius_m;
                entry.at_time_s = t;
            }
            if clearance <= entry.min_clearance_m + PASSING_BAND_M {
                entry.passed_at_s = t;
            }
        }
        if let Some(g) = guidance.filter(|g| g.status == ipc_types::mission_status::COMPLETE) {
            self.complete_at_s.get_or_insert(g.header.sim_time_s);
        }
        let limit = self.setup.fin_limit_rad - SATURATION_TOLERANCE_RAD;
        let period = self.setup.period_s;
        for (sum, angle, cmd) in [
            (
                &mut self.rudder,
                nav.rudder_rad,
                fin.map(|f| f.rudder_cmd_rad),
            ),
            (&mut self.stern, nav.stern_rad, fin.map(|f| f.stern_cmd_rad)),
        ] {
            sum.abs_sum_rad += angle.abs();
            sum.n += 1;
            if angle.abs() >= limit {
                sum.saturated_cycles += 1;
            }
            if let (Some(last), Some(cmd)) = (sum.last_cmd_rad, cmd) {
                sum.rate_abs_sum_radps += (cmd - last).abs() / period;
                sum.rate_n += 1;
            }
            if cmd.is_some() {
                sum.last_cmd_rad = cmd;
            }
        }
    }

    /// Adds a cycle: [`Metrics::observe`] and [`Metrics::observe_tracks`] on its samples. A
    /// cycle without its navigation state or its truth says nothing of the run and is left
    /// out; returns whether it was taken.
    pub fn observe_cycle(&mut self, cycle: &Cycle) -> bool {
        let (Some(nav), Some(truth)) = (&cycle.nav, &cycle.truth) else {
            return false;
        };
        self.observe(nav, truth, cycle.guidance.as_ref(), cycle.fin.as_ref());
        if let Some(tracks) = &cycle.tracks {
            self.observe_tracks(truth, tracks);
        }
        true
    }

    /// Adds the obstacle estimates of one cycle against the truth of the same cycle.
    pub fn observe_tracks(&mut self, truth: &ObstacleTruth, tracks: &ObstacleTracks) {
        let truths = truth.active();
        for track in tracks
            .active()
            .iter()
            .filter(|t| t.status == ipc_types::track_status::CONFIRMED)
        {
            let p = Vector3::from(track.position_m);
            let nearest = truths.iter().min_by(|a, b| {
                let da = (Vector3::from(a.position_m) - p).norm();
                let db = (Vector3::from(b.position_m) - p).norm();
                da.total_cmp(&db)
            });
            let Some(o) = nearest else { continue };
            let entry = self.estimation.entry(o.id).or_default();
            entry.0.add((Vector3::from(o.position_m) - p).norm());
            entry
                .1
                .add((Vector3::from(o.velocity_mps) - Vector3::from(track.velocity_mps)).norm());
        }
    }

    pub fn summary(&self) -> Summary {
        let period = self.setup.period_s;
        let fin = |s: &FinSum| FinActivity {
            mean_abs_deg: if s.n == 0 {
                0.0
            } else {
                (s.abs_sum_rad / s.n as f64).to_degrees()
            },
            saturated_s: s.saturated_cycles as f64 * period,
            mean_abs_cmd_rate_dps: if s.rate_n == 0 {
                0.0
            } else {
                (s.rate_abs_sum_radps / s.rate_n as f64).to_degrees()
            },
        };
        let mut clearances = self.clearances.clone();
        clearances.sort_by_key(|c| c.obstacle_id);
        let final_distance_to_goal_m = match (self.last_position, self.setup.waypoints_m.last()) {
            (Some(p), Some(goal)) => (p - Vector3::from(*goal)).norm(),
            _ => f64::INFINITY,
        };
        // When the vehicle had passed the last obstacle the planner had to react to.
        let last_approach_s = clearances
            .iter()
            .filter(|c| c.cpa_distance_m < self.setup.avoidance_radius_m)
            .map(|c| c.passed_at_s)
            .reduce(f64::max);
        let track_regained_s = match (last_approach_s, self.last_outside_band_s) {
            (None, _) => None,
            (Some(_), Some(out)) if out >= self.sim_time_s => None,
            (Some(_), None) => Some(0.0),
            (Some(approach), Some(out)) => Some((out + period - approach).max(0.0)),
        };
        Summary {
            cycles: self.cycles,
            sim_time_s: self.sim_time_s,
            collision: clearances.iter().any(Clearance::collided),
            circles_met: clearances.iter().any(Clearance::circles_met),
            clearances,
            cross_track: self.cross_track.stats(),
            cross_track_outside_avoidance: self.cross_track_outside.stats(),
            cross_track_inside_avoidance: self.cross_track_inside.stats(),
            path_length_m: self.path_length_m,
            time_to_last_waypoint_s: self.complete_at_s,
            final_distance_to_goal_m,
            goal_reached: final_distance_to_goal_m <= self.setup.acceptance_radius_m,
            course_swing_deg: self.heading.swing_rad().to_degrees(),
            track_regained_s,
            rudder: fin(&self.rudder),
            stern: fin(&self.stern),
            estimation: self
                .estimation
                .iter()
                .map(|(id, (position, velocity))| EstimationError {
                    obstacle_id: *id,
                    position: position.stats(),
                    velocity: velocity.stats(),
                })
                .collect(),
        }
    }
}

/// True when the planner avoided an obstacle in the cycle of `g`: its force field had one
/// inside the avoidance onset, or its guard replaced the proposed command (see
/// `auv_planner::extensions`). The cross-track statistics inside and outside avoidance split
/// on this.
pub fn avoiding(g: &Guidance) -> bool {
    g.obstacle_count > 0 || g.layers & ipc_types::layer_bits::GUARD != 0
}

/// Clearance of the vehicle at `p` to obstacle `o`: centre distance minus the obstacle's
/// radius, m (negative inside the sphere).
pub fn clearance_m(p: &Vector3<f64>, o: &Obstacle) -> f64 {
    (Vector3::from(o.position_m) - p).norm() - o.radius_m
}

/// Distance from `p` to the polyline through `waypoints` (to the point itself when there is
/// only one).
pub fn distance_to_polyline(p: &Vector3<f64>, waypoints: &[[f64; 3]]) -> f64 {
    let points: Vec<Vector3<f64>> = waypoints.iter().map(|w| Vector3::from(*w)).collect();
    match points.as_slice() {
        [] => 0.0,
        [only] => (p - only).norm(),
        _ => points
            .windows(2)
            .map(|leg| {
                let (a, b) = (leg[0], leg[1]);
                let ab = b - a;
                let t = if ab.norm_squared() > 0.0 {
                    ((p - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                (p - (a + ab * t)).norm()
            })
            .fold(f64::INFINITY, f64::min),
    }
}

impl std::fmt::Display for Summary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "  cycles               {:>10}  ({:.1} s simulated)",
            self.cycles, self.sim_time_s
        )?;
        match self.time_to_last_waypoint_s {
            Some(t) => writeln!(f, "  last waypoint        {t:>10.1} s")?,
            None => writeln!(f, "  last waypoint           not reached")?,
        }
        writeln!(
            f,
            "  goal                 {:>10.1} m from the last waypoint at the end ({})",
            self.final_distance_to_goal_m,
            if self.goal_reached {
                "within the acceptance radius"
            } else {
                "OUTSIDE the acceptance radius"
            }
        )?;
        writeln!(f, "  path length          {:>10.1} m", self.path_length_m)?;
        writeln!(
            f,
            "  cross-track error    {:>10.2} m RMS, {:.2} m max (overall)",
            self.cross_track.rms_m, self.cross_track.max_m
        )?;
        writeln!(
            f,
            "                       {:>10.2} m RMS, {:.2} m max (outside avoidance, {} cycles)",
            self.cross_track_outside_avoidance.rms_m,
            self.cross_track_outside_avoidance.max_m,
            self.cross_track_outside_avoidance.samples
        )?;
        writeln!(
            f,
            "                       {:>10.2} m RMS, {:.2} m max (inside avoidance, {} cycles)",
            self.cross_track_inside_avoidance.rms_m,
            self.cross_track_inside_avoidance.max_m,
            self.cross_track_inside_avoidance.samples
        )?;
        if let Some(t) = self.track_regained_s {
            writeln!(
                f,
                "  track regained       {t:>10.1} s after passing the last obstacle (within {TRACK_BAND_M} m for good)"
            )?;
        }
        writeln!(
            f,
            "  course swing         {:>10.0} deg{}",
            self.course_swing_deg,
            if self.course_swing_deg >= 360.0 {
                "  the vehicle turned a full circle"
            } else {
                ""
            }
        )?;
        for c in &self.clearances {
            let flag = if c.collided() {
                "  COLLISION: inside the obstacle's sphere"
            } else if c.circles_met() {
                "  the vehicle's circle met the sphere"
            } else {
                ""
            };
            writeln!(
                f,
                "  obstacle {:<4}        {:>10.1} m clearance, {:.1} m beyond the vehicle circle, at {:.1} s{flag}",
                c.obstacle_id, c.min_clearance_m, c.margin_m, c.at_time_s
            )?;
        }
        for e in &self.estimation {
            writeln!(
                f,
                "  tracks of obstacle {:<3} {:>8.2} m RMS position error of confirmed tracks ({:.2} max), {:.2} m/s RMS velocity error, {} track-cycles",
                e.obstacle_id, e.position.rms_m, e.position.max_m, e.velocity.rms_m, e.position.samples
            )?;
        }
        for (name, fin) in [("rudder", &self.rudder), ("stern plane", &self.stern)] {
            writeln!(
                f,
                "  {name:<12}         {:>10.2} deg mean |angle|, {:.1} s saturated, {:.2} deg/s mean |command rate|",
                fin.mean_abs_deg, fin.saturated_s, fin.mean_abs_cmd_rate_dps
            )?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests;
