//! The equations of motion: the NPS AUV II forces and moments, rigid-body Newton-Euler
//! dynamics, zyx Euler kinematics, the actuator states and the RK4 integrator.
//!
//! The state vector integrated by RK4 is
//! `[u v w p q r | x y z | phi theta psi | delta_r delta_s | n | xi]`: body velocities and rates,
//! NED position, Euler angles, the two actual fin angles (rad), the shaft speed (rad/s) and the
//! speed loop's integral of surge error (m).
//!
//! Forces and moments, body axes, about the body origin (the centre of buoyancy):
//!
//! - Hydrodynamic and control terms: the \[HL93] equations with the Table I coefficients
//!   (see [`crate::coefficients`]), written without the rigid-body terms that \[HL93] and \[MSS]
//!   fold into them, because those are computed below from Newton-Euler.
//! - Cross-flow drag by strip theory over the hull, \[HL93] eqs. for `Y`, `Z`, `M`, `N`: strip
//!   `x` sees the cross-flow `(v + x r, w - x q)`; the drag on it opposes that flow and its
//!   moment arm is `x`.
//! - Restoring forces: weight at the CG and buoyancy at the CB, rotated into body axes.
//! - Rigid body \[F11] ch. 3: `m (nu1_dot + omega x nu1 + omega_dot x r_g + omega x (omega x r_g))
//!   = F`, `I_o omega_dot + omega x (I_o omega) + m r_g x (nu1_dot + omega x nu1) = M_o`, so the
//!   mass matrix is `M_RB + M_A` (added mass from the `...dot` coefficients) and the remaining
//!   terms are moved to the right-hand side. The added-mass Coriolis terms are not added
//!   separately: \[HL93]'s velocity-product coefficients (`Xwq`, `Yr`, `Zq`, `Muw`, ...) contain
//!   them, as in \[MSS].
//!
//! Note on \[MSS]: the 2024 revision of `npsauv.m` has `+ mass*(v p - u q ...)` in heave and
//! `-(Iz - Ix) p r` in pitch, opposite to Newton-Euler and to the 2001 revision; this module
//! follows Newton-Euler (and the 2001 revision) there, and the 2024 revision's corrected sign of
//! the cross-flow heave drag.

use nalgebra::{Matrix3, Matrix6, Rotation3, SVector, Vector3, Vector6};

use auv_stage_config::plant::coefficients::*;
use auv_stage_config::plant::rpm_to_radps;

/// Length of the integrated state vector.
pub(crate) const STATE_LEN: usize = 16;
/// The integrated state vector.
pub(crate) type StateVector = SVector<f64, STATE_LEN>;

/// Indices into [`StateVector`].
pub(crate) mod idx {
    pub const U: usize = 0;
    pub const P: usize = 3;
    pub const X: usize = 6;
    pub const PHI: usize = 9;
    pub const THETA: usize = 10;
    pub const PSI: usize = 11;
    pub const RUDDER: usize = 12;
    pub const STERN: usize = 13;
    pub const SHAFT: usize = 14;
    pub const SPEED_INTEGRAL: usize = 15;
}

/// Parameters of the right-hand side derived once from the [`crate::PlantConfig`].
#[derive(Debug, Clone)]
pub(crate) struct Model {
    /// Inverse of `M_RB + M_A`.
    mass_inverse: Matrix6<f64>,
    /// Inertia tensor about the body origin, kg m^2.
    inertia: Matrix3<f64>,
    fin_rate_limit_radps: f64,
    fin_time_constant_s: f64,
    shaft_limit_radps: f64,
    shaft_time_constant_s: f64,
    surge_ref_mps: f64,
    speed_kp_radps_per_mps: f64,
    speed_ki_radps_per_m: f64,
}

/// `(rho/2) L^k`, the prime-system scale factor of order `k`.
fn scale(k: i32) -> f64 {
    const HALF: f64 = 0.5;
    HALF * WATER_DENSITY_KGPM3 * LENGTH_M.powi(k)
}

/// The skew-symmetric cross-product matrix `S(a)`, `S(a) b = a x b`.
fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    a.cross_matrix()
}

