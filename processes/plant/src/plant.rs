//! The vehicle simulator: [`Plant`], its [`VehicleState`], the [`FinDemand`] it takes and the
//! [`StepError`] a bad step gets.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::dynamics::{idx, rotation, Commands, Model, StateVector};
use auv_stage_config::plant::{InitialCondition, PlantConfig, PlantConfigError, ResumePoint};

/// `ceil(dt / h)` ignores this much of a substep, so that e.g. 0.1 s / 0.01 s gives 10 substeps
/// despite rounding, not 11.
const SUBSTEP_COUNT_TOLERANCE: f64 = 1e-9;

/// Wraps an angle to (-pi, pi].
pub use auv_vocabulary::wrap_angle_rad;

/// The fin angles the autopilot asks for, rad, in the model's sign convention (see the crate
/// docs). The plant saturates them at the fin limit.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FinDemand {
    /// Commanded rudder angle, rad; positive turns the vehicle to port.
    pub rudder_rad: f64,
    /// Commanded stern-plane angle, rad; positive pitches the nose down.
    pub stern_rad: f64,
}

/// The vehicle's state after the last step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct VehicleState {
    /// Simulation time since the start, s (the sum of the step lengths).
    pub time_s: f64,
    /// Position in NED (x north, y east, z down = depth), m.
    pub position_m: Vector3<f64>,
    /// zyx Euler angles `[roll phi, pitch theta, yaw psi]`, rad; pitch positive nose up, yaw
    /// from north toward east, wrapped to (-pi, pi].
    pub euler_rad: Vector3<f64>,
    /// Body velocity `[surge u, sway v, heave w]`, m/s.
    pub velocity_body_mps: Vector3<f64>,
    /// Body rates `[p, q, r]`, rad/s.
    pub rates_body_radps: Vector3<f64>,
    /// Actual rudder angle, rad.
    pub rudder_rad: f64,
    /// Actual stern-plane angle, rad.
    pub stern_rad: f64,
    /// Propeller shaft speed, rad/s.
    pub propeller_radps: f64,
}

impl VehicleState {
    /// The state a restarted plant goes on from: the numbers of `resume` at simulation time
    /// `time_s`.
    pub fn resumed_at(resume: &ResumePoint, time_s: f64) -> VehicleState {
        VehicleState {
            time_s,
            position_m: Vector3::from(resume.position_m),
            euler_rad: Vector3::from(resume.euler_rad),
            velocity_body_mps: Vector3::from(resume.velocity_body_mps),
            rates_body_radps: Vector3::from(resume.rates_body_radps),
            rudder_rad: resume.rudder_rad,
            stern_rad: resume.stern_rad,
            propeller_radps: resume.propeller_radps,
        }
    }

    /// Velocity over ground in NED, m/s.
    pub fn velocity_ned_mps(&self) -> Vector3<f64> {
        rotation(&self.euler_rad) * self.velocity_body_mps
    }

    /// Roll angle, rad.
    pub fn roll_rad(&self) -> f64 {
        self.euler_rad[0]
    }

    /// Pitch angle, rad, positive nose up.
    pub fn pitch_rad(&self) -> f64 {
        self.euler_rad[1]
    }

    /// Yaw (heading), rad, in (-pi, pi].
    pub fn yaw_rad(&self) -> f64 {
        self.euler_rad[2]
    }

    /// Depth (NED z), m.
    pub fn depth_m(&self) -> f64 {
        self.position_m[2]
    }

    fn from_vector(x: &StateVector, time_s: f64) -> VehicleState {
        VehicleState {
            time_s,
            position_m: Vector3::new(x[idx::X], x[idx::X + 1], x[idx::X + 2]),
            euler_rad: Vector3::new(x[idx::PHI], x[idx::THETA], x[idx::PSI]),
            velocity_body_mps: Vector3::new(x[idx::U], x[idx::U + 1], x[idx::U + 2]),
            rates_body_radps: Vector3::new(x[idx::P], x[idx::P + 1], x[idx::P + 2]),
            rudder_rad: x[idx::RUDDER],
            stern_rad: x[idx::STERN],
            propeller_radps: x[idx::SHAFT],
        }
    }
}

