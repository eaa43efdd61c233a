//! What a cycle may cost: the `[deadlines]` section and the budgets it gives a run.

use crate::values::{non_negative_at_most, positive_at_most};
use ipc_types::ProcessKind;
use serde::{Deserialize, Serialize};

/// The `[deadlines]` section: what a cycle may cost. Every value is optional; the defaults are
/// fractions of the control period.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DeadlineSettings {
    /// From the navigation state published to the fin command received by the plant, s.
    /// Default: half the control period.
    pub end_to_end_s: Option<f64>,
    /// Execution budget of the plant per cycle, s. Default: a quarter of the period.
    pub plant_s: Option<f64>,
    /// Execution budget of the sonar, s. Default: a tenth of the period.
    pub sonar_s: Option<f64>,
    /// Execution budget of the planner, s. Default: a tenth of the period.
    pub planner_s: Option<f64>,
    /// Execution budget of the autopilot, s. Default: a tenth of the period.
    pub autopilot_s: Option<f64>,
    /// Execution budget of the logger per batch, s. Default: the whole period.
    pub logger_s: Option<f64>,
    /// A process that reports no timing sample for this many control periods while the run
    /// waits for it is hung (in real time; at least `min_hang_s`).
    pub hang_periods: u32,
    /// The shortest real-time hang limit, s of wall time, whatever the rate: at 10 kHz ten
    /// periods are a millisecond, less than the machine may take a CPU away (a shared host
    /// takes one for up to 70 ms). Default 0.25 s.
    pub min_hang_s: f64,
    /// In lockstep, where a cycle takes microseconds but a starved machine can pause a process
    /// for long, a process is hung when it answers nothing for this long, s of wall time.
    pub lockstep_hang_s: f64,
    /// Real time: after this long without a good fin command the plant centres the fins, s.
    pub fin_hold_timeout_s: f64,
}

/// Default share of the control period for the end-to-end deadline and each stage budget.
const DEFAULT_END_TO_END_SHARE: f64 = 0.5;
const DEFAULT_PLANT_SHARE: f64 = 0.25;
const DEFAULT_STAGE_SHARE: f64 = 0.1;
const DEFAULT_LOGGER_SHARE: f64 = 1.0;
const DEFAULT_HANG_PERIODS: u32 = 10;
const DEFAULT_MIN_HANG_S: f64 = 0.25;
const DEFAULT_LOCKSTEP_HANG_S: f64 = 5.0;
/// How long the plant holds the last good fin command before it centres the fins, s: long
/// enough to ride out a restart of the autopilot, short enough that a stale turn ends soon.
const DEFAULT_FIN_HOLD_TIMEOUT_S: f64 = 2.0;

impl Default for DeadlineSettings {
    fn default() -> Self {
        DeadlineSettings {
            end_to_end_s: None,
            plant_s: None,
            sonar_s: None,
            planner_s: None,
            autopilot_s: None,
            logger_s: None,
            hang_periods: DEFAULT_HANG_PERIODS,
            min_hang_s: DEFAULT_MIN_HANG_S,
            lockstep_hang_s: DEFAULT_LOCKSTEP_HANG_S,
            fin_hold_timeout_s: DEFAULT_FIN_HOLD_TIMEOUT_S,
        }
    }
}

impl DeadlineSettings {
    /// The budgets for a run with control period `period_s`.
    pub fn budgets(&self, period_s: f64) -> auv_analysis::Budgets {
        let ns = |v: Option<f64>, share: f64| (v.unwrap_or(share * period_s) * 1e9).round() as u64;
        let mut stage_ns = std::collections::BTreeMap::new();
        stage_ns.insert(ProcessKind::Plant, ns(self.plant_s, DEFAULT_PLANT_SHARE));
        stage_ns.insert(ProcessKind::Sonar, ns(self.sonar_s, DEFAULT_STAGE_SHARE));
        stage_ns.insert(
            ProcessKind::Planner,
            ns(self.planner_s, DEFAULT_STAGE_SHARE),
        );
        stage_ns.insert(
            ProcessKind::Autopilot,
            ns(self.autopilot_s, DEFAULT_STAGE_SHARE),
        );
        stage_ns.insert(ProcessKind::Logger, ns(self.logger_s, DEFAULT_LOGGER_SHARE));
        auv_analysis::Budgets {
            end_to_end_ns: ns(self.end_to_end_s, DEFAULT_END_TO_END_SHARE),
            stage_ns,
            period_ns: (period_s * 1e9).round() as u64,
        }
    }

    pub(crate) fn validate(&self) -> Result<(), (String, String)> {
        for (key, value) in [
            ("deadlines.end_to_end_s", self.end_to_end_s),
            ("deadlines.plant_s", self.plant_s),
            ("deadlines.sonar_s", self.sonar_s),
            ("deadlines.planner_s", self.planner_s),
            ("deadlines.autopilot_s", self.autopilot_s),
            ("deadlines.logger_s", self.logger_s),
        ] {
            if let Some(v) = value {
                positive_at_most(key, v, MAX_DEADLINE_S)?;
            }
        }
        positive_at_most(
            "deadlines.fin_hold_timeout_s",
            self.fin_hold_timeout_s,
            MAX_DEADLINE_S,
        )?;
        non_negative_at_most("deadlines.min_hang_s", self.min_hang_s, MAX_DEADLINE_S)?;
        positive_at_most(
            "deadlines.lockstep_hang_s",
            self.lockstep_hang_s,
            MAX_DEADLINE_S,
        )?;
        if self.hang_periods == 0 {
            return Err(("deadlines.hang_periods".into(), "must be at least 1".into()));
        }
        Ok(())
    }
}

/// Longest deadline or budget a launch file may set, s.
pub(crate) const MAX_DEADLINE_S: f64 = 60.0;
