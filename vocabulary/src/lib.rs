//! The facts the stack's crates share, each stated once: [`wrap_angle_rad`] (angles into
//! (-pi, pi]), [`euler_rates`] (zyx Euler angle rates from body rates), [`MAX_OBSTACLES`] (the
//! capacity of every obstacle and track array), [`FIN_HARDWARE_LIMIT_DEG`] (the fins' hard
//! stop), [`check`] (the checks of a configuration's numbers and their error), [`paper`] (the
//! paper's vehicle, obstacle and actuator figures, the defaults of the
//! configurations that take them) and [`log_metadata`] (the names of a log's metadata records and of their entries, which
//! the supervisor and logger write and the report and replay read). No dependencies, no IO: the
//! pure libraries and the IPC types both use it.

pub mod log_metadata {
    //! The metadata records of a run's MCAP log and the entries of [`RUN`].

    /// The record that says which run the log is of: the entries below.
    pub const RUN: &str = "run";
    /// The record that states the log's time base (written by the logger).
    pub const TIME: &str = "time";
    /// [`RUN`]: the run id.
    pub const RUN_ID: &str = "run_id";
    /// [`RUN`]: the mission's name.
    pub const MISSION: &str = "mission";
    /// [`RUN`]: the clock mode, `lockstep` or `realtime`.
    pub const CLOCK: &str = "clock";
    /// [`RUN`]: how the log's frames are oriented.
    pub const FRAMES: &str = "frames";
    /// [`RUN`]: the launch file's path as given.
    pub const LAUNCH_FILE: &str = "launch_file";
    /// [`RUN`]: the launch file's text, from which the run can be flown again.
    pub const LAUNCH_TEXT: &str = "launch_text";
    /// [`RUN`]: what the run's metrics and timing are computed with, as JSON (an
    /// `auv_analysis::RunSetup`): a reader needs no launch file to recompute them.
    pub const RUN_SETUP: &str = "run_setup";
}

pub mod check {
    //! The checks every configuration makes of its numbers, and the one error they give: a
    //! [`ValueError`] names the key and the value. A crate's own error wraps it with what the
    //! configuration is ("plant config `rk4_substep_s` is NaN, not a finite number").

    /// A configuration number that is not what its key needs.
    #[derive(Debug, Clone, PartialEq)]
    pub enum ValueError {
        NotFinite { field: String, value: f64 },
        NotPositive { field: String, value: f64 },
    }

    impl ValueError {
        /// The key the error is about.
        pub fn field(&self) -> &str {
            match self {
                ValueError::NotFinite { field, .. } | ValueError::NotPositive { field, .. } => {
                    field
                }
            }
        }
    }

    impl std::fmt::Display for ValueError {
        fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            match self {
                ValueError::NotFinite { field, value } => {
                    write!(f, "`{field}` is {value}, not a finite number")
                }
                ValueError::NotPositive { field, value } => {
                    write!(f, "`{field}` is {value}, must be positive")
                }
            }
        }
    }

    impl std::error::Error for ValueError {}

    /// `value` of key `field` is a finite number.
    pub fn finite(field: &str, value: f64) -> Result<(), ValueError> {
        if value.is_finite() {
            Ok(())
        } else {
            Err(ValueError::NotFinite {
                field: field.to_string(),
                value,
            })
        }
    }

    /// `value` of key `field` is a finite number above 0.
    pub fn positive(field: &str, value: f64) -> Result<(), ValueError> {
        finite(field, value)?;
        if value > 0.0 {
            Ok(())
        } else {
            Err(ValueError::NotPositive {
                field: field.to_string(),
                value,
            })
        }
    }
}

pub mod paper {
    //! The paper's figures (section 5 and its Figs. 16 and 17), stated once: the defaults of the
    //! plant, autopilot and planner configurations and the yardsticks of the campaign's
    //! encounters. A launch file may set other values; these say what the paper flew.

    /// The vehicle's surge speed, m/s.
    pub const SURGE_SPEED_MPS: f64 = 3.0;
    /// The fins' angle limit, deg.
    pub const FIN_LIMIT_DEG: f64 = 23.0;
    /// The fins' rate limit, deg/s.
    pub const FIN_RATE_LIMIT_DPS: f64 = 10.0;
    /// The radius of the circle about the vehicle that must not meet an obstacle, m.
    pub const VEHICLE_RADIUS_M: f64 = 20.0;
    /// The radius of the obstacles' spheres, m.
    pub const OBSTACLE_RADIUS_M: f64 = 60.0;
    /// The avoidance onset (centre to centre) the stack's planner defaults to, m: the paper's
    /// 80 m collision distance ([`VEHICLE_RADIUS_M`] + [`OBSTACLE_RADIUS_M`]) plus 70 m, about
    /// half a minute of travel at [`SURGE_SPEED_MPS`], for the turn.
    pub const AVOIDANCE_ONSET_M: f64 = 150.0;
}

/// Capacity of every obstacle and track array: the IPC samples', the planner's input. A world
/// or a tracker with more entries than this is refused when the launch file is read.
pub const MAX_OBSTACLES: usize = 16;