/// Why a step was refused. The state is left as it was.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum StepError {
    #[error("step length {0} s is not a finite number")]
    DtNotFinite(f64),
    #[error("step length {0} s is negative")]
    DtNegative(f64),
    #[error("step length {dt_s} s is longer than the {max_s} s allowed (`max_step_s`)")]
    DtTooLong { dt_s: f64, max_s: f64 },
    #[error("fin demand `{field}` is {value}, not a finite number")]
    DemandNotFinite { field: &'static str, value: f64 },
    #[error("the state stopped being finite during the step at t = {time_s} s")]
    Diverged { time_s: f64 },
}

/// Checks a step length: finite, not negative, at most `max_s`.
pub(crate) fn check_dt(dt_s: f64, max_s: f64) -> Result<(), StepError> {
    if !dt_s.is_finite() {
        Err(StepError::DtNotFinite(dt_s))
    } else if dt_s < 0.0 {
        Err(StepError::DtNegative(dt_s))
    } else if dt_s > max_s {
        Err(StepError::DtTooLong { dt_s, max_s })
    } else {
        Ok(())
    }
}

/// The NPS AUV II, its fins and its propeller speed loop, integrated by RK4.
#[derive(Debug, Clone)]
pub struct Plant {
    config: PlantConfig,
    model: Model,
    fin_limit_rad: f64,
    x: StateVector,
    state: VehicleState,
}

impl Plant {
    /// A plant at `initial`: zero roll, the given pitch and yaw, surge `initial.speed_mps`,
    /// everything else zero, fins at zero, propeller at the self-propulsion speed of
    /// `initial.speed_mps`. Refuses an invalid config or initial condition.
    pub fn new(config: PlantConfig, initial: InitialCondition) -> Result<Plant, PlantConfigError> {
        config.validate()?;
        initial.validate()?;
        let model = Model::new(&config).ok_or(PlantConfigError::SingularMassMatrix)?;
        let mut x = StateVector::zeros();
        x[idx::U] = initial.speed_mps;
        x[idx::X] = initial.position_m[0];
        x[idx::X + 1] = initial.position_m[1];
        x[idx::X + 2] = initial.position_m[2];
        x[idx::THETA] = initial.pitch_rad;
        x[idx::PSI] = wrap_angle_rad(initial.yaw_rad);
        x[idx::SHAFT] = Model::self_propulsion_radps(initial.speed_mps);
        let fin_limit_rad = config.fin_limit_deg.to_radians();
        Ok(Plant {
            config,
            model,
            fin_limit_rad,
            state: VehicleState::from_vector(&x, 0.0),
            x,
        })
    }

    /// A plant that goes on from `state` (a restart from the last published navigation state).
    /// The speed loop's integral, which the state does not carry, starts again from zero.
    pub fn resume(config: PlantConfig, state: &VehicleState) -> Result<Plant, PlantConfigError> {
        config.validate()?;
        let finite = state
            .position_m
            .iter()
            .chain(state.euler_rad.iter())
            .chain(state.velocity_body_mps.iter())
            .chain(state.rates_body_radps.iter())
            .chain(
                [
                    state.rudder_rad,
                    state.stern_rad,
                    state.propeller_radps,
                    state.time_s,
                ]
                .iter(),
            )
            .all(|v| v.is_finite());
        if !finite {
            return Err(PlantConfigError::ResumeNotFinite);
        }
        let model = Model::new(&config).ok_or(PlantConfigError::SingularMassMatrix)?;
        let mut x = StateVector::zeros();
        for i in 0..3 {
            x[idx::U + i] = state.velocity_body_mps[i];
            x[idx::P + i] = state.rates_body_radps[i];
            x[idx::X + i] = state.position_m[i];
        }
        x[idx::PHI] = state.euler_rad[0];
        x[idx::THETA] = state.euler_rad[1];
        x[idx::PSI] = wrap_angle_rad(state.euler_rad[2]);
        x[idx::RUDDER] = state.rudder_rad;
        x[idx::STERN] = state.stern_rad;
        x[idx::SHAFT] = state.propeller_radps;
        let fin_limit_rad = config.fin_limit_deg.to_radians();
        Ok(Plant {
            config,
            model,
            fin_limit_rad,
            state: VehicleState::from_vector(&x, state.time_s),
            x,
        })
    }