/// `M_RB + M_A`, kg, kg m, kg m^2 blocks \[F11 eq. 3.44; MSS 2024 `MRB`, `MA`].
pub(crate) fn mass_matrix(inertia: &Matrix3<f64>) -> Matrix6<f64> {
    let r_g = Vector3::from(CENTER_OF_GRAVITY_M);
    let mut m_rb = Matrix6::zeros();
    m_rb.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&(Matrix3::identity() * MASS_KG));
    m_rb.fixed_view_mut::<3, 3>(0, 3)
        .copy_from(&(-MASS_KG * skew(&r_g)));
    m_rb.fixed_view_mut::<3, 3>(3, 0)
        .copy_from(&(MASS_KG * skew(&r_g)));
    m_rb.fixed_view_mut::<3, 3>(3, 3).copy_from(inertia);

    let (r3, r4, r5) = (scale(3), scale(4), scale(5));
    let mut m_a = Matrix6::zeros();
    m_a[(0, 0)] = -XUDOT * r3;
    m_a[(1, 1)] = -YVDOT * r3;
    m_a[(1, 3)] = -YPDOT * r4;
    m_a[(1, 5)] = -YRDOT * r4;
    m_a[(2, 2)] = -ZWDOT * r3;
    m_a[(2, 4)] = -ZQDOT * r4;
    m_a[(3, 1)] = -KVDOT * r4;
    m_a[(3, 3)] = -KPDOT * r5;
    m_a[(3, 5)] = -KRDOT * r5;
    m_a[(4, 2)] = -MWDOT * r4;
    m_a[(4, 4)] = -MQDOT * r5;
    m_a[(5, 1)] = -NVDOT * r4;
    m_a[(5, 3)] = -NPDOT * r5;
    m_a[(5, 5)] = -NRDOT * r5;
    m_rb + m_a
}

/// The inertia tensor about the body origin with \[HL93]'s products of inertia.
pub(crate) fn inertia_tensor() -> Matrix3<f64> {
    Matrix3::new(
        IX_KGM2, -IXY_KGM2, -IXZ_KGM2, //
        -IXY_KGM2, IY_KGM2, -IYZ_KGM2, //
        -IXZ_KGM2, -IYZ_KGM2, IZ_KGM2,
    )
}

/// `sign(x)` with `sign(0) = 0` (MATLAB's `sign`, as \[MSS] uses it).
fn sign0(x: f64) -> f64 {
    if x == 0.0 {
        0.0
    } else {
        x.signum()
    }
}

/// The propeller-wake factor epsilon of \[MSS]: zero at the self-propulsion point (propeller
/// ratio 1), -1 with the shaft stopped. \[MSS] takes `sqrt(Ct + 1)` with a signed `Ct`, which is
/// undefined for a reversed shaft at a large ratio; here the magnitude `eta^2` is used and the
/// sign comes from `sign(n) sign(u)` alone (identical for a forward shaft).
fn wake_factor(u: f64, shaft_radps: f64) -> f64 {
    if u.abs() < PROP_MIN_SURGE_MPS {
        return 0.0;
    }
    let eta = PROP_ADVANCE_M_PER_RAD * shaft_radps / u;
    let c = PROP_CT * LENGTH_M * LENGTH_M / 2.0;
    let ct = c * eta * eta;
    -1.0 + sign0(shaft_radps) * sign0(u) * ((ct + 1.0).sqrt() - 1.0) / ((c + 1.0).sqrt() - 1.0)
}

/// Fin angles and shaft speed the forces are evaluated with.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Actuation {
    pub rudder_rad: f64,
    pub stern_rad: f64,
    pub shaft_radps: f64,
}

