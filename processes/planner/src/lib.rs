//! The AUV's guidance layer: the virtual force field planner of Kwon, Cho and Joh, "Collision
//! Avoidance of Moving Obstacles for Underwater Robots". Each control cycle a [`Planner`]
//! takes the vehicle's state ([`VehicleInput`]) and the tracked obstacles ([`ObstacleInput`],
//! at most [`MAX_OBSTACLES`]) and returns a [`Guidance`]: the heading and pitch commands for the
//! autopilot, from the resultant `R = F_a + F_p + sum_i F_ri` (paper Eq. 2, with
//! `F_a = alpha e_a`, `F_p = beta e_p`, `F_ri = gamma_i e_ri`, Eq. 3), together with the forces,
//! magnitudes, track and obstacle figures that explain them. [`PlannerConfig`] (validated,
//! read from the launch file) holds the waypoints, radii, pitch limit and the [`Algorithm`]
//! that chooses alpha, beta and gamma: [`Algorithm::Vff`] (constant magnitudes, the paper's
//! baseline) or [`Algorithm::Mvff`] (the paper's fuzzy MVFF, [`mvff`], on the Mamdani engine
//! of [`fuzzy`]). The geometry ([`TrackGeometry`], [`ObstacleGeometry`]) and the force
//! assembly ([`assemble_forces`], [`command_from_resultant`]) are shared by all algorithms.
//! Around the paper's method, [`extensions`] adds switchable layers (arrival within the
//! acceptance radius, line-of-sight track keeping in the vertical plane, a velocity-obstacle
//! guard with a committed side and a starboard tie-break); `profile = "paper"` turns them off.
//!
//! Pure computation: no IPC, no clock, no files, no randomness.
//!
//! # Frame and signs
//!
//! * World frame NED: x north, y east, z down, metres. The paper's z is up; launch files give
//!   positions in NED already (paper z = -100 m is NED z = 100 m).
//! * Heading (yaw) psi: 0 north, positive toward east; `heading_cmd_rad = atan2(R_y, R_x)` in
//!   (-pi, pi].
//! * Pitch theta: positive nose up (climbing, i.e. z decreasing);
//!   `pitch_cmd_rad = atan2(-R_z, hypot(R_x, R_y))`, clamped to +-`max_pitch_cmd_deg`.
//! * Cross-track components are the vehicle's coordinates in the leg's path frame: right
//!   positive when the vehicle is right of the track, down positive when it is below it (see
//!   [`geometry`] for the frame).
//! * Rates: `d_rel_rate_mps` negative while an obstacle closes in.
//! * Bearings relative to the vehicle: horizontal positive to starboard, vertical positive up.
//!
//! # Safety behaviour
//!
//! * A non-finite vehicle input repeats the previous output with a flag.
//! * A non-finite obstacle (or one with a negative radius or velocity deviation) is ignored
//!   and counted; entries past
//!   [`MAX_OBSTACLES`] are ignored and counted.
//! * A zero resultant keeps the previous heading and pitch; one with no horizontal part keeps
//!   the previous heading.
//! * An obstacle centred exactly on the vehicle repels along the leg's right-hand normal
//!   (horizontal, to starboard).
//! * Once Complete (or Missed), always so, with the last commands.

mod algorithm;
pub mod extensions;
mod forces;
pub mod fuzzy;
pub mod geometry;
mod input;
pub mod mvff;
mod planner;
mod situation;
mod stage;

pub use algorithm::Guide;
pub use auv_stage_config::planner::{Algorithm, PlannerConfig, PlannerConfigError, VffConfig};
pub use extensions::{ExtensionsConfig, Profile};
pub use forces::{
    assemble_forces, command_from_resultant, Command, Forces, Magnitudes, PlaneMagnitude,
    FORCE_EPSILON,
};
pub use geometry::{
    wrap_angle, Leg, ObstacleGeometry, TrackGeometry, LENGTH_EPSILON_M, SPEED_EPSILON_MPS,
};
pub use input::{ObstacleInput, VehicleInput};
pub use mvff::{Mvff, MvffConfig, Plane, PlaneScaling, TermSets};
pub use planner::{Guidance, MissionStatus, ObstacleTerm, Planner};
pub use situation::Situation;
pub use stage::{obstacle_input, PlannerStage};

/// The most obstacles the planner reads per cycle: the capacity of the IPC samples. Entries of
/// the input slice past this are ignored and counted in [`Guidance::obstacles_over_capacity`].
pub use auv_vocabulary::MAX_OBSTACLES;
