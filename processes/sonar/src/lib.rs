//! The obstacle estimator: what the planner knows of the obstacles.
//!
//! [`SonarConfig`] selects the sensor model; [`Sonar`] turns the vehicle's position and the
//! world's ground truth of one cycle into [`TrackEstimate`]s. The only model so far is
//! [`SonarModel::Ideal`], the paper's assumption that obstacle positions are sensed in real
//! time: every obstacle whose sphere comes within the sensor range is reported exactly, with
//! its true velocity and a zero covariance. Pure computation: no IPC, clock or files.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// An obstacle as the world knows it (ground truth).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TruthObstacle {
    pub id: u32,
    pub position_m: Vector3<f64>,
    pub velocity_mps: Vector3<f64>,
    pub radius_m: f64,
}

/// What the estimator reports of one obstacle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackEstimate {
    pub id: u32,
    pub position_m: Vector3<f64>,
    pub velocity_mps: Vector3<f64>,
    pub radius_m: f64,
    /// Time since the obstacle was first reported, s.
    pub age_s: f64,
    /// Covariance of (position, velocity), m^2 and (m/s)^2; zero for the ideal sensor.
    pub covariance: [[f64; 6]; 6],
}

/// The sensor model, chosen in the launch file's `[sonar]` section by `model = "..."`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "model", rename_all = "snake_case", deny_unknown_fields)]
pub enum SonarModel {
    /// Exact positions and velocities of every obstacle whose surface is within `range_m` of
    /// the vehicle (the paper's assumption).
    Ideal {
        /// Sensor range, m: an obstacle is reported while the distance from the vehicle to its
        /// sphere's surface is at most this.
        range_m: f64,
    },
}

/// The `[sonar]` section of a launch file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct SonarConfig {
    pub model: SonarModel,
}

impl Default for SonarConfig {
    /// The ideal sensor with a range well beyond the paper's avoidance circle, so that an
    /// obstacle is known before it matters.
    fn default() -> Self {
        SonarConfig {
            model: SonarModel::Ideal { range_m: 300.0 },
        }
    }
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SonarConfigError {
    #[error("range_m must be a positive finite number, not {0}")]
    BadRange(f64),
}

impl SonarConfig {
    pub fn validate(&self) -> Result<(), SonarConfigError> {
        match self.model {
            SonarModel::Ideal { range_m } => {
                if !(range_m.is_finite() && range_m > 0.0) {
                    return Err(SonarConfigError::BadRange(range_m));
                }
            }
        }
        Ok(())
    }
}

/// The estimator's state across cycles.
#[derive(Debug, Clone)]
pub struct Sonar {
    config: SonarConfig,
    /// When each obstacle id was first reported, s of simulation time.
    first_seen_s: Vec<(u32, f64)>,
}

impl Sonar {
    pub fn new(config: SonarConfig) -> Result<Sonar, SonarConfigError> {
        config.validate()?;
        Ok(Sonar {
            config,
            first_seen_s: Vec::new(),
        })
    }

