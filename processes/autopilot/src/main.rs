//! `auv-autopilot`: the fin autopilot process. Reads [`NavState`] and [`Guidance`] of each
//! cycle, runs the two PID loops of [`auv_autopilot::Autopilot`] and publishes the
//! [`FinCommand`] the plant applies. Its configuration
//! ([`auv_autopilot::AutopilotProcessConfig`]) comes on standard input.

use auv_autopilot::{Autopilot, AutopilotInput, AutopilotOutput, AutopilotProcessConfig};
use ipc_types::{FinCommand, Guidance, Header, NavState, ProcessKind};
use std::process::ExitCode;

fn run(node: &auv_runtime::Node, config: AutopilotProcessConfig) -> anyhow::Result<()> {
    config.validate()?;
    if !(config.control_period_s.is_finite() && config.control_period_s > 0.0) {
        anyhow::bail!(
            "control_period_s must be positive, not {}",
            config.control_period_s
        );
    }
    let mut autopilot = Autopilot::new(config.autopilot)?;
    let mut last = AutopilotOutput::default();
    let mut first = true;
    auv_runtime::run_stage::<NavState, Guidance, FinCommand>(node, |nav, guidance| {
        if std::mem::take(&mut first) {
            // Whether at the start or after a restart: go on from where the fins stand.
            autopilot.start_from_fins(nav.rudder_rad, nav.stern_rad);
        }
        let input = AutopilotInput::from_body_rates(
            guidance.heading_cmd_rad,
            guidance.pitch_cmd_rad,
            nav.euler_rad,
            nav.rates_body_radps,
        );
        match autopilot.step(input, config.control_period_s) {
            Ok(output) => last = output,
            // Validated samples cannot get here; hold the last command if they ever do.
            Err(error) => {
                tracing::warn!(%error, cycle = nav.header.cycle, "holding the last fin command")
            }
        }
        FinCommand {
            header: Header::new(nav.header.cycle, nav.header.sim_time_s),
            rudder_cmd_rad: last.rudder_cmd_rad,
            stern_cmd_rad: last.stern_cmd_rad,
            heading_error_rad: last.heading_error_rad,
            pitch_error_rad: last.pitch_error_rad,
            status: guidance.status,
            ..FinCommand::default()
        }
    })?;
    Ok(())
}

pub fn main() -> ExitCode {
    auv_runtime::child_main(ProcessKind::Autopilot, run)
}
