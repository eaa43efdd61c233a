//! The plant process's computation, cycle by cycle, without its clock or its topics.

use crate::{nav_sample, truth_sample, FinDemand, Plant, StepError, VehicleState, World};
use auv_stage_config::plant::{PlantConfigError, PlantProcessConfig, ProcessConfigError};
use ipc_types::{
    actuator_flags, end_reason, mission_status, timing_flags, Actuators, FinCommand, Header,
    NavState, ObstacleTruth, ProcessKind, StageTiming,
};

/// Why the plant stage could not start or go on.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlantStageError {
    #[error(transparent)]
    Config(#[from] ProcessConfigError),
    #[error(transparent)]
    Plant(#[from] PlantConfigError),
    #[error(transparent)]
    Step(#[from] StepError),
}

/// What the plant applies in a cycle: the fin command of the cycle, or, when it missed its
/// deadline, the last good one, or centred fins once that is older than the hold timeout.
#[derive(Debug, Clone, PartialEq)]
pub struct FinHold {
    last_good: FinDemand,
    last_good_cycle: Option<u64>,
    hold_cycles: u64,
}

impl FinHold {
    /// Holds a missed command for `hold_timeout_s` (rounded up to whole cycles of `period_s`).
    pub fn new(hold_timeout_s: f64, period_s: f64) -> FinHold {
        FinHold {
            last_good: FinDemand::default(),
            last_good_cycle: None,
            hold_cycles: (hold_timeout_s / period_s).ceil() as u64,
        }
    }

    /// The demand for cycle `k` (`fin`: its command, `None` when it missed its deadline) and
    /// the timing flags that say how it was chosen.
    pub fn demand(&mut self, k: u64, fin: Option<&FinCommand>) -> (FinDemand, u32) {
        if let Some(f) = fin {
            self.last_good = FinDemand {
                rudder_rad: f.rudder_cmd_rad,
                stern_rad: f.stern_cmd_rad,
            };
            self.last_good_cycle = Some(k);
            return (self.last_good, 0);
        }
        let since = self
            .last_good_cycle
            .map_or(u64::MAX, |c| k.saturating_sub(c));
        if since > self.hold_cycles {
            (
                FinDemand::default(),
                timing_flags::FIN_MISSED | timing_flags::FINS_CENTRED,
            )
        } else {
            (self.last_good, timing_flags::FIN_MISSED)
        }
    }
}

/// How a cycle of the plant ended: the timing sample's `end_reason` and `flags`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Advanced {
    /// One of `ipc_types::end_reason`: `NONE` while the run goes on.
    pub end_reason: u32,
    /// `ipc_types::timing_flags` of the fins applied.
    pub flags: u32,
}

/// What the safe state leaves: the samples of the cycle after the abort, all of one header.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SafeState {
    pub nav: NavState,
    pub actuators: Actuators,
    /// The timing sample that ends the run (`end_reason::ABORTED`).
    pub timing: StageTiming,
}

/// The plant process's computation: the vehicle, the obstacles and the fin hold of a run, from
/// the cycle it starts at (0, or where a restarted plant resumes) to the time limit. The
/// process publishes [`PlantStage::nav`], [`PlantStage::truth`] and [`PlantStage::actuators`]
/// of a cycle, waits for its fin command and hands it (or its absence) to
/// [`PlantStage::advance`]; an abort goes through [`PlantStage::safe_state`]. Nothing here
/// reads a clock or a topic.
#[derive(Debug, Clone)]
pub struct PlantStage {
    plant: Plant,
    world: World,
    hold: FinHold,
    period_s: f64,
    first_cycle: u64,
    max_cycles: u64,
    /// The fin demand the plant last stepped with, saturated at the fin limit.
    applied: FinDemand,
}

impl PlantStage {
    /// Validates `config` and sets the vehicle and the world where the run starts or resumes.
    pub fn new(config: &PlantProcessConfig) -> Result<PlantStage, PlantStageError> {
        config.validate()?;
        let period_s = config.control_period_s;
        let first_cycle = config.resume.as_ref().map_or(0, |r| r.cycle);
        let start_s = first_cycle as f64 * period_s;
        let plant = match &config.resume {
            Some(resume) => Plant::resume(
                config.plant.clone(),
                &VehicleState::resumed_at(resume, start_s),
            )?,
            None => Plant::new(config.plant.clone(), config.initial)?,
        };
        let mut world =
            World::from_obstacles(&config.obstacles).map_err(ProcessConfigError::from)?;
        world.set_time(start_s)?;
        Ok(PlantStage {
            plant,
            world,
            hold: FinHold::new(config.fin_hold_timeout_s, period_s),
            period_s,
            first_cycle,
            max_cycles: config.max_cycles(),
            applied: FinDemand::default(),
        })
    }

