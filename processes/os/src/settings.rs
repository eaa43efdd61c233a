//! What the supervisor tells every child about how to behave as a process of the run, beside
//! its own configuration: the `[process]` table of the configuration on standard input.

use crate::os::OsOptions;
use serde::{Deserialize, Serialize};
use std::time::Duration;

/// The table of a child's configuration (TOML on its standard input) that holds its
/// [`ProcessSettings`].
pub const PROCESS_TABLE: &str = "process";

/// A child's process settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ProcessSettings {
    /// CPU affinity, SCHED_FIFO priority, locked memory.
    pub os: OsOptions,
    /// How long a stage waits for its second input once the first input of a cycle is there,
    /// before it uses the last good one (and flags the cycle), s.
    pub input_timeout_s: f64,
    /// What a publisher does for a reader whose buffer is full.
    pub delivery: Delivery,
    /// Faults this process injects into itself, for fault-isolated testing.
    pub faults: Vec<InjectedFault>,
    /// 0: the process's inputs wake it when a sample arrives. Above 0: the process observes,
    /// it opens its inputs without a wake-up and reads them at least this often, s. A
    /// publisher then wakes only the stages that compute from its samples, never the logger
    /// or the supervisor, which keeps their wake-ups (and on another core the inter-processor
    /// interrupts) off the control loop's path.
    pub poll_interval_s: f64,
    /// The wall time between two cycles, s: the control period in real time, 0 in lockstep
    /// (a cycle comes when the last is done). A stage waiting for the next cycle then sleeps
    /// until that cycle is due instead of looking every input timeout.
    pub cycle_period_s: f64,
}

/// What a publisher does when a reader's buffer is full.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Delivery {
    /// Drops the sample for that reader at once: real time, where a stuck reader must not
    /// stall the control loop (the drop shows in the reader's own count of what it missed).
    #[default]
    Drop,
    /// Waits until the reader has room, for as long as the reader is connected and no stop
    /// was requested: lockstep, which can always wait and so never loses a sample. A dead
    /// reader's connection goes when the supervisor cleans up after it, a hung reader is the
    /// supervisor's to find and restart; the run is held meanwhile.
    Wait,
}

/// A fault a process injects into itself over a window of cycles.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InjectedFault {
    /// First cycle of the fault.
    pub from_cycle: u64,
    /// First cycle after it.
    pub until_cycle: u64,
    pub effect: FaultEffect,
}

/// What an injected fault does to each cycle of its window.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum FaultEffect {
    /// Computing the cycle takes this much longer, s.
    Slow { latency_s: f64 },
    /// The output is spoilt before it is published.
    Corrupt { value: ipc_types::Corruption },
    /// The output is not published (the timing sample says so).
    Drop,
}

/// Default input timeout, s: long enough that only a fault triggers it.
const DEFAULT_INPUT_TIMEOUT_S: f64 = 0.2;

impl Default for ProcessSettings {
    fn default() -> Self {
        ProcessSettings {
            os: OsOptions::default(),
            input_timeout_s: DEFAULT_INPUT_TIMEOUT_S,
            delivery: Delivery::default(),
            faults: Vec::new(),
            poll_interval_s: 0.0,
            cycle_period_s: 0.0,
        }
    }
}

impl ProcessSettings {
    pub fn validate(&self) -> Result<(), String> {
        self.os.validate()?;
        for (key, v) in [
            ("input_timeout_s", self.input_timeout_s),
            ("poll_interval_s", self.poll_interval_s),
            ("cycle_period_s", self.cycle_period_s),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(format!("{key} must be a finite number >= 0, not {v}"));
            }
        }
        Ok(())
    }

    /// The injected fault in force at `cycle`, if any.
    pub fn fault_at(&self, cycle: u64) -> Option<FaultEffect> {
        self.faults
            .iter()
            .find(|f| (f.from_cycle..f.until_cycle).contains(&cycle))
            .map(|f| f.effect)
    }

    pub fn input_timeout(&self) -> Duration {
        Duration::from_secs_f64(self.input_timeout_s)
    }

    /// The wall time between two cycles; `None` in lockstep.
    pub fn cycle_period(&self) -> Option<Duration> {
        (self.cycle_period_s > 0.0).then(|| Duration::from_secs_f64(self.cycle_period_s))
    }

    /// How often an observing process reads its inputs; `None` when its inputs wake it.
    pub fn poll_interval(&self) -> Option<Duration> {
        (self.poll_interval_s > 0.0).then(|| Duration::from_secs_f64(self.poll_interval_s))
    }
}
