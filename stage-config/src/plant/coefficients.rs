//! Model constants of the NPS AUV II: main particulars, mass properties and the published
//! non-dimensional ("prime") hydrodynamic derivatives.
//!
//! These are properties of the vehicle, not tunables, so they are `const`s rather than fields of
//! [`super::PlantConfig`]. They sit with the configuration because its defaults and checks use
//! them (the actuator lag, the self-propulsion rpm); the model that integrates them is
//! `auv-plant`'s, which re-exports this module as `auv_plant::coefficients`.
//!
//! # Sources
//!
//! - **\[HL93]** A. J. Healey and D. Lienard, "Multivariable sliding mode control for autonomous
//!   diving and steering of unmanned underwater vehicles", IEEE J. Oceanic Eng. 18(3):327-339,
//!   1993, Table I (coefficients) and the equations of motion of section II. The original table
//!   is in US units (W = 12 000 lbf, L = 17.4 ft, rho = 1.94 slug/ft^3); the SI values below are
//!   the ones used by every later reproduction.
//! - **\[MSS]** T. I. Fossen, Marine Systems Simulator, `npsauv.m` (T. Lauvdal 1994, revised by
//!   T. I. Fossen 2001/2003/2019/2024/2025): the same coefficient table, in SI, and the strip-theory
//!   cross-flow drag, the propeller model and the first-order actuator lag reproduced here. The
//!   names below follow `npsauv.m` (`XQDS` is `Xqds`, the coefficient of `u q delta_s`, ...).
//! - **\[F11]** T. I. Fossen, *Handbook of Marine Craft Hydrodynamics and Motion Control*, Wiley
//!   2011: prime-system scaling (Appendix D) and the rigid-body Newton-Euler equations (ch. 3).
//!
//! Every coefficient constant below (`XPP` ... `NPROP`) is the \[HL93] Table I / \[MSS] entry of
//! the same name, non-dimensional; a doc comment is added only where its sign is the model's
//! sign convention.
//!
//! # Scaling of the prime coefficients
//!
//! A force coefficient multiplies `(rho/2) L^2` times the product of two velocities, `(rho/2) L^3`
//! times a velocity and a rate, or `(rho/2) L^4` times two rates; a moment coefficient carries
//! one more power of `L`. Fin angles count as a velocity ratio (e.g. `Ydr` multiplies
//! `(rho/2) L^2 u^2 delta_r`). The terms that carry the propeller factor `epsilon` (`...n`
//! coefficients) vanish at the self-propulsion point (propeller advance ratio 1, see
//! [`PROP_ADVANCE_M_PER_RAD`]), i.e. in steady straight running.
//!
//! # Bow planes
//!
//! The model has bow planes; this plant holds them at zero (the paper's vehicle steers with the
//! rudder and the stern plane only), so the bow-plane derivatives (`Xqdb2`, `Xwdb2`, `Xdbdb2`,
//! `Zdb2`, `Mdb2`, `Kdb2`) are listed for completeness and do not appear in the equations.

// ---------------------------------------------------------------- main particulars, mass

/// Vehicle length L, m \[HL93; MSS `L`].
pub const LENGTH_M: f64 = 5.3;
/// Water density, kg/m^3: \[HL93] uses 1.94 slug/ft^3 = 999.8 kg/m^3; \[MSS] 2001 uses 1000.
pub const WATER_DENSITY_KGPM3: f64 = 1000.0;
/// Gravitational acceleration, m/s^2 (standard gravity; \[MSS] 2024 uses 9.81).
pub const GRAVITY_MPS2: f64 = 9.81;
/// Weight W, N (12 000 lbf) \[HL93; MSS `W`].
pub const WEIGHT_N: f64 = 53_400.0;
/// Buoyancy B, N: the vehicle is trimmed neutral, B = W \[HL93; MSS `B`].
pub const BUOYANCY_N: f64 = 53_400.0;
/// Mass m = W / g, kg (5443 kg) \[MSS 2024 `mass = W/g`].
pub const MASS_KG: f64 = WEIGHT_N / GRAVITY_MPS2;
/// Centre of gravity in body axes from the body origin (x fwd, y stbd, z down), m: the CG is
/// 0.061 m below the origin, which gives the roll and pitch restoring moments \[HL93; MSS `zG`].
pub const CENTER_OF_GRAVITY_M: [f64; 3] = [0.0, 0.0, 0.061];
/// Centre of buoyancy in body axes, m: at the origin \[HL93; MSS `xB yB zB`].
pub const CENTER_OF_BUOYANCY_M: [f64; 3] = [0.0, 0.0, 0.0];
/// Moment of inertia about the body x axis, kg m^2 \[HL93; MSS `Ix`].
pub const IX_KGM2: f64 = 2038.0;
/// Moment of inertia about the body y axis, kg m^2 \[HL93; MSS `Iy`].
pub const IY_KGM2: f64 = 13_587.0;
/// Moment of inertia about the body z axis, kg m^2 \[HL93; MSS `Iz`].
pub const IZ_KGM2: f64 = 13_587.0;
/// Product of inertia Ixy, kg m^2 (enters the inertia tensor as -Ixy) \[HL93; MSS `Ixy`].
pub const IXY_KGM2: f64 = -13.58;
/// Product of inertia Iyz, kg m^2 \[HL93; MSS `Iyz`].
pub const IYZ_KGM2: f64 = -13.58;
/// Product of inertia Ixz, kg m^2 \[HL93; MSS `Ixz`].
pub const IXZ_KGM2: f64 = -13.58;