/// Hydrodynamic, control, propulsion, cross-flow and restoring forces and moments, body axes,
/// N and N m; everything on the right-hand side except the rigid-body Coriolis terms.
pub(crate) fn external_forces(
    nu: &Vector6<f64>,
    euler: &Vector3<f64>,
    act: &Actuation,
) -> Vector6<f64> {
    let (u, v, w, p, q, r) = (nu[0], nu[1], nu[2], nu[3], nu[4], nu[5]);
    let (dr, ds) = (act.rudder_rad, act.stern_rad);
    let (r2, r3, r4, r5) = (scale(2), scale(3), scale(4), scale(5));
    let eps = wake_factor(u, act.shaft_radps);

    // Propulsion [MSS]: thrust (rho/2) L^2 Cd0 (0.012 n)|0.012 n| and axial drag
    // (rho/2) L^2 Cd0 u|u| (the two parts of `r2 u^2 Cd0 (|eta| eta - 1)`, written without the
    // division by u).
    let advance = PROP_ADVANCE_M_PER_RAD * act.shaft_radps;
    let x_prop = r2 * AXIAL_DRAG_CD0 * (advance * advance.abs() - u * u.abs());

    // Control forces [HL93; MSS tau1..tau6], bow planes at zero.
    let x_ctrl = r3 * (XRDR * u * r * dr + XQDS * u * q * ds)
        + r2 * (XVDR * u * v * dr
            + XWDS * u * w * ds
            + XDSDS * u * u * ds * ds
            + XDRDR * u * u * dr * dr)
        + eps * (r3 * XQDSN * u * q * ds + r2 * (XWDSN * u * w * ds + XDSDSN * u * u * ds * ds));
    let y_ctrl = r2 * YDR * u * u * dr;
    let z_ctrl =
        r2 * ZDS * u * u * ds + eps * (r3 * ZQN * u * q + r2 * (ZWN * u * w + ZDSN * u * u * ds));
    let k_ctrl = eps * r4 * KPN * u * p + r3 * KPROP * u * u;
    let m_ctrl =
        r3 * MDS * u * u * ds + eps * (r4 * MQN * u * q + r3 * (MWN * u * w + MDSN * u * u * ds));
    let n_ctrl = r3 * NDR * u * u * dr + r3 * NPROP * u * u;

    // Hydrodynamic forces [HL93; MSS X..N] without the rigid-body terms.
    let x_h = r2 * (XVV * v * v + XWW * w * w)
        + r3 * (XVR * v * r + XWQ * w * q + XVP * v * p)
        + r4 * (XQQ * q * q + XRR * r * r + XPR * p * r + XPP * p * p);
    let y_h = r2 * (YV * u * v + YVW * v * w)
        + r3 * (YP * u * p + YR * u * r + YVQ * v * q + YWP * w * p + YWR * w * r)
        + r4 * (YPQ * p * q + YQR * q * r);
    let z_h = r2 * (ZW * u * w + ZVV * v * v)
        + r3 * (ZQ * u * q + ZVP * v * p + ZVR * v * r)
        + r4 * (ZPP * p * p + ZPR * p * r + ZRR * r * r);
    let k_h = r3 * (KV * u * v + KVW * v * w)
        + r4 * (KP * u * p + KR * u * r + KVQ * v * q + KWP * w * p + KWR * w * r)
        + r5 * (KPQ * p * q + KQR * q * r);
    let m_h = r3 * (MUW * u * w + MVV * v * v)
        + r4 * (MUQ * u * q + MVP * v * p + MVR * v * r)
        + r5 * (MPP * p * p + MPR * p * r + MRR * r * r);
    let n_h = r3 * (NV * u * v + NVW * v * w)
        + r4 * (NP * u * p + NR * u * r + NVQ * v * q + NWP * w * p + NWR * w * r)
        + r5 * (NPQ * p * q + NQR * q * r);

    let cross = crossflow_drag(v, w, q, r);
    let restoring = restoring_forces(euler);

    Vector6::new(
        x_prop + x_ctrl + x_h,
        y_ctrl + y_h,
        z_ctrl + z_h,
        k_ctrl + k_h,
        m_ctrl + m_h,
        n_ctrl + n_h,
    ) + cross
        + restoring
}

