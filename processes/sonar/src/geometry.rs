//! The sonar's geometry: the vehicle's pose, range/bearing ([`Polar`]) in the sonar frame, the
//! field of view ([`FieldOfView`]) and the Cartesian covariance of a polar measurement.
//!
//! The sonar frame has its origin at the vehicle's reference point, x along the nose, y to
//! starboard and z down, turned from NED by the vehicle's yaw and pitch only: the head is
//! taken as roll-stabilised. Azimuth is positive to starboard, elevation positive up (as the
//! vehicle's pitch).

use nalgebra::{Matrix3, Rotation3, Vector3};

/// Where the vehicle is and where its nose points.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VehiclePose {
    /// Position, NED, m.
    pub position_m: Vector3<f64>,
    /// Heading psi, rad from north toward east.
    pub yaw_rad: f64,
    /// Pitch theta, rad, positive nose up.
    pub pitch_rad: f64,
}

impl VehiclePose {
    /// A pose at `position_m` looking north, level.
    pub fn at(position_m: Vector3<f64>) -> VehiclePose {
        VehiclePose {
            position_m,
            yaw_rad: 0.0,
            pitch_rad: 0.0,
        }
    }

    /// Every number finite, the position within [`crate::MAX_ABS_POSITION_M`] and the angles
    /// within a few turns.
    pub fn is_valid(&self) -> bool {
        self.position_m
            .iter()
            .all(|v| v.is_finite() && v.abs() <= crate::MAX_ABS_POSITION_M)
            && [self.yaw_rad, self.pitch_rad]
                .iter()
                .all(|a| a.is_finite() && a.abs() <= 100.0)
    }

    /// The rotation from the sonar frame to NED.
    pub fn sonar_to_ned(&self) -> Rotation3<f64> {
        Rotation3::from_euler_angles(0.0, self.pitch_rad, self.yaw_rad)
    }
}

/// A point in the sonar frame as range and bearing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Polar {
    /// Distance from the sonar, m.
    pub range_m: f64,
    /// Angle to starboard of the nose, rad, in (-pi, pi].
    pub azimuth_rad: f64,
    /// Angle above the sonar's horizontal plane, rad, in [-pi/2, pi/2].
    pub elevation_rad: f64,
}

impl Polar {
    /// The point in the sonar frame.
    pub fn to_sonar_frame(&self) -> Vector3<f64> {
        let (se, ce) = self.elevation_rad.sin_cos();
        let (sa, ca) = self.azimuth_rad.sin_cos();
        self.range_m * Vector3::new(ce * ca, ce * sa, -se)
    }

    /// The point `p` of the sonar frame.
    pub fn from_sonar_frame(p: &Vector3<f64>) -> Polar {
        Polar {
            range_m: p.norm(),
            azimuth_rad: p.y.atan2(p.x),
            elevation_rad: (-p.z).atan2(p.xy().norm()),
        }
    }

    /// Jacobian of the sonar-frame point by (range, azimuth, elevation).
    pub fn jacobian(&self) -> Matrix3<f64> {
        let r = self.range_m;
        let (se, ce) = self.elevation_rad.sin_cos();
        let (sa, ca) = self.azimuth_rad.sin_cos();
        Matrix3::new(
            ce * ca,
            -r * ce * sa,
            -r * se * ca,
            ce * sa,
            r * ce * ca,
            -r * se * sa,
            -se,
            0.0,
            -r * ce,
        )
    }
}

/// The volume the sonar sees: range and an azimuth/elevation sector about the nose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FieldOfView {
    pub max_range_m: f64,
    pub half_horizontal_rad: f64,
    pub half_vertical_rad: f64,
}

impl FieldOfView {
    /// `point_m` (NED) seen from `pose`.
    pub fn to_polar(pose: &VehiclePose, point_m: &Vector3<f64>) -> Polar {
        let local = pose.sonar_to_ned().inverse() * (point_m - pose.position_m);
        Polar::from_sonar_frame(&local)
    }

    /// The NED point of `polar` seen from `pose`.
    pub fn to_world(pose: &VehiclePose, polar: &Polar) -> Vector3<f64> {
        pose.position_m + pose.sonar_to_ned() * polar.to_sonar_frame()
    }

    /// Whether `polar` (a point) is inside the sector and range.
    pub fn contains(&self, polar: &Polar) -> bool {
        polar.range_m <= self.max_range_m
            && polar.azimuth_rad.abs() <= self.half_horizontal_rad
            && polar.elevation_rad.abs() <= self.half_vertical_rad
    }

    /// Whether a sphere of `radius_m` about `centre_m` can be seen from `pose`: its near
    /// surface within range, and its centre's bearing within the sector widened by the sphere's
    /// angular radius (a part of it is in the beam). A vehicle inside the sphere sees it.
    pub fn sees_sphere(&self, pose: &VehiclePose, centre_m: &Vector3<f64>, radius_m: f64) -> bool {
        let polar = Self::to_polar(pose, centre_m);
        if polar.range_m <= radius_m {
            return true;
        }
        let angular_radius = (radius_m / polar.range_m).asin();
        polar.range_m - radius_m <= self.max_range_m
            && polar.azimuth_rad.abs() <= self.half_horizontal_rad + angular_radius
            && polar.elevation_rad.abs() <= self.half_vertical_rad + angular_radius
    }
}

