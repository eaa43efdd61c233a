//! The autopilot process's computation, [`AutopilotStage`]; what the process is started with,
//! [`AutopilotProcessConfig`], is data in `auv-stage-config`.

use crate::StepError;
use crate::{Autopilot, AutopilotInput, AutopilotOutput};
use auv_stage_config::autopilot::{AutopilotConfigError, AutopilotProcessConfig};
use ipc_types::{FinCommand, Guidance, Header, NavState};

/// The autopilot process's computation: [`Autopilot::step`] on the guidance and the vehicle
/// state of one cycle, written into a [`FinCommand`] sample. The first cycle (at the start or
/// after a restart) goes on from where the fins stand; a step that fails holds the last command.
pub struct AutopilotStage {
    autopilot: Autopilot,
    period_s: f64,
    last: AutopilotOutput,
    first: bool,
}

impl AutopilotStage {
    pub fn new(config: AutopilotProcessConfig) -> Result<AutopilotStage, AutopilotConfigError> {
        config.validate()?;
        Ok(AutopilotStage {
            autopilot: Autopilot::new(config.autopilot)?,
            period_s: config.control_period_s,
            last: AutopilotOutput::default(),
            first: true,
        })
    }

    /// The fin command of the cycle of `nav`, and the error of a step that was refused (the
    /// command then repeats the last one).
    pub fn step(&mut self, nav: &NavState, guidance: &Guidance) -> (FinCommand, Option<StepError>) {
        if std::mem::take(&mut self.first) {
            self.autopilot
                .start_from_fins(nav.rudder_rad, nav.stern_rad);
        }
        let input = AutopilotInput::from_body_rates(
            guidance.heading_cmd_rad,
            guidance.pitch_cmd_rad,
            nav.euler_rad,
            nav.rates_body_radps,
        );
        let error = match self.autopilot.step(input, self.period_s) {
            Ok(output) => {
                self.last = output;
                None
            }
            Err(error) => Some(error),
        };
        let command = FinCommand {
            header: Header::new(nav.header.cycle, nav.header.sim_time_s),
            rudder_cmd_rad: self.last.rudder_cmd_rad,
            stern_cmd_rad: self.last.stern_cmd_rad,
            heading_error_rad: self.last.heading_error_rad,
            pitch_error_rad: self.last.pitch_error_rad,
            status: guidance.status,
            ..FinCommand::default()
        };
        (command, error)
    }
}
