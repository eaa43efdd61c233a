//! What the nominal vehicle's sonar sees: the [`FieldOfView`], its test of a sphere, and
//! [`first_seen`], when each obstacle first comes into view.

use nalgebra::{Rotation3, Vector3};
use serde::{Deserialize, Serialize};

use super::config::SearchConfig;
use super::encounter::{require, Encounter, EncounterError};
use super::geometry::{add, heading_pitch, norm, scale, sub, within, V3};
use crate::limits::VehicleLimits;

/// The sonar's field of view about the nose (`auv_sonar`'s realistic sonar: 300 m, +-60 deg,
/// +-20 deg).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FieldOfView {
    /// Range to the near surface of a sphere, m. Positive.
    pub range_m: f64,
    /// Half the horizontal sector, rad: azimuth from the nose in the vehicle's horizontal
    /// plane, positive to starboard. In (0, pi].
    pub half_horizontal_rad: f64,
    /// Half the vertical sector, rad: elevation above the vehicle's horizontal plane (the
    /// plane of the nose turned by the pitch). In (0, pi/2].
    pub half_vertical_rad: f64,
}

impl FieldOfView {
    /// The realistic sonar of `auv_sonar` (its config defaults): 300 m to the near surface,
    /// +-60 deg horizontally, +-20 deg vertically.
    pub fn realistic_sonar() -> FieldOfView {
        FieldOfView {
            range_m: 300.0,
            half_horizontal_rad: 60f64.to_radians(),
            half_vertical_rad: 20f64.to_radians(),
        }
    }

    /// `Ok` when the range is positive and the half angles in (0, pi] and (0, pi/2].
    pub fn validate(&self) -> Result<(), EncounterError> {
        require("range_m", self.range_m, |v| v > 0.0, "positive")?;
        require(
            "half_horizontal_rad",
            self.half_horizontal_rad,
            |v| v > 0.0 && v <= std::f64::consts::PI,
            "in (0, pi]",
        )?;
        require(
            "half_vertical_rad",
            self.half_vertical_rad,
            |v| v > 0.0 && v <= std::f64::consts::FRAC_PI_2,
            "in (0, pi/2]",
        )
    }

    /// Whether a sphere at `relative_m` (its centre minus the vehicle's, NED) of `radius_m` is
    /// in view of a vehicle whose nose points at `heading_rad`, `pitch_rad`: the rule of the
    /// sonar itself (`auv_sonar::FieldOfView::sees_sphere`): the near surface within range and
    /// the centre's azimuth and elevation within the sector widened by the sphere's angular
    /// radius; a vehicle inside the sphere sees it.
    fn sees(&self, to_sonar: &Rotation3<f64>, relative_m: V3, radius_m: f64) -> bool {
        let local = to_sonar * Vector3::from(relative_m);
        let range_m = local.norm();
        if range_m <= radius_m {
            return true;
        }
        let azimuth = local.y.atan2(local.x);
        let elevation = (-local.z).atan2(local.xy().norm());
        let angular_radius = (radius_m / range_m).asin();
        range_m - radius_m <= self.range_m
            && azimuth.abs() <= self.half_horizontal_rad + angular_radius
            && elevation.abs() <= self.half_vertical_rad + angular_radius
    }
}

/// For each obstacle, the first time the nominal vehicle (straight along `direction` at
/// `limits.speed_mps`, nose along `direction`, no roll) sees it in `fov`, s: at or after
/// t = 0 and at or before `until_s` (`None`: at any time); `None` when it never does. The
/// test of a sighting is the sonar's (see [`FieldOfView`]). The relative motion is scanned in
/// steps of at most [`SearchConfig::view_scan_step_m`] through the time its near surface is
/// within range (closed form), and the first sighting is bisected to
/// [`SearchConfig::view_time_tolerance_s`] (a sighting shorter than a scan step may be
/// missed). Pass the onset time as `until_s` for "seen before the planner reacts".
pub fn first_seen(
    encounter: &Encounter,
    limits: &VehicleLimits,
    fov: &FieldOfView,
    until_s: Option<f64>,
    search: &SearchConfig,
) -> Result<Vec<Option<f64>>, EncounterError> {
    encounter.validate()?;
    limits.validate()?;
    fov.validate()?;
    search.validate()?;
    if let Some(until) = until_s {
        require("until_s", until, |_| true, "finite")?;
    }
    let direction = encounter.unit_direction();
    let (heading, pitch) = heading_pitch(direction);
    let to_sonar = Rotation3::from_euler_angles(0.0, pitch, heading).inverse();
    let vehicle_velocity = scale(direction, limits.speed_mps);
    let until = until_s.unwrap_or(f64::INFINITY);
    Ok(encounter
        .obstacles
        .iter()
        .map(|o| {
            let r0 = sub(o.position_m, encounter.start_m);
            let dv = sub(o.velocity_mps, vehicle_velocity);
            let seen_at = |t: f64| fov.sees(&to_sonar, add(r0, scale(dv, t)), o.radius_m);
            // When the near surface is within range: |r0 + dv t| <= range + radius.
            let (t_in, t_out) = within(r0, dv, fov.range_m + o.radius_m)?;
            let (t_in, t_out) = (t_in.max(0.0), t_out.min(until));
            if t_in > t_out {
                return None;
            }
            if seen_at(t_in) {
                return Some(t_in);
            }
            let speed = norm(dv);
            if speed == 0.0 {
                return None;
            }
            let step = search.view_scan_step_m / speed;
            let mut before = t_in;
            let mut k = 1.0;
            loop {
                let t = (t_in + k * step).min(t_out);
                if seen_at(t) {
                    // Bisect between the last unseen time and the first seen one.
                    let mut after = t;
                    while after - before > search.view_time_tolerance_s {
                        let mid = 0.5 * (before + after);
                        if seen_at(mid) {
                            after = mid;
                        } else {
                            before = mid;
                        }
                    }
                    return Some(after);
                }
                if t >= t_out {
                    return None;
                }
                before = t;
                k += 1.0;
            }
        })
        .collect())
}