// ---------------------------------------------------------------- cross-flow drag

/// Cross-flow drag coefficient in sway \[HL93; MSS `Cdy`].
pub const CROSSFLOW_CD_Y: f64 = 0.5;
/// Cross-flow drag coefficient in heave \[HL93; MSS `Cdz`].
pub const CROSSFLOW_CD_Z: f64 = 0.6;
/// Hull height used by the strip integral (block-shaped body), m \[MSS 2024 `Hx`].
pub const HULL_HEIGHT_M: f64 = 0.53;
/// Hull breadth used by the strip integral, m \[MSS 2024 `Bx`].
pub const HULL_BREADTH_M: f64 = 0.53;
/// Number of strips of the cross-flow drag integral over the hull length (midpoint rule;
/// \[MSS] uses 11 stations L/10 apart).
pub const CROSSFLOW_STRIPS: usize = 10;

// ---------------------------------------------------------------- propulsion [MSS]

/// Hull axial drag coefficient Cd0: the axial drag is `(rho/2) L^2 Cd0 u|u|` \[MSS `Cd0`].
pub const AXIAL_DRAG_CD0: f64 = 0.00385;
/// Propeller advance constant: the propeller ratio is `eta = PROP_ADVANCE * n / u` with `n` in
/// rad/s, and the thrust is `(rho/2) L^2 Cd0 eta|eta| u^2`. At `eta = 1` thrust balances the
/// axial drag (self-propulsion point), so steady speed `u = PROP_ADVANCE * n` \[MSS `prop =
/// 0.012*n/u`]. Units: m per rad.
pub const PROP_ADVANCE_M_PER_RAD: f64 = 0.012;
/// Thrust-coefficient constant of the propeller-wake factor epsilon: `Ct = PROP_CT * L^2
/// eta|eta| / 2` \[MSS `Ct = 0.008*L^2*abs(prop)*prop/2`].
pub const PROP_CT: f64 = 0.008;
/// The model's own propeller limit, rpm \[MSS `max_ui(6) = 1500`]. With
/// [`PROP_ADVANCE_M_PER_RAD`] it allows at most 0.012 * 1500 * 2 pi / 60 = 1.88 m/s, too low
/// for the paper's 3 m/s: see [`super::PlantConfig::propeller_max_rpm`].
pub const MODEL_PROPELLER_LIMIT_RPM: f64 = 1500.0;
/// Below this surge speed the propeller ratio `eta = n/u` is undefined; the wake factor
/// epsilon is then taken as 0 (its self-propulsion value). m/s; a numerical guard, not data.
pub const PROP_MIN_SURGE_MPS: f64 = 0.05;

// ---------------------------------------------------------------- actuators [MSS 2024]

/// First-order time constant of the fins and the propeller shaft, s \[MSS 2024 `T_actuator`].
pub const MSS_ACTUATOR_TIME_CONSTANT_S: f64 = 0.1;

// ---------------------------------------------------------------- surge (X) [HL93 Table I]

pub const XPP: f64 = 7.0e-3;
pub const XQQ: f64 = -1.5e-2;
pub const XRR: f64 = 4.0e-3;
pub const XPR: f64 = 7.5e-4;
pub const XUDOT: f64 = -7.6e-3;
pub const XWQ: f64 = -2.0e-1;
pub const XVP: f64 = -3.0e-3;
pub const XVR: f64 = 2.0e-2;
pub const XQDS: f64 = 2.5e-2;
pub const XQDB2: f64 = -1.3e-3;
pub const XRDR: f64 = -1.0e-3;
pub const XVV: f64 = 5.3e-2;
pub const XWW: f64 = 1.7e-1;
pub const XVDR: f64 = 1.7e-3;
pub const XWDS: f64 = 4.6e-2;
pub const XWDB2: f64 = 0.5e-2;
pub const XDSDS: f64 = -1.0e-2;
pub const XDBDB2: f64 = -4.0e-3;
pub const XDRDR: f64 = -1.0e-2;
pub const XQDSN: f64 = 2.0e-3;
pub const XWDSN: f64 = 3.5e-3;
pub const XDSDSN: f64 = -1.6e-3;

