//! `auv campaign`: many variants of a base launch file, flown side by side as real runs, and
//! one report. [`CampaignFile`] is the campaign file (a base launch file, named variants and
//! grids over launch keys, and an [`EncounterSpec`] for the seeded encounter generator of
//! [`encounter`]); [`plan`] turns it into [`RunSpec`]s, complete launch texts checked like any
//! launch file; [`runner::run_all`] flies them `jobs` at a time through `auv run`, resumably
//! (or, for tuning, each inside the campaign's process with the same libraries: [`inprocess`]);
//! each run's [`RunResult`] comes from its own summary and exit code and the encounter's
//! avoidability ([`avoidability`], a kinematic search with the vehicle's limits measured from
//! the plant, [`limits`]); [`stats`] adds them up per variant and class with Wilson
//! intervals into a [`CampaignReport`], and [`plots`] draws it. A campaign can be flown in
//! shards ([`Shard`], `k mod N`, named by a batch scheduler's environment), each into its own
//! folder; a [`folder`] names its campaign, and [`folder::merge`] joins the shards' results
//! into the campaign's.
//!
//! Everything but [`runner`] and [`inprocess`] is pure: planning, assessing and counting are functions of the
//! files' contents.

pub mod avoidability;
mod campaign;
pub mod encounter;
pub mod folder;
pub mod inprocess;
pub mod limits;
mod plan;
pub mod plots;
mod result;
pub mod runner;
pub mod shard;
mod spec;
pub mod stats;

pub use campaign::{Assessor, Campaign, CampaignReport, FailedRun};
pub use encounter::{Encounter, EncounterClass, EncounterSpec};
pub use plan::{fnv1a_hex, plan, RunSpec, RUN_LOG_DIR};
pub use result::{Avoidability, ObstacleResult, Outcome, RunMetrics, RunResult};
pub use shard::{Shard, ShardError};
pub use spec::{Axis, CampaignError, CampaignFile, CampaignSettings, KeepLogs, Variant};
