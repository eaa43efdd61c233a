//! auv-plant: the simulated vehicle and its world. [`Plant`] integrates the six-degree-of-freedom
//! NPS AUV II model (Healey & Lienard 1993; 5.3 m, 5.4 t, rudder and stern plane) with its fin
//! actuators and a propeller speed loop; [`VehicleState`] is what it reports, [`FinDemand`] what
//! it takes, [`PlantConfig`] its tunables and [`InitialCondition`] its start. [`World`] holds the
//! spherical [`Obstacle`]s moving at constant velocity. Everything is deterministic: no clock,
//! no randomness, no IO.
//!
//! # Model
//!
//! The equations and the published non-dimensional coefficients are in [`coefficients`] (with
//! sources) and the `dynamics` module: the Healey & Lienard hydrodynamic and control terms,
//! strip-theory cross-flow drag, weight and buoyancy, rigid-body Newton-Euler dynamics with the
//! added-mass matrix, and zyx Euler kinematics, integrated by classical RK4 at the fixed
//! substep [`PlantConfig::rk4_substep_s`] (0.01 s by default). [`Plant::step`] holds the fin
//! demand over the step (zero-order hold) and takes `ceil(dt / substep)` equal substeps. The
//! bow planes of the model are held at zero.
//!
//! # Frames and units
//!
//! World frame NED: x north, y east, z down (depth). Body frame: x forward, y starboard, z down,
//! origin at the centre of buoyancy. Euler angles zyx: roll phi (positive starboard down),
//! pitch theta (positive nose up), yaw psi (from north toward east, reported wrapped to
//! (-pi, pi]). Body velocities (u, v, w) m/s, rates (p, q, r) rad/s, fin angles rad, shaft speed
//! rad/s.
//!
//! # Sign conventions of the fins (the model's, from the signs of its coefficients)
//!
//! - **Rudder**: `Ydr = +0.027`, `Ndr = -0.013`. A **positive rudder angle** pushes the stern
//!   to starboard and yaws the nose to **port**: yaw rate `r < 0`, heading decreases. (So a
//!   positive rudder is trailing edge to port.) To turn to starboard, command a negative rudder.
//! - **Stern plane**: `Zds = -0.073`, `Mds = -0.041`. A **positive stern-plane angle** pushes the
//!   stern up and pitches the nose **down**: pitch rate `q < 0`, the vehicle **dives** (depth
//!   increases). (A positive stern plane is trailing edge down.) To climb, command a negative
//!   stern plane.
//!
//! A controller acting on `error = command - measured` therefore needs negative gains, which is
//! what the paper's autopilot uses (rudder Kp -1.3, stern Kp -7). The tests pin both signs.
//!
//! # Fins
//!
//! Both fins: the demand is saturated at [`PlantConfig::fin_limit_deg`] (23 deg, the paper's);
//! the actual angle follows it with a first-order lag ([`PlantConfig::fin_time_constant_s`],
//! 0.1 s as in the MSS model) whose rate is clamped at [`PlantConfig::fin_rate_limit_dps`]
//! (10 deg/s, the paper's). With a 0.1 s lag the rate limit governs every change larger than
//! 1 deg. The actual angle never exceeds the limit (mechanical stop).
//!
//! # Propeller and speed
//!
//! Surge is held at [`PlantConfig::surge_speed_mps`] (3 m/s, the paper's) by a PI speed loop
//! with feed-forward on the propeller shaft. The model's propeller law gives a steady speed of
//! `0.012 n` (n in rad/s), so 3 m/s needs 2387 rpm, above the model's own 1500 rpm limit
//! (1.88 m/s). The default limit is **4000 rpm**: the full-rudder turn at 3 m/s needs 3804 rpm
//! (measured), so 4000 rpm holds the paper's constant 3 m/s even there, with a little margin
//! for acceleration; the top straight speed becomes 5.0 m/s. In straight running the steady
//! speed is exactly the set speed (the loop has integral action; the test pins 3 m/s to 1e-9).
//!
//! # Validation (the tests, numbers measured with the default config)
//!
//! - Positive rudder: `r < 0` (port turn); positive stern plane: `q < 0`, depth increases.
//! - Steady speed 3.000 m/s straight (shaft 2387 rpm), and from rest within 0.01 m/s by 60 s.
//! - Full-rudder (23 deg) turning circle: steady horizontal diameter 28.5 m = 5.4 vehicle
//!   lengths, yaw rate 0.202 rad/s, surge held at 3 m/s (shaft 3804 rpm). The turn makes the
//!   free vehicle roll 11.6 deg outboard, pitch 13 deg nose up and climb about 0.6 m/s (the
//!   model's turn coupling; the autopilot's pitch loop takes it out). 5 deg rudder: 110 m.
//! - Fin rates never exceed 10 deg/s, angles never 23 deg.
//!
//! [`PlantProcessConfig`] is what the plant process is started with, and [`PlantStage`] its
//! computation cycle by cycle (the fin hold, the end of the run, the safe state) without its
//! clock or topics; the process's wiring is the `auv` package's `src/child/plant.rs`.
//!
//! The configuration (the tunables, the start, the process's configuration, the launch file's
//! obstacles, their checks) and the [`coefficients`] are data, defined in `auv-stage-config`
//! so that reading a launch file needs no model, and re-exported here: [`World::new`] and
//! [`PlantProcessConfig::validate`] refuse obstacles through the same check.

mod dynamics;
mod plant;
mod samples;
mod stage;
mod world;

pub use auv_stage_config::plant::coefficients;
pub use auv_stage_config::plant::{
    radps_to_rpm, rpm_to_radps, self_propulsion_rpm, ClockMode, InitialCondition, PlantConfig,
    PlantConfigError, PlantProcessConfig, ProcessConfigError, ResumePoint, WorldError,
    WorldObstacle, FIN_HARDWARE_LIMIT_DEG, MAX_RK4_SUBSTEP_S, MIN_SUBSTEPS_PER_TIME_CONSTANT,
    MIN_TURNING_RADIUS_M,
};
pub use plant::{wrap_angle_rad, FinDemand, Plant, StepError, VehicleState};
pub use samples::{nav_sample, truth_sample};
pub use stage::{Advanced, FinHold, PlantStage, PlantStageError, SafeState};
pub use world::{Obstacle, World, WORLD_MAX_STEP_S};

#[cfg(test)]
mod tests;