// ---------------------------------------------------------------- sway (Y) [HL93 Table I]

pub const YPDOT: f64 = 1.2e-4;
pub const YRDOT: f64 = 1.2e-3;
pub const YPQ: f64 = 4.0e-3;
pub const YQR: f64 = -6.5e-3;
pub const YVDOT: f64 = -5.5e-2;
pub const YP: f64 = 3.0e-3;
pub const YR: f64 = 3.0e-2;
pub const YVQ: f64 = 2.4e-2;
pub const YWP: f64 = 2.3e-1;
pub const YWR: f64 = -1.9e-2;
pub const YV: f64 = -1.0e-1;
pub const YVW: f64 = 6.8e-2;
/// Rudder sway force: positive rudder pushes the stern to starboard (+y).
pub const YDR: f64 = 2.7e-2;

// ---------------------------------------------------------------- heave (Z) [HL93 Table I]

pub const ZQDOT: f64 = -6.8e-3;
pub const ZPP: f64 = 1.3e-4;
pub const ZPR: f64 = 6.7e-3;
pub const ZRR: f64 = -7.4e-3;
pub const ZWDOT: f64 = -2.4e-1;
pub const ZQ: f64 = -1.4e-1;
pub const ZVP: f64 = -4.8e-2;
pub const ZVR: f64 = 4.5e-2;
pub const ZW: f64 = -3.0e-1;
pub const ZVV: f64 = -6.8e-2;
/// Stern-plane heave force: positive stern plane pushes the stern up (-z).
pub const ZDS: f64 = -7.3e-2;
pub const ZDB2: f64 = -1.3e-2;
pub const ZQN: f64 = -2.9e-3;
pub const ZWN: f64 = -5.1e-3;
pub const ZDSN: f64 = -1.0e-2;

// ---------------------------------------------------------------- roll (K) [HL93 Table I]

pub const KPDOT: f64 = -1.0e-3;
pub const KRDOT: f64 = -3.4e-5;
pub const KPQ: f64 = -6.9e-5;
pub const KQR: f64 = 1.7e-2;
pub const KVDOT: f64 = 1.2e-4;
pub const KP: f64 = -1.1e-2;
pub const KR: f64 = -8.4e-4;
pub const KVQ: f64 = -5.1e-3;
pub const KWP: f64 = -1.3e-4;
pub const KWR: f64 = 1.4e-2;
pub const KV: f64 = 3.1e-3;
pub const KVW: f64 = -1.9e-1;
pub const KDB2: f64 = 0.0;
pub const KPN: f64 = -5.7e-4;
/// Propeller torque coefficient: zero in the published set \[MSS `Kprop = 0`], so not modelled.
pub const KPROP: f64 = 0.0;

// ---------------------------------------------------------------- pitch (M) [HL93 Table I]

pub const MQDOT: f64 = -1.7e-2;
pub const MPP: f64 = 5.3e-5;
pub const MPR: f64 = 5.0e-3;
pub const MRR: f64 = 2.9e-3;
pub const MWDOT: f64 = -6.8e-3;
pub const MUQ: f64 = -6.8e-2;
pub const MVP: f64 = 1.2e-3;
pub const MVR: f64 = 1.7e-2;
pub const MUW: f64 = 1.0e-1;
pub const MVV: f64 = -2.6e-2;
/// Stern-plane pitch moment: positive stern plane pitches the nose down (negative M).
pub const MDS: f64 = -4.1e-2;
pub const MDB2: f64 = 3.5e-3;
pub const MQN: f64 = -1.6e-3;
pub const MWN: f64 = -2.9e-3;
pub const MDSN: f64 = -5.2e-3;

// ---------------------------------------------------------------- yaw (N) [HL93 Table I]

pub const NPDOT: f64 = -3.4e-5;
pub const NRDOT: f64 = -3.4e-3;
pub const NPQ: f64 = -2.1e-2;
pub const NQR: f64 = 2.7e-3;
pub const NVDOT: f64 = 1.2e-3;
pub const NP: f64 = -8.4e-4;
pub const NR: f64 = -1.6e-2;
pub const NVQ: f64 = -1.0e-2;
pub const NWP: f64 = -1.7e-2;
pub const NWR: f64 = 7.4e-3;
pub const NV: f64 = -7.4e-3;
pub const NVW: f64 = -2.7e-2;
/// Rudder yaw moment: positive rudder yaws the nose to port (negative N).
pub const NDR: f64 = -1.3e-2;
/// Propeller yaw moment coefficient: zero in the published set \[MSS `Nprop = 0`].
pub const NPROP: f64 = 0.0;
