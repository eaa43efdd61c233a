//! The guard's small geometry: angles wrapped once, a fast arc cosine, a candidate direction
//! and the closest approach of two straight paths.

use nalgebra::Vector3;

/// `angle` (rad, in (-2 pi, 2 pi]: a difference or sum of two angles of (-pi, pi]) wrapped into
/// (-pi, pi] with one correction, not a floating-point remainder.
pub(super) fn wrap_once(angle: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    if angle > PI {
        angle - TAU
    } else if angle <= -PI {
        angle + TAU
    } else {
        angle
    }
}

/// `acos(x)` for `x` in [-1, 1] to within 7e-5 rad (Abramowitz and Stegun 4.4.45): enough for
/// the time a turn takes, and a few times cheaper than the library's in the guard's inner loop.
pub(super) fn fast_acos(x: f64) -> f64 {
    let a = x.abs().min(1.0);
    let r =
        (1.0 - a).sqrt() * (1.570_728_8 + a * (-0.212_114_4 + a * (0.074_261_0 - a * 0.018_729_3)));
    if x >= 0.0 {
        r
    } else {
        std::f64::consts::PI - r
    }
}

/// A direction to fly: heading and pitch, rad, and the unit vector, NED.
#[derive(Debug, Clone, Copy)]
pub(super) struct Direction {
    pub(super) heading_rad: f64,
    pub(super) pitch_rad: f64,
    pub(super) unit: Vector3<f64>,
}

impl Direction {
    pub(super) fn new(heading_rad: f64, pitch_rad: f64) -> Direction {
        let (sp, cp) = pitch_rad.sin_cos();
        let (sh, ch) = heading_rad.sin_cos();
        Direction {
            heading_rad,
            pitch_rad,
            unit: Vector3::new(cp * ch, cp * sh, -sp),
        }
    }
}

/// Closest approach of `r + w t` over `[0, t_max]`: (squared distance, relative position
/// there, its time).
pub(super) fn closest2(r: &Vector3<f64>, w: &Vector3<f64>, t_max: f64) -> (f64, Vector3<f64>, f64) {
    let ww = w.norm_squared();
    let t = if ww > 0.0 {
        (-r.dot(w) / ww).clamp(0.0, t_max.max(0.0))
    } else {
        0.0
    };
    let m = r + w * t;
    (m.norm_squared(), m, t)
}
