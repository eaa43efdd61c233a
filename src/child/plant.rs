//! `auv-plant`: the plant process, the clock of a run. It waits for the supervisor's start,
//! then each cycle `k` publishes [`NavState`], [`ObstacleTruth`] and [`Actuators`], waits for the
//! [`FinCommand`] of cycle `k`, advances [`auv_plant::PlantStage`] (the vehicle and the world)
//! by one control period and reports its [`ipc_types::StageTiming`]: the runtime's
//! [`auv_runtime::run_clock`]. In lockstep it waits for the fin command however long it takes;
//! in real time it publishes at absolute ticks of the wall clock and waits at most the
//! end-to-end deadline, then applies the last good command (and centred fins once that is older
//! than the hold timeout), flagging the cycle. It ends the run (the timing sample's
//! `end_reason`) when the fin command says the mission is complete or the time limit is
//! reached, then waits for SIGTERM. Its configuration ([`auv_plant::PlantProcessConfig`]) comes
//! on standard input.

use auv_plant::{ClockMode, PlantProcessConfig, PlantStage};
use auv_runtime::{apply_fault, ClockPace, ClockStage, CycleEnd, FaultEffect, Output};
use ipc_types::{
    timing_flags, Actuators, FinCommand, NavState, ObstacleTruth, ProcessKind, StageTiming,
};
use std::process::ExitCode;

/// The plant stage and the topics it publishes.
struct Plant {
    stage: PlantStage,
    nav: Output<NavState>,
    truth: Output<ObstacleTruth>,
    actuators: Output<Actuators>,
}

impl ClockStage<FinCommand> for Plant {
    type Error = anyhow::Error;

    fn first_cycle(&self) -> u64 {
        self.stage.first_cycle()
    }

    fn end_cycle(&self) -> u64 {
        self.stage.end_cycle()
    }

    fn publish(&mut self, k: u64, fault: Option<FaultEffect>) -> anyhow::Result<u32> {
        // Injected faults of the plant act on the truth it publishes (and on its own pace).
        let mut truth = self.stage.truth(k);
        let flags = fault.map_or(0, |effect| apply_fault(effect, &mut truth));
        self.nav.publish(&self.stage.nav(k))?;
        self.actuators.publish(&self.stage.actuators(k))?;
        if flags & timing_flags::OUTPUT_DROPPED == 0 {
            self.truth.publish(&truth)?;
        }
        Ok(flags)
    }

    fn advance(&mut self, k: u64, fin: Option<&FinCommand>) -> anyhow::Result<CycleEnd> {
        let cycle = self.stage.advance(k, fin)?;
        Ok(CycleEnd {
            header: self.stage.header(k),
            end_reason: cycle.end_reason,
            flags: cycle.flags,
        })
    }

    fn safe_state(&mut self, k: u64) -> anyhow::Result<StageTiming> {
        let end = self.stage.safe_state(k)?;
        self.nav.publish(&end.nav)?;
        self.actuators.publish(&end.actuators)?;
        Ok(end.timing)
    }

    fn reconnect(&self) -> anyhow::Result<()> {
        self.nav.update_connections()?;
        self.truth.update_connections()?;
        self.actuators.update_connections()?;
        Ok(())
    }
}

pub fn main() -> ExitCode {
    auv_runtime::child_main(ProcessKind::Plant, |node, config: PlantProcessConfig| {
        let pace = match config.clock {
            ClockMode::Lockstep => ClockPace::Lockstep,
            ClockMode::Realtime => ClockPace::RealTime {
                period_ns: (config.control_period_s * 1e9).round() as u64,
                deadline_ns: (config.fin_deadline_s * 1e9).round() as u64,
            },
        };
        let mut plant = Plant {
            stage: PlantStage::new(&config)?,
            nav: node.publisher()?,
            truth: node.publisher()?,
            actuators: node.publisher()?,
        };
        auv_runtime::run_clock(node, pace, &mut plant)
    })
}