/// The largest fin deflection any configuration may ask for, deg: beyond it the fins of a
/// vehicle of this class stall and hit their mechanical stops (the paper uses 23 deg, the MSS
/// model 20 deg). A configured `fin_limit_deg` above this is a typo, not a vehicle.
pub const FIN_HARDWARE_LIMIT_DEG: f64 = 30.0;

/// Wraps an angle into (-pi, pi].
pub fn wrap_angle_rad(angle_rad: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    let wrapped = (angle_rad + PI).rem_euclid(TAU) - PI;
    if wrapped <= -PI {
        wrapped + TAU
    } else {
        wrapped
    }
}

/// Rates of the zyx Euler angles `[roll, pitch, yaw]` (rad) from the body rates `[p, q, r]`
/// (rad/s), rad/s, in the same order (Fossen's kinematics; singular at a pitch of +-90 deg).
pub fn euler_rates(euler_rad: [f64; 3], body_rates_radps: [f64; 3]) -> [f64; 3] {
    let (sphi, cphi) = euler_rad[0].sin_cos();
    let (stheta, ctheta) = euler_rad[1].sin_cos();
    let [p, q, r] = body_rates_radps;
    [
        p + (sphi * q + cphi * r) * stheta / ctheta,
        cphi * q - sphi * r,
        (sphi * q + cphi * r) / ctheta,
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn check_wrap(angle: f64, want: f64) {
        let got = wrap_angle_rad(angle);
        assert!(
            (got - want).abs() < 1e-12,
            "wrap({angle}) = {got}, want {want}"
        );
        assert!(
            got > -PI && got <= PI,
            "wrap({angle}) = {got} outside (-pi, pi]"
        );
    }

    #[test]
    fn a_number_is_checked_finite_and_positive_with_its_key() {
        use check::{finite, positive, ValueError};
        type Checked = Result<(), ValueError>;
        let cases: [(f64, Checked, Checked); 6] = [
            (1.5, Ok(()), Ok(())),
            (1e-300, Ok(()), Ok(())),
            (
                0.0,
                Ok(()),
                Err(ValueError::NotPositive {
                    field: "a.b".into(),
                    value: 0.0,
                }),
            ),
            (
                -2.0,
                Ok(()),
                Err(ValueError::NotPositive {
                    field: "a.b".into(),
                    value: -2.0,
                }),
            ),
            (
                f64::INFINITY,
                Err(ValueError::NotFinite {
                    field: "a.b".into(),
                    value: f64::INFINITY,
                }),
                Err(ValueError::NotFinite {
                    field: "a.b".into(),
                    value: f64::INFINITY,
                }),
            ),
            (
                f64::NEG_INFINITY,
                Err(ValueError::NotFinite {
                    field: "a.b".into(),
                    value: f64::NEG_INFINITY,
                }),
                Err(ValueError::NotFinite {
                    field: "a.b".into(),
                    value: f64::NEG_INFINITY,
                }),
            ),
        ];
        for (value, is_finite, is_positive) in cases {
            assert_eq!(finite("a.b", value), is_finite, "{value}");
            assert_eq!(positive("a.b", value), is_positive, "{value}");
        }
        let nan = positive("a.b", f64::NAN).expect_err("NaN");
        assert_eq!(nan.field(), "a.b");
        assert_eq!(nan.to_string(), "`a.b` is NaN, not a finite number");
        assert_eq!(
            positive("x_s", -1.0).expect_err("negative").to_string(),
            "`x_s` is -1, must be positive"
        );
    }

    #[test]
    fn angles_wrap_into_the_half_open_interval() {
        for (angle, want) in [
            (0.0, 0.0),
            (PI, PI),
            (-PI, PI),
            (3.0 * PI, PI),
            (-3.0 * PI, PI),
            (0.5, 0.5),
            (2.0 * PI + 0.5, 0.5),
            (-2.0 * PI - 0.5, -0.5),
            (-0.5, -0.5),
            (2.0 * PI, 0.0),
            (358f64.to_radians(), (-2f64).to_radians()),
            ((-358f64).to_radians(), 2f64.to_radians()),
            (PI / 2.0 + 2.0 * PI, PI / 2.0),
            (-PI / 2.0 - 4.0 * PI, -PI / 2.0),
        ] {
            check_wrap(angle, want);
        }
    }

    #[test]
    fn euler_rates_follow_the_body_rates() {
        let deg = f64::to_radians;
        // (Euler angles deg, body rates, expected Euler rates)
        for (euler, rates, want) in [
            ([0.0, 0.0, 1.0], [0.01, 0.02, 0.1], [0.01, 0.02, 0.1]),
            // Pitched 60 deg, no roll: psi_dot = r / cos(theta) = 2 r; phi_dot = p + r tan(theta).
            (
                [0.0, 60.0, 0.0],
                [0.0, 0.0, 0.1],
                [0.1 * 3f64.sqrt(), 0.0, 0.2],
            ),
            // Rolled 90 deg: a body yaw rate is a pitch rate of -r, a body pitch rate a yaw rate.
            ([90.0, 0.0, 0.0], [0.0, 0.05, 0.1], [0.0, -0.1, 0.05]),
        ] {
            let got = euler_rates(euler.map(deg), rates);
            for i in 0..3 {
                assert!(
                    (got[i] - want[i]).abs() < 1e-12,
                    "{euler:?} {rates:?}: {got:?}, want {want:?}"
                );
            }
        }
    }
}
