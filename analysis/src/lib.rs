//! A run's numbers, computed from its samples alone, so the live run, a report of its log and
//! a campaign give the same figures from the same code.
//!
//! [`Metrics`] is fed every cycle's samples in order and yields the run's [`Summary`] (least
//! clearance per obstacle, the goal, the course swing, cross-track error inside and outside
//! avoidance, the track regained, fin activity, the tracks' estimation error); [`MetricsSetup`]
//! is what it needs to know of the run ([`RunSetup`] with the deadlines, as a log records it), and a [`Cycle`] the samples of one cycle it reads. [`TimingReport`] checks every stage's timing sample
//! against the [`Budgets`] as it arrives (a [`timing::Miss`]) and summarises the run as a
//! [`TimingSummary`], its distributions kept in fixed-size [`histogram::LatencyHistogram`]s. No IO,
//! no clock, no IPC: the samples are all it reads.

mod cycle;
mod distribution;
pub mod histogram;
pub mod metrics;
pub mod timing;

pub use metrics::{Cycle, Metrics, MetricsSetup, Summary};
pub use timing::{Budgets, TimingReport, TimingSummary};

/// What the analysis of a run needs of its launch file: the mission's name, the metrics' setup
/// and the deadlines. The run records it in its log (`auv_vocabulary::log_metadata::RUN_SETUP`),
/// so a reader of the log computes the run's numbers with the values the run used, without
/// reading (or knowing the rules of) the launch file.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RunSetup {
    pub mission: String,
    pub metrics: MetricsSetup,
    pub budgets: Budgets,
}

impl RunSetup {
    /// The control period, s.
    pub fn control_period_s(&self) -> f64 {
        self.metrics.period_s
    }
}