/// Cross-flow drag by strip theory \[HL93; MSS 2024], midpoint rule over
/// [`CROSSFLOW_STRIPS`] strips from -L/2 to L/2: `(0, Y, Z, 0, M, N)`.
fn crossflow_drag(v: f64, w: f64, q: f64, r: f64) -> Vector6<f64> {
    let dx = LENGTH_M / CROSSFLOW_STRIPS as f64;
    let half_density = 0.5 * WATER_DENSITY_KGPM3;
    let (mut y, mut z, mut m, mut n) = (0.0, 0.0, 0.0, 0.0);
    for i in 0..CROSSFLOW_STRIPS {
        let x = -LENGTH_M / 2.0 + (i as f64 + 0.5) * dx;
        let vy = v + x * r;
        let vz = w - x * q;
        let speed = vy.hypot(vz);
        if speed == 0.0 {
            continue;
        }
        let pressure =
            CROSSFLOW_CD_Y * HULL_HEIGHT_M * vy * vy + CROSSFLOW_CD_Z * HULL_BREADTH_M * vz * vz;
        let fy = -half_density * pressure * vy / speed * dx;
        let fz = -half_density * pressure * vz / speed * dx;
        y += fy;
        z += fz;
        // Moment of a force at (x, 0, 0): M = -x Fz, N = x Fy.
        m -= x * fz;
        n += x * fy;
    }
    Vector6::new(0.0, y, z, 0.0, m, n)
}

/// Body-axes rotation (NED from body) of zyx Euler angles `(phi, theta, psi)`.
pub(crate) fn rotation(euler: &Vector3<f64>) -> Rotation3<f64> {
    Rotation3::from_euler_angles(euler[0], euler[1], euler[2])
}

/// Weight at the CG and buoyancy at the CB, in body axes, with their moments about the origin
/// (`-g(eta)` of \[F11 eq. 4.6]).
fn restoring_forces(euler: &Vector3<f64>) -> Vector6<f64> {
    let to_body = rotation(euler).inverse();
    let weight = to_body * Vector3::new(0.0, 0.0, WEIGHT_N);
    let buoyancy = to_body * Vector3::new(0.0, 0.0, -BUOYANCY_N);
    let force = weight + buoyancy;
    let moment = Vector3::from(CENTER_OF_GRAVITY_M).cross(&weight)
        + Vector3::from(CENTER_OF_BUOYANCY_M).cross(&buoyancy);
    Vector6::new(
        force[0], force[1], force[2], moment[0], moment[1], moment[2],
    )
}

/// Rigid-body Coriolis and centripetal terms (moved to the right-hand side with a minus sign).
fn rigid_body_coriolis(nu: &Vector6<f64>, inertia: &Matrix3<f64>) -> Vector6<f64> {
    let lin = Vector3::new(nu[0], nu[1], nu[2]);
    let ang = Vector3::new(nu[3], nu[4], nu[5]);
    let r_g = Vector3::from(CENTER_OF_GRAVITY_M);
    let omega_v = ang.cross(&lin);
    let force = MASS_KG * (omega_v + ang.cross(&ang.cross(&r_g)));
    let moment = ang.cross(&(inertia * ang)) + MASS_KG * r_g.cross(&omega_v);
    Vector6::new(
        force[0], force[1], force[2], moment[0], moment[1], moment[2],
    )
}

/// Rates of the zyx Euler angles from the body rates \[F11 eq. 2.29].
fn euler_rates(euler: &Vector3<f64>, rates: &Vector3<f64>) -> Vector3<f64> {
    Vector3::from(auv_vocabulary::euler_rates(
        [euler[0], euler[1], euler[2]],
        [rates[0], rates[1], rates[2]],
    ))
}

/// Commands held over one RK4 substep.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Commands {
    /// Commanded fin angles, already saturated at the fin limit, rad.
    pub rudder_rad: f64,
    pub stern_rad: f64,
}

impl Model {
    /// Changes the surge speed the speed loop holds, m/s (0 stops the vehicle).
    pub(crate) fn set_surge_ref(&mut self, speed_mps: f64) {
        self.surge_ref_mps = speed_mps;
    }

    /// The surge speed the speed loop holds, m/s.
    pub(crate) fn surge_ref(&self) -> f64 {
        self.surge_ref_mps
    }

    pub(crate) fn new(config: &crate::PlantConfig) -> Option<Model> {
        let inertia = inertia_tensor();
        let mass_inverse = mass_matrix(&inertia).try_inverse()?;
        Some(Model {
            mass_inverse,
            inertia,
            fin_rate_limit_radps: config.fin_rate_limit_dps.to_radians(),
            fin_time_constant_s: config.fin_time_constant_s,
            shaft_limit_radps: rpm_to_radps(config.propeller_max_rpm),
            shaft_time_constant_s: config.propeller_time_constant_s,
            surge_ref_mps: config.surge_speed_mps,
            speed_kp_radps_per_mps: rpm_to_radps(config.speed_loop_kp_rpm_per_mps),
            speed_ki_radps_per_m: rpm_to_radps(config.speed_loop_ki_rpm_per_m),
        })
    }