    /// The cycle the stage publishes first.
    pub fn first_cycle(&self) -> u64 {
        self.first_cycle
    }

    /// One past the last cycle of the run (the time limit).
    pub fn end_cycle(&self) -> u64 {
        self.max_cycles
    }

    /// The header of cycle `k`.
    pub fn header(&self, k: u64) -> Header {
        Header::new(k, k as f64 * self.period_s)
    }

    /// The navigation state at the start of cycle `k`.
    pub fn nav(&self, k: u64) -> NavState {
        nav_sample(self.header(k), self.plant.state())
    }

    /// The obstacle truth at the start of cycle `k`.
    pub fn truth(&self, k: u64) -> ObstacleTruth {
        truth_sample(self.header(k), &self.world)
    }

    /// The actuators at the start of cycle `k`: the fins and the demand they move toward, the
    /// propeller and the speed its loop holds.
    pub fn actuators(&self, k: u64) -> Actuators {
        self.actuators_at(self.header(k))
    }

    fn actuators_at(&self, header: Header) -> Actuators {
        let state = self.plant.state();
        let limit = self.plant.fin_limit_rad();
        let saturated = |demand: f64, bit: u32| {
            if demand.abs() >= limit {
                bit
            } else {
                0
            }
        };
        Actuators {
            header,
            rudder_rad: state.rudder_rad,
            stern_rad: state.stern_rad,
            rudder_demand_rad: self.applied.rudder_rad,
            stern_demand_rad: self.applied.stern_rad,
            propeller_radps: state.propeller_radps,
            speed_reference_mps: self.plant.speed_reference_mps(),
            flags: saturated(self.applied.rudder_rad, actuator_flags::RUDDER_SATURATED)
                | saturated(self.applied.stern_rad, actuator_flags::STERN_SATURATED),
            _reserved: 0,
        }
    }

    /// Ends cycle `k` with its fin command (`None`: it missed its deadline or was refused):
    /// chooses the demand through the fin hold, says whether the run ends here (the mission
    /// complete or a waypoint missed by the command, or the time limit) and, when it does not,
    /// advances the vehicle and the world by one control period.
    pub fn advance(
        &mut self,
        k: u64,
        fin: Option<&FinCommand>,
    ) -> Result<Advanced, PlantStageError> {
        let (demand, flags) = self.hold.demand(k, fin);
        let end_reason = match fin.map(|f| f.status) {
            Some(mission_status::COMPLETE) => end_reason::MISSION_COMPLETE,
            Some(mission_status::MISSED) => end_reason::WAYPOINT_MISSED,
            _ if k + 1 >= self.max_cycles => end_reason::TIME_LIMIT,
            _ => end_reason::NONE,
        };
        if end_reason == end_reason::NONE {
            self.plant.step(demand, self.period_s)?;
            self.world.step(self.period_s)?;
            self.applied = self.plant.saturate(demand);
        }
        Ok(Advanced { end_reason, flags })
    }

    /// The safe state of a mission aborted in cycle `k`: rudder amidships, stern plane to full
    /// rise (negative in the NPS AUV II convention: nose up), propeller push off, for one
    /// control period. Returns the samples of cycle `k + 1` that say where that leaves the
    /// vehicle and end the run.
    pub fn safe_state(&mut self, k: u64) -> Result<SafeState, PlantStageError> {
        self.plant.set_speed_reference(0.0)?;
        let demand = FinDemand {
            rudder_rad: 0.0,
            stern_rad: -self.plant.fin_limit_rad(),
        };
        self.plant.step(demand, self.period_s)?;
        self.world.step(self.period_s)?;
        self.applied = self.plant.saturate(demand);
        // The time of the cycle after `k` as the plant's clock counts it: `k`'s time plus one
        // period (not `(k + 1) * period`, which can differ in the last bit).
        let next = Header::new(k + 1, k as f64 * self.period_s + self.period_s);
        Ok(SafeState {
            nav: nav_sample(next, self.plant.state()),
            actuators: self.actuators_at(next),
            timing: StageTiming {
                header: next,
                process: ProcessKind::Plant as u32,
                end_reason: end_reason::ABORTED,
                flags: timing_flags::SAFE_STATE,
                ..StageTiming::default()
            },
        })
    }
}
