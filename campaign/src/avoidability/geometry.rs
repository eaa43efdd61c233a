//! The small vector geometry of the search: sums, scalings and norms of NED vectors, the
//! closest approach of a straight relative motion, a velocity from speed, heading and pitch, and
//! a direction's heading and pitch.

pub(super) type V3 = [f64; 3];

pub(super) fn add(a: V3, b: V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
pub(super) fn sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
pub(super) fn scale(a: V3, k: f64) -> V3 {
    [a[0] * k, a[1] * k, a[2] * k]
}
pub(super) fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
pub(super) fn norm(a: V3) -> f64 {
    dot(a, a).sqrt()
}

/// The least |a + s d| over `s` in [0, `s_max`] (`s_max` may be infinite).
pub(super) fn closest(a: V3, d: V3, s_max: f64) -> f64 {
    let dd = dot(d, d);
    if dd == 0.0 {
        return norm(a);
    }
    let s = (-dot(a, d) / dd).clamp(0.0, s_max);
    norm(add(a, scale(d, s)))
}

/// Velocity of speed `speed_mps` at `heading_rad` and `pitch_rad` (NED).
pub(super) fn velocity(speed_mps: f64, heading_rad: f64, pitch_rad: f64) -> V3 {
    let (sp, cp) = pitch_rad.sin_cos();
    let (sh, ch) = heading_rad.sin_cos();
    [speed_mps * cp * ch, speed_mps * cp * sh, -speed_mps * sp]
}

/// Nominal heading and pitch of a unit direction.
pub(super) fn heading_pitch(direction: V3) -> (f64, f64) {
    (
        direction[1].atan2(direction[0]),
        // `+ 0.0` turns the -0 of a level direction into 0.
        (-direction[2]).clamp(-1.0, 1.0).asin() + 0.0,
    )
}

/// The times (t_in, t_out) of `|r0 + dv t| <= radius`, `None` when never (unbounded ends are
/// infinite).
pub(super) fn within(r0: V3, dv: V3, radius: f64) -> Option<(f64, f64)> {
    let a = dot(dv, dv);
    let b = 2.0 * dot(r0, dv);
    let c = dot(r0, r0) - radius * radius;
    if a == 0.0 {
        return (c <= 0.0).then_some((f64::NEG_INFINITY, f64::INFINITY));
    }
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 {
        return None;
    }
    let root = disc.sqrt();
    Some(((-b - root) / (2.0 * a), (-b + root) / (2.0 * a)))
}