    /// The estimates at simulation time `time_s` for a vehicle at `vehicle_m`, at most
    /// `capacity` of them, nearest first. Non-finite truth entries are skipped.
    pub fn update(
        &mut self,
        time_s: f64,
        vehicle_m: &Vector3<f64>,
        truth: &[TruthObstacle],
        capacity: usize,
    ) -> Vec<TrackEstimate> {
        let SonarModel::Ideal { range_m } = self.config.model;
        let mut seen: Vec<(f64, TrackEstimate)> = truth
            .iter()
            .filter(|o| {
                o.position_m
                    .iter()
                    .chain(o.velocity_mps.iter())
                    .all(|v| v.is_finite())
                    && o.radius_m.is_finite()
            })
            .filter_map(|o| {
                let surface_m = (o.position_m - vehicle_m).norm() - o.radius_m;
                (surface_m <= range_m).then_some((surface_m, o))
            })
            .map(|(surface_m, o)| {
                let first = self.first_seen(o.id, time_s);
                (
                    surface_m,
                    TrackEstimate {
                        id: o.id,
                        position_m: o.position_m,
                        velocity_mps: o.velocity_mps,
                        radius_m: o.radius_m,
                        age_s: time_s - first,
                        covariance: [[0.0; 6]; 6],
                    },
                )
            })
            .collect();
        seen.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.id.cmp(&b.1.id)));
        seen.into_iter().take(capacity).map(|(_, t)| t).collect()
    }

    fn first_seen(&mut self, id: u32, time_s: f64) -> f64 {
        match self.first_seen_s.iter().find(|(i, _)| *i == id) {
            Some((_, t)) => *t,
            None => {
                self.first_seen_s.push((id, time_s));
                time_s
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn obstacle(id: u32, x: f64, radius_m: f64) -> TruthObstacle {
        TruthObstacle {
            id,
            position_m: Vector3::new(x, 0.0, 0.0),
            velocity_mps: Vector3::new(-1.0, 0.5, 0.0),
            radius_m,
        }
    }

    /// Runs the ideal sonar (range 100 m) once per `(time, truth)` step and compares the ids it
    /// reports and the age of the first.
    fn check(steps: &[(f64, Vec<TruthObstacle>)], capacity: usize, expected: &[(&[u32], f64)]) {
        let mut sonar = Sonar::new(SonarConfig {
            model: SonarModel::Ideal { range_m: 100.0 },
        })
        .expect("valid");
        for ((time, truth), (ids, age)) in steps.iter().zip(expected) {
            let tracks = sonar.update(*time, &Vector3::zeros(), truth, capacity);
            let got: Vec<u32> = tracks.iter().map(|t| t.id).collect();
            assert_eq!(got, *ids, "ids at t = {time}");
            if let Some(first) = tracks.first() {
                assert_eq!(first.age_s, *age, "age at t = {time}");
                let truth_of = truth.iter().find(|o| o.id == first.id).expect("from truth");
                assert_eq!(first.position_m, truth_of.position_m);
                assert_eq!(first.velocity_mps, truth_of.velocity_mps);
            }
        }
    }

    #[test]
    fn ideal_sonar() {
        // Inside range (surface at 90 m), outside (surface at 110 m), nearest first.
        check(
            &[(
                0.0,
                vec![
                    obstacle(1, 150.0, 60.0),
                    obstacle(2, 170.0, 60.0),
                    obstacle(3, 80.0, 10.0),
                ],
            )],
            16,
            &[(&[3, 1], 0.0)],
        );
        // Capacity keeps the nearest.
        check(
            &[(
                0.0,
                vec![
                    obstacle(1, 50.0, 1.0),
                    obstacle(2, 20.0, 1.0),
                    obstacle(3, 30.0, 1.0),
                ],
            )],
            2,
            &[(&[2, 3], 0.0)],
        );
        // Age counts from the first report.
        check(
            &[
                (0.0, vec![obstacle(4, 500.0, 1.0)]),
                (1.0, vec![obstacle(4, 60.0, 1.0)]),
                (3.5, vec![obstacle(4, 50.0, 1.0)]),
            ],
            16,
            &[(&[], 0.0), (&[4], 0.0), (&[4], 2.5)],
        );
        // Non-finite truth is never passed on.
        let mut bad = obstacle(5, 10.0, 1.0);
        bad.velocity_mps.x = f64::NAN;
        check(
            &[(0.0, vec![bad, obstacle(6, 10.0, 1.0)])],
            16,
            &[(&[6], 0.0)],
        );
    }

    #[test]
    fn config() {
        let parsed: SonarConfig =
            toml::from_str("model = \"ideal\"\nrange_m = 250.0").expect("parses");
        assert_eq!(parsed.model, SonarModel::Ideal { range_m: 250.0 });
        assert!(toml::from_str::<SonarConfig>("model = \"ideal\"\nrange = 250.0").is_err());
        assert!(toml::from_str::<SonarConfig>("model = \"magic\"").is_err());
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let config = SonarConfig {
                model: SonarModel::Ideal { range_m: bad },
            };
            assert!(
                matches!(config.validate(), Err(SonarConfigError::BadRange(_))),
                "{bad}"
            );
        }
    }
}
