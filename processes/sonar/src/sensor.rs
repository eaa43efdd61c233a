//! The forward-looking sonar model, [`SensorModel`]: one scan of the truth gives
//! [`Detection`]s in NED with their covariance.
//!
//! An obstacle whose sphere reaches into the field of view ([`FieldOfView::sees_sphere`]) is
//! detected with probability `detection_probability`. A detection is of the obstacle's centre:
//! the sonar is taken to resolve the sphere's extent and to report its centre and radius (the
//! radius exactly), so the centre may lie beyond the range limit or outside the sector when
//! only part of the sphere is. Its true range, azimuth and elevation get independent Gaussian
//! errors; the noisy polar point is turned into NED with the vehicle's pose (navigation taken
//! as exact) and given the covariance linearised at the measured point (no debiasing: the
//! conversion's bias, r (sa^2 + se^2) / 2 toward the sonar, is 2 cm at 300 m with 0.5 deg). A
//! Poisson number of false alarms per scan is spread uniformly over the volume of the field of
//! view. Not modelled: occlusion, merging of obstacles closer than the resolution, range- or
//! aspect-dependent detection, a blind zone, the head's offset from the vehicle's reference
//! point.

use crate::geometry::{measurement_covariance, FieldOfView, Polar, VehiclePose};
use crate::TruthObstacle;
use auv_stage_config::sonar::{RealisticConfig, SonarConfigError};
use nalgebra::{Matrix3, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Poisson, StandardNormal};

/// One return of a scan.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Detection {
    /// Measured centre, NED, m.
    pub position_m: Vector3<f64>,
    /// Covariance of `position_m`, m^2.
    pub covariance_m2: Matrix3<f64>,
    /// Reported radius, m.
    pub radius_m: f64,
}

/// The sonar: geometry, noise and its own random stream.
#[derive(Debug, Clone)]
pub struct SensorModel {
    fov: FieldOfView,
    range_std_m: f64,
    azimuth_std_rad: f64,
    elevation_std_rad: f64,
    detection_probability: f64,
    false_alarms: Option<Poisson<f64>>,
    false_alarm_radius_m: f64,
    rng: ChaCha8Rng,
}

impl SensorModel {
    /// The model of `config`, which is validated first.
    pub fn new(config: &RealisticConfig) -> Result<SensorModel, SonarConfigError> {
        config.validate()?;
        Ok(SensorModel {
            fov: FieldOfView {
                max_range_m: config.max_range_m,
                half_horizontal_rad: config.half_fov_horizontal_deg.to_radians(),
                half_vertical_rad: config.half_fov_vertical_deg.to_radians(),
            },
            range_std_m: config.range_std_m,
            azimuth_std_rad: config.azimuth_std_deg.to_radians(),
            elevation_std_rad: config.elevation_std_deg.to_radians(),
            detection_probability: config.detection_probability,
            // Poisson::new refuses a zero (and a non-finite) mean: no false alarms then.
            false_alarms: Poisson::new(config.false_alarms_per_scan).ok(),
            false_alarm_radius_m: config.false_alarm_radius_m,
            rng: ChaCha8Rng::seed_from_u64(config.seed),
        })
    }

    pub fn field_of_view(&self) -> &FieldOfView {
        &self.fov
    }

    /// A measurement at the true point `polar`: noise added, then converted. `None` when the
    /// noisy range is not positive (a point at the sonar).
    pub fn measure(
        &mut self,
        pose: &VehiclePose,
        polar: &Polar,
        radius_m: f64,
    ) -> Option<Detection> {
        let noise = |rng: &mut ChaCha8Rng, std: f64| std * rng.sample::<f64, _>(StandardNormal);
        let measured = Polar {
            range_m: polar.range_m + noise(&mut self.rng, self.range_std_m),
            azimuth_rad: polar.azimuth_rad + noise(&mut self.rng, self.azimuth_std_rad),
            elevation_rad: polar.elevation_rad + noise(&mut self.rng, self.elevation_std_rad),
        };
        (measured.range_m > 0.0).then(|| self.detection_at(pose, &measured, radius_m))
    }

    /// The detection reported for the measured point `polar`, without noise.
    pub fn detection_at(&self, pose: &VehiclePose, polar: &Polar, radius_m: f64) -> Detection {
        Detection {
            position_m: FieldOfView::to_world(pose, polar),
            covariance_m2: measurement_covariance(
                pose,
                polar,
                self.range_std_m,
                self.azimuth_std_rad,
                self.elevation_std_rad,
            ),
            radius_m,
        }
    }

    /// One scan from `pose` over the (already validated) `truth`: detections of the obstacles
    /// in view, in the order of `truth`, then the false alarms. The second value counts the
    /// measurements dropped for a non-positive noisy range.
    pub fn scan(&mut self, pose: &VehiclePose, truth: &[TruthObstacle]) -> (Vec<Detection>, u64) {
        let mut detections = Vec::new();
        let mut dropped = 0;
        for obstacle in truth {
            if !self
                .fov
                .sees_sphere(pose, &obstacle.position_m, obstacle.radius_m)
            {
                continue;
            }
            if !self.rng.random_bool(self.detection_probability) {
                continue;
            }
            let polar = FieldOfView::to_polar(pose, &obstacle.position_m);
            match self.measure(pose, &polar, obstacle.radius_m) {
                Some(d) => detections.push(d),
                None => dropped += 1,
            }
        }
        let count = self.false_alarms.map_or(0.0, |p| p.sample(&mut self.rng));
        for _ in 0..(count as u64) {
            // Uniform in volume: range with density r^2, azimuth uniform, the sine of the
            // elevation uniform.
            let h = self.fov.half_horizontal_rad;
            let sin_v = self.fov.half_vertical_rad.sin();
            let polar = Polar {
                range_m: self.fov.max_range_m * self.rng.random::<f64>().cbrt(),
                azimuth_rad: self.rng.random_range(-h..=h),
                elevation_rad: self.rng.random_range(-sin_v..=sin_v).asin(),
            };
            if polar.range_m > 0.0 {
                detections.push(self.detection_at(pose, &polar, self.false_alarm_radius_m));
            }
        }
        (detections, dropped)
    }
}