    /// Changes the surge speed the propeller's speed loop holds, m/s; 0 stops the propeller's
    /// push (the safe state of an aborted mission). Not negative, finite.
    pub fn set_speed_reference(&mut self, speed_mps: f64) -> Result<(), PlantConfigError> {
        if !(speed_mps.is_finite() && speed_mps >= 0.0) {
            return Err(PlantConfigError::InitialSpeedNegative { value: speed_mps });
        }
        self.model.set_surge_ref(speed_mps);
        Ok(())
    }

    /// The surge speed the propeller's speed loop holds, m/s (see
    /// [`Plant::set_speed_reference`]).
    pub fn speed_reference_mps(&self) -> f64 {
        self.model.surge_ref()
    }

    /// The fin limit, rad: the largest angle a demand is taken as.
    pub fn fin_limit_rad(&self) -> f64 {
        self.fin_limit_rad
    }

    /// `demand` as the fins take it: each angle saturated at the fin limit.
    pub fn saturate(&self, demand: FinDemand) -> FinDemand {
        let limit = self.fin_limit_rad;
        FinDemand {
            rudder_rad: demand.rudder_rad.clamp(-limit, limit),
            stern_rad: demand.stern_rad.clamp(-limit, limit),
        }
    }

    /// The state after the last step.
    pub fn state(&self) -> &VehicleState {
        &self.state
    }

    /// The configuration the plant runs with.
    pub fn config(&self) -> &PlantConfig {
        &self.config
    }

    /// Advances the vehicle by `dt_s` with `demand` held (zero-order hold), in
    /// `ceil(dt_s / rk4_substep_s)` equal RK4 substeps. The demand is saturated at the fin
    /// limit; the fins move toward it with their first-order lag, never faster than the rate
    /// limit. `dt_s = 0` does nothing. On an error nothing changes.
    pub fn step(&mut self, demand: FinDemand, dt_s: f64) -> Result<(), StepError> {
        check_dt(dt_s, self.config.max_step_s)?;
        for (field, value) in [
            ("rudder_rad", demand.rudder_rad),
            ("stern_rad", demand.stern_rad),
        ] {
            if !value.is_finite() {
                return Err(StepError::DemandNotFinite { field, value });
            }
        }
        if dt_s == 0.0 {
            return Ok(());
        }
        let limit = self.fin_limit_rad;
        let saturated = self.saturate(demand);
        let commands = Commands {
            rudder_rad: saturated.rudder_rad,
            stern_rad: saturated.stern_rad,
        };
        let substeps = (dt_s / self.config.rk4_substep_s - SUBSTEP_COUNT_TOLERANCE)
            .ceil()
            .max(1.0);
        let h = dt_s / substeps;
        let shaft_limit = self.model.shaft_limit_radps();
        let mut x = self.x;
        // `substeps` is at most max_step_s / rk4_substep_s (both validated), a small integer.
        for _ in 0..substeps as u64 {
            x = self.model.rk4(&x, &commands, h);
            // Mechanical stops: the fins never pass the limit, the shaft never its limit.
            x[idx::RUDDER] = x[idx::RUDDER].clamp(-limit, limit);
            x[idx::STERN] = x[idx::STERN].clamp(-limit, limit);
            x[idx::SHAFT] = x[idx::SHAFT].clamp(-shaft_limit, shaft_limit);
            x[idx::PSI] = wrap_angle_rad(x[idx::PSI]);
        }
        let time_s = self.state.time_s + dt_s;
        if !x.iter().all(|v| v.is_finite()) {
            return Err(StepError::Diverged { time_s });
        }
        self.x = x;
        self.state = VehicleState::from_vector(&x, time_s);
        Ok(())
    }
}