    pub(crate) fn shaft_limit_radps(&self) -> f64 {
        self.shaft_limit_radps
    }

    /// Unsaturated shaft command of the speed loop and the surge error, rad/s and m/s.
    fn speed_loop(&self, u: f64, integral_m: f64) -> (f64, f64) {
        let error = self.surge_ref_mps - u;
        let feed_forward = self.surge_ref_mps / PROP_ADVANCE_M_PER_RAD;
        (
            feed_forward
                + self.speed_kp_radps_per_mps * error
                + self.speed_ki_radps_per_m * integral_m,
            error,
        )
    }

    /// The time derivative of the state.
    pub(crate) fn derivative(&self, x: &StateVector, cmd: &Commands) -> StateVector {
        let nu = Vector6::from_iterator(x.fixed_rows::<6>(idx::U).iter().copied());
        let euler = Vector3::new(x[idx::PHI], x[idx::THETA], x[idx::PSI]);
        let act = Actuation {
            rudder_rad: x[idx::RUDDER],
            stern_rad: x[idx::STERN],
            shaft_radps: x[idx::SHAFT],
        };

        let tau = external_forces(&nu, &euler, &act) - rigid_body_coriolis(&nu, &self.inertia);
        let nu_dot = self.mass_inverse * tau;

        let lin = Vector3::new(nu[0], nu[1], nu[2]);
        let ang = Vector3::new(nu[3], nu[4], nu[5]);
        let pos_dot = rotation(&euler) * lin;
        let euler_dot = euler_rates(&euler, &ang);

        let fin_rate = |cmd: f64, actual: f64| {
            ((cmd - actual) / self.fin_time_constant_s)
                .clamp(-self.fin_rate_limit_radps, self.fin_rate_limit_radps)
        };

        let (raw_shaft_cmd, surge_error) = self.speed_loop(nu[0], x[idx::SPEED_INTEGRAL]);
        let shaft_cmd = raw_shaft_cmd.clamp(-self.shaft_limit_radps, self.shaft_limit_radps);
        // Conditional integration: hold the integral while the command is saturated and the
        // error would push it further into saturation.
        let winding_up = (raw_shaft_cmd > self.shaft_limit_radps && surge_error > 0.0)
            || (raw_shaft_cmd < -self.shaft_limit_radps && surge_error < 0.0);
        let integral_dot = if winding_up { 0.0 } else { surge_error };

        let mut dx = StateVector::zeros();
        dx.fixed_rows_mut::<6>(idx::U).copy_from(&nu_dot);
        dx.fixed_rows_mut::<3>(idx::X).copy_from(&pos_dot);
        dx.fixed_rows_mut::<3>(idx::PHI).copy_from(&euler_dot);
        dx[idx::RUDDER] = fin_rate(cmd.rudder_rad, act.rudder_rad);
        dx[idx::STERN] = fin_rate(cmd.stern_rad, act.stern_rad);
        dx[idx::SHAFT] = (shaft_cmd - act.shaft_radps) / self.shaft_time_constant_s;
        dx[idx::SPEED_INTEGRAL] = integral_dot;
        dx
    }

    /// One classical fourth-order Runge-Kutta step of length `h` with the commands held.
    pub(crate) fn rk4(&self, x: &StateVector, cmd: &Commands, h: f64) -> StateVector {
        let k1 = self.derivative(x, cmd);
        let k2 = self.derivative(&(x + k1 * (h / 2.0)), cmd);
        let k3 = self.derivative(&(x + k2 * (h / 2.0)), cmd);
        let k4 = self.derivative(&(x + k3 * h), cmd);
        x + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0)
    }

    /// Self-propulsion shaft speed of `speed_mps`, rad/s.
    pub(crate) fn self_propulsion_radps(speed_mps: f64) -> f64 {
        speed_mps / PROP_ADVANCE_M_PER_RAD
    }

    #[cfg(test)]
    pub(crate) fn mass_inverse(&self) -> &Matrix6<f64> {
        &self.mass_inverse
    }
}
