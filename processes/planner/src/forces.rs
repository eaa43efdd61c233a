//! The force assembly shared by every algorithm (paper Eqs. 2 and 3) and the commands taken
//! from the resultant.
//!
//! An algorithm only decides the magnitudes ([`Magnitudes`]); [`assemble_forces`] turns them
//! into `R = alpha e_a + beta e_p + sum_i gamma_i e_ri` and [`command_from_resultant`] into the
//! heading and pitch commands.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::geometry::{wrap_angle, ObstacleGeometry, TrackGeometry};
use crate::MAX_OBSTACLES;

/// Force magnitudes at or below this are treated as zero (numerical, not a tunable).
pub const FORCE_EPSILON: f64 = 1e-9;

/// A force magnitude split by plane of control.
///
/// The paper applies "identical term sets and fuzzy rules" to horizontal-plane and
/// vertical-plane control with different scaling factors, so a fuzzy algorithm may want a
/// different magnitude for the horizontal (x, y: heading) and the vertical (z: pitch) part of
/// each unit vector. With both equal (as VFF has: [`PlaneMagnitude::uniform`]) the force is
/// exactly the paper's `magnitude * unit vector`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct PlaneMagnitude {
    /// Scales the x and y (north, east) components.
    pub horizontal: f64,
    /// Scales the z (down) component.
    pub vertical: f64,
}

impl PlaneMagnitude {
    /// No force.
    pub const ZERO: PlaneMagnitude = PlaneMagnitude::uniform(0.0);

    /// The same magnitude in both planes.
    pub const fn uniform(magnitude: f64) -> PlaneMagnitude {
        PlaneMagnitude {
            horizontal: magnitude,
            vertical: magnitude,
        }
    }

    /// The force along `unit`: its horizontal part scaled by `horizontal`, its vertical part
    /// by `vertical`.
    pub fn apply(&self, unit: &Vector3<f64>) -> Vector3<f64> {
        Vector3::new(
            self.horizontal * unit.x,
            self.horizontal * unit.y,
            self.vertical * unit.z,
        )
    }
}

/// The magnitudes an algorithm chose for one cycle.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Magnitudes {
    /// alpha: attraction toward the target waypoint (F_a = alpha e_a).
    pub alpha: PlaneMagnitude,
    /// beta: track keeping (F_p = beta e_p).
    pub beta: PlaneMagnitude,
    /// gamma_i: repulsion of the i-th considered obstacle (F_ri = gamma_i e_ri), in the order
    /// of the obstacle geometry slice; entries past its length are unused.
    pub gamma: [PlaneMagnitude; MAX_OBSTACLES],
}

/// The forces of one cycle, NED.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Forces {
    /// F_a = alpha e_a.
    pub attract: Vector3<f64>,
    /// F_p = beta e_p.
    pub track: Vector3<f64>,
    /// F_r = sum_i gamma_i e_ri.
    pub repulse: Vector3<f64>,
    /// R = F_a + F_p + F_r.
    pub resultant: Vector3<f64>,
}

/// Assembles paper Eq. 2 from the geometry and the magnitudes. Returns the forces and the
/// repulsive force of each obstacle (in the order of `obstacles`, at most [`MAX_OBSTACLES`];
/// entries past it are zero).
pub fn assemble_forces(
    track: &TrackGeometry,
    obstacles: &[ObstacleGeometry],
    magnitudes: &Magnitudes,
) -> (Forces, [Vector3<f64>; MAX_OBSTACLES]) {
    let attract = magnitudes.alpha.apply(&track.e_a);
    let track_force = magnitudes.beta.apply(&track.e_p);
    let mut each = [Vector3::zeros(); MAX_OBSTACLES];
    let mut repulse = Vector3::zeros();
    for ((slot, obstacle), gamma) in each.iter_mut().zip(obstacles).zip(&magnitudes.gamma) {
        *slot = gamma.apply(&obstacle.e_r);
        repulse += *slot;
    }
    let forces = Forces {
        attract,
        track: track_force,
        repulse,
        resultant: attract + track_force + repulse,
    };
    (forces, each)
}

/// Heading and pitch commands from a resultant.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Command {
    /// psi_d = atan2(R_y, R_x), in (-pi, pi], rad (0 north, positive toward east).
    pub heading_cmd_rad: f64,
    /// theta_d = atan2(-R_z, hypot(R_x, R_y)) clamped to the pitch limit, rad (positive nose up,
    /// climbing, since z is down).
    pub pitch_cmd_rad: f64,
    /// The resultant had no horizontal part (or was not finite): the previous heading was kept.
    pub heading_held: bool,
    /// The resultant was zero (or not finite): the previous pitch was kept as well.
    pub pitch_held: bool,
    /// The pitch was clamped to the limit.
    pub pitch_limited: bool,
}

/// The commands for `resultant` (NED). `previous_heading_rad` and `previous_pitch_rad` are kept
/// when the resultant does not define them; `|max_pitch_rad|` clamps the pitch both ways.
pub fn command_from_resultant(
    resultant: &Vector3<f64>,
    previous_heading_rad: f64,
    previous_pitch_rad: f64,
    max_pitch_rad: f64,
) -> Command {
    let horizontal = resultant.x.hypot(resultant.y);
    let finite = resultant.iter().all(|c| c.is_finite());
    let zero = !finite || resultant.norm() <= FORCE_EPSILON;
    let heading_held = zero || horizontal <= FORCE_EPSILON;
    let heading_cmd_rad = if heading_held {
        previous_heading_rad
    } else {
        wrap_angle(resultant.y.atan2(resultant.x))
    };
    let raw_pitch = if zero {
        previous_pitch_rad
    } else {
        (-resultant.z).atan2(horizontal)
    };
    // `max`/`min` rather than `clamp`: never panics, whatever limit a caller passes.
    let limit = max_pitch_rad.abs();
    let pitch_cmd_rad = raw_pitch.max(-limit).min(limit);
    Command {
        heading_cmd_rad,
        pitch_cmd_rad,
        heading_held,
        pitch_held: zero,
        pitch_limited: pitch_cmd_rad != raw_pitch,
    }
}
