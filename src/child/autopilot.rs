//! `auv-autopilot`: the fin autopilot process. Reads [`NavState`] and [`Guidance`] of each
//! cycle, runs the two PID loops of [`auv_autopilot::Autopilot`] and publishes the
//! [`FinCommand`] the plant applies. Its configuration
//! ([`auv_autopilot::AutopilotProcessConfig`]) comes on standard input.

use auv_autopilot::{AutopilotProcessConfig, AutopilotStage};
use ipc_types::{FinCommand, Guidance, NavState, ProcessKind};
use std::process::ExitCode;

fn run(node: &auv_runtime::Node, config: AutopilotProcessConfig) -> anyhow::Result<()> {
    let mut stage = AutopilotStage::new(config)?;
    auv_runtime::run_stage::<NavState, Guidance, FinCommand>(node, |nav, guidance| {
        let (command, error) = stage.step(nav, guidance);
        if let Some(error) = error {
            // Validated samples cannot get here; the command holds the last one if they ever do.
            tracing::warn!(%error, cycle = nav.header.cycle, "holding the last fin command");
        }
        command
    })?;
    Ok(())
}

pub fn main() -> ExitCode {
    auv_runtime::child_main(ProcessKind::Autopilot, run)
}
