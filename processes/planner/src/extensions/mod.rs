//! The planner's extensions of the paper: layers around the force field that make it a
//! planner people can fly, each switchable on its own (`[planner.extensions]`).
//!
//! The paper's method (Eqs. 2-3, Tables I-III, or the baseline VFF) stays the core: it
//! proposes a heading and a pitch from the resultant `R`. The layers, in the order they act:
//!
//! * [`ArrivalConfig`] (`arrival`): a waypoint is reached only within the acceptance radius.
//!   The paper's plane rule (a leg ends when the along-track position passes its end) called
//!   missions complete tens of metres from the goal; here passing the plane outside the radius
//!   is a miss: the planner flies out past the waypoint and approaches it again along a leg it
//!   can fly, and after `max_approaches` misses it gives up ([`MissionStatus::Missed`]), which
//!   ends the run with its own exit code.
//! * [`TrackConfig`] (`track`): the track part of the command follows the leg by line of
//!   sight (pitch = the leg's own flight-path angle plus `atan(offset / lookahead)`, the
//!   heading likewise), so a steep track (the paper's dives at 35 deg) is regained from above
//!   or below at the angle the vehicle can fly, instead of at the 10 deg or so the fuzzy beta of
//!   Table II allows against alpha, and the vehicle is back on the track within a minute of an
//!   avoidance instead of two.
//! * [`GuardConfig`] (`guard`): foresight. A velocity-obstacle check of the commanded
//!   direction against every obstacle's predicted motion (the tracks' velocities): when flying
//!   it would bring the vehicle within `margin_m` of the vehicle circle meeting a sphere within
//!   `horizon_s`, the nearest safe direction is flown instead, passing each obstacle on the
//!   side first chosen for it (committed until the obstacle recedes: no weaving, no circling),
//!   with a tie broken to starboard as the collision regulations do (a head-on or on-track
//!   obstacle, where the force field's attraction, track keeping and repulsion are collinear
//!   and balance).
//!
//! `profile = "paper"` turns every layer off unless a layer's table says `enabled = true`:
//! the planner is then exactly the paper's. The default profile, `"extended"`, turns them all
//! on.
//!
//! [`MissionStatus::Missed`]: crate::MissionStatus::Missed

mod arrival;
mod guard;
mod track;

pub use arrival::{Arrival, ArrivalStep};
pub use auv_stage_config::planner::extensions::{
    ArrivalConfig, ExtensionsConfig, GuardConfig, Profile, TrackConfig,
};
pub use guard::{Guard, GuardDecision, GuardInput};
pub use track::line_of_sight;

/// The bits of `Guidance::layers`, stated with the sample in `ipc-types`.
pub use ipc_types::layer_bits;
