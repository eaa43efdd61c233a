//! The track layer: the track part of the resultant flies a line-of-sight command to the
//! leg, one the vehicle can hold on a steep track.

use super::TrackConfig;
use crate::forces::FORCE_EPSILON;
use crate::geometry::TrackGeometry;
use nalgebra::Vector3;

/// The track force `force` (NED) with its vertical slope, and when configured its
/// horizontal direction, set by line of sight to the leg of `track`. Returns the force and
/// whether each plane was set: `(force, vertical, horizontal)`.
pub fn line_of_sight(
    config: &TrackConfig,
    track: &TrackGeometry,
    force: &Vector3<f64>,
) -> (Vector3<f64>, bool, bool) {
    let t = track.leg_direction;
    // The look-ahead, shortened so that the aim point stays on the leg.
    let to_end = (track.leg_length_m - track.along_track_m).max(0.0);
    let ahead = |lookahead: f64| lookahead.min(to_end).max(f64::MIN_POSITIVE);
    let mut out = *force;
    let mut horizontal_set = false;
    if config.horizontal {
        let lookahead = ahead(config.horizontal_lookahead_m);
        let size = force.x.hypot(force.y);
        let course = t.y.atan2(t.x);
        let leg_level = t.x.hypot(t.y);
        if size > FORCE_EPSILON && leg_level > FORCE_EPSILON {
            let heading = course + (-track.cross_track_right_m).atan2(lookahead);
            out.x = size * heading.cos();
            out.y = size * heading.sin();
            horizontal_set = true;
        }
    }
    let level = out.x.hypot(out.y);
    if level <= FORCE_EPSILON {
        return (out, false, horizontal_set);
    }
    // The leg's climb angle (positive up, NED z down) and the angle back to it.
    let leg_pitch = (-t.z).clamp(-1.0, 1.0).asin();
    let pitch = leg_pitch
        + track
            .cross_track_down_m
            .atan2(ahead(config.vertical_lookahead_m));
    let pitch = pitch.clamp(
        -std::f64::consts::FRAC_PI_2 + 1e-6,
        std::f64::consts::FRAC_PI_2 - 1e-6,
    );
    out.z = -level * pitch.tan();
    (out, true, horizontal_set)
}
