//! The fuzzy engine's fixed capacities: terms per variable, premises per rule, and what the
//! centroid's fixed-size arrays hold.

pub use auv_stage_config::planner::terms::{MAX_INPUTS, MAX_TERMS};

/// Breakpoints of the clipped output terms: each bounded term contributes its feet and the two
/// points where its edges reach the clip level.
pub(super) const MAX_BREAKPOINTS: usize = 4 * MAX_TERMS;
/// Crossings of the lines of the clipped terms inside one piece between breakpoints: one per
/// pair of terms.
pub(super) const MAX_CROSSINGS: usize = MAX_TERMS * (MAX_TERMS - 1) / 2;
