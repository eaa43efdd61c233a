//! The stateful planner: the current leg, the mission status and the last commands.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::algorithm::{Guide, Situation};
use crate::config::{PlannerConfig, PlannerConfigError};
use crate::forces::{assemble_forces, command_from_resultant, Command, Forces, PlaneMagnitude};
use crate::geometry::{Leg, ObstacleGeometry, TrackGeometry};
use crate::input::{ObstacleInput, VehicleInput};
use crate::MAX_OBSTACLES;

/// Where the mission stands.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum MissionStatus {
    /// Following a leg.
    #[default]
    Running,
    /// The last leg is finished. Final: the planner stays here and repeats its last commands.
    Complete,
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
        }
    }
}

/// The guidance layer: call [`Planner::step`] once per control cycle.
///
/// State: the current leg and the mission status only (plus the last output, which is what it
/// repeats when it cannot compute a new one). Deterministic: the same inputs in the same order
/// give the same outputs.
#[derive(Debug, Clone)]
pub struct Planner {
    config: PlannerConfig,
    guide: Guide,
    legs: Vec<Leg>,
    max_pitch_rad: f64,
    leg_index: usize,
    status: MissionStatus,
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
        Ok(Planner {
            config,
            guide,
            legs,
            max_pitch_rad,
            leg_index: 0,
            status: MissionStatus::Running,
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
    ///   is Complete.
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
        self.advance_legs(&vehicle.position_m);
        let leg = self.legs[self.leg_index];
        let track = TrackGeometry::compute(self.leg_index, &leg, vehicle);
        let guidance = match self.status {
            MissionStatus::Complete => self.complete(track),
            MissionStatus::Running => self.guide(vehicle, obstacles, track),
        };
        self.last = guidance.clone();
        guidance
    }

    fn leg_finished(&self, leg: &Leg, position_m: &Vector3<f64>) -> bool {
        (leg.end_m() - position_m).norm() <= self.config.acceptance_radius_m
            || leg.along_track_m(position_m) >= leg.length_m()
    }

    fn advance_legs(&mut self, position_m: &Vector3<f64>) {
        while self.status == MissionStatus::Running
            && self.leg_finished(&self.legs[self.leg_index], position_m)
        {
            if self.leg_index + 1 < self.legs.len() {
                self.leg_index += 1;
            } else {
                self.status = MissionStatus::Complete;
            }
        }
    }

    fn complete(&self, track: TrackGeometry) -> Guidance {
        Guidance {
            status: MissionStatus::Complete,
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
        }
    }

    fn guide(
        &self,
        vehicle: &VehicleInput,
        obstacles: &[ObstacleInput],
        track: TrackGeometry,
    ) -> Guidance {
        let mut considered = [ObstacleGeometry::default(); MAX_OBSTACLES];
        let mut obstacle_count = 0;
        let mut obstacles_invalid = 0;
        for obstacle in obstacles.iter().take(MAX_OBSTACLES) {
            if !obstacle.is_valid() {
                obstacles_invalid += 1;
                continue;
            }
            let geometry =
                ObstacleGeometry::compute(vehicle, obstacle, &track, self.config.vehicle_radius_m);
            if geometry.d_rel_m < self.config.avoidance_radius_m {
                // At most MAX_OBSTACLES entries are read, so the slot exists.
                considered[obstacle_count] = geometry;
                obstacle_count += 1;
            }
        }
        let considered = &considered[..obstacle_count];
        let magnitudes = self.guide.magnitudes(&Situation {
            vehicle,
            track: &track,
            obstacles: considered,
        });
        let (forces, each) = assemble_forces(&track, considered, &magnitudes);
        let command = command_from_resultant(
            &forces.resultant,
            self.last.heading_cmd_rad,
            self.last.pitch_cmd_rad,
            self.max_pitch_rad,
        );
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
        }
    }
}