/// The NED covariance of a point measured at `polar` from `pose` with independent Gaussian
/// range and bearing errors of the given standard deviations, linearised at the measured point:
/// `R = M J diag(sr^2, sa^2, se^2) J^T M^T` with `J` the polar Jacobian and `M` the sonar-to-NED
/// rotation.
pub fn measurement_covariance(
    pose: &VehiclePose,
    polar: &Polar,
    range_std_m: f64,
    azimuth_std_rad: f64,
    elevation_std_rad: f64,
) -> Matrix3<f64> {
    let m = pose.sonar_to_ned().into_inner();
    let j = m * polar.jacobian();
    let sigma = Matrix3::from_diagonal(&Vector3::new(
        range_std_m * range_std_m,
        azimuth_std_rad * azimuth_std_rad,
        elevation_std_rad * elevation_std_rad,
    ));
    let r = j * sigma * j.transpose();
    (r + r.transpose()) * 0.5
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    const DEG: f64 = std::f64::consts::PI / 180.0;

    /// Seen from `pose`, `point` has range, azimuth and elevation (deg) `expected`, and converts
    /// back to itself.
    fn check(pose: VehiclePose, point: [f64; 3], expected: [f64; 3]) {
        let p = Vector3::from(point);
        let polar = FieldOfView::to_polar(&pose, &p);
        let got = [
            polar.range_m,
            polar.azimuth_rad / DEG,
            polar.elevation_rad / DEG,
        ];
        for (g, e) in got.iter().zip(&expected) {
            assert!(
                (g - e).abs() < 1e-9,
                "{point:?}: got {got:?}, expected {expected:?}"
            );
        }
        let back = FieldOfView::to_world(&pose, &polar);
        assert!((back - p).norm() < 1e-9, "{point:?} came back as {back:?}");
    }

    #[test]
    fn polar_conversion() {
        let level = VehiclePose::at(Vector3::zeros());
        check(level, [100.0, 0.0, 0.0], [100.0, 0.0, 0.0]);
        // Starboard is positive azimuth, up (negative z) positive elevation.
        check(level, [0.0, 50.0, 0.0], [50.0, 90.0, 0.0]);
        check(level, [10.0, 0.0, -10.0], [200f64.sqrt(), 0.0, 45.0]);
        // Heading east: a point to the east is dead ahead, one to the north is to port.
        let east = VehiclePose {
            yaw_rad: FRAC_PI_2,
            ..level
        };
        check(east, [0.0, 80.0, 0.0], [80.0, 0.0, 0.0]);
        check(east, [80.0, 0.0, 0.0], [80.0, -90.0, 0.0]);
        // Nose down 30 deg: a point 30 deg below the horizon ahead is on the axis.
        let down = VehiclePose {
            position_m: Vector3::new(5.0, 5.0, 5.0),
            yaw_rad: 0.0,
            pitch_rad: -30.0 * DEG,
        };
        check(
            down,
            [5.0 + 100.0 * (30.0 * DEG).cos(), 5.0, 5.0 + 50.0],
            [100.0, 0.0, 0.0],
        );
    }

    #[test]
    fn jacobian_matches_finite_differences() {
        let polar = Polar {
            range_m: 120.0,
            azimuth_rad: 0.3,
            elevation_rad: -0.2,
        };
        let j = polar.jacobian();
        let h = 1e-6;
        for k in 0..3 {
            let mut plus = [polar.range_m, polar.azimuth_rad, polar.elevation_rad];
            let mut minus = plus;
            plus[k] += h;
            minus[k] -= h;
            let at = |v: [f64; 3]| {
                Polar {
                    range_m: v[0],
                    azimuth_rad: v[1],
                    elevation_rad: v[2],
                }
                .to_sonar_frame()
            };
            let numeric = (at(plus) - at(minus)) / (2.0 * h);
            assert!((numeric - j.column(k)).norm() < 1e-5, "column {k}");
        }
    }

    #[test]
    fn field_of_view() {
        let fov = FieldOfView {
            max_range_m: 300.0,
            half_horizontal_rad: 60.0 * DEG,
            half_vertical_rad: 20.0 * DEG,
        };
        let pose = VehiclePose::at(Vector3::zeros());
        let sees =
            |x: f64, y: f64, z: f64, r: f64| fov.sees_sphere(&pose, &Vector3::new(x, y, z), r);
        assert!(sees(200.0, 0.0, 0.0, 1.0));
        assert!(!sees(302.0, 0.0, 0.0, 1.0), "beyond range");
        assert!(sees(350.0, 0.0, 0.0, 60.0), "near surface within range");
        assert!(!sees(-100.0, 0.0, 0.0, 1.0), "behind");
        assert!(!sees(100.0, 0.0, 50.0, 1.0), "below the sector");
        // 70 deg to starboard: outside for a small sphere, inside for a big one (its edge
        // reaches into the sector).
        let (s, c) = (70.0 * DEG).sin_cos();
        assert!(!sees(100.0 * c, 100.0 * s, 0.0, 5.0));
        assert!(sees(100.0 * c, 100.0 * s, 0.0, 30.0));
        assert!(sees(1.0, 1.0, 1.0, 10.0), "inside the sphere");
    }
}
