//! The whole estimator: the ideal model as before, the scan schedule of the realistic one, and
//! repeatability from the seed.

use super::{at_time, obstacle, realistic};
use crate::{
    RealisticConfig, Sonar, SonarConfig, SonarModel, TrackEstimate, TrackStatus, TruthObstacle,
    VehiclePose,
};
use nalgebra::Vector3;

fn ideal_obstacle(id: u32, x: f64, radius_m: f64) -> TruthObstacle {
    obstacle(id, [x, 0.0, 0.0], [-1.0, 0.5, 0.0], radius_m)
}

/// Runs the ideal sonar (range 100 m) once per `(time, truth)` step and compares the ids it
/// reports and the age of the first.
fn check_ideal(steps: &[(f64, Vec<TruthObstacle>)], capacity: usize, expected: &[(&[u32], f64)]) {
    let mut sonar = Sonar::new(SonarConfig {
        model: SonarModel::Ideal { range_m: 100.0 },
    })
    .expect("valid");
    let pose = VehiclePose::at(Vector3::zeros());
    for ((time, truth), (ids, age)) in steps.iter().zip(expected) {
        let tracks = sonar.update(*time, &pose, truth, capacity);
        let got: Vec<u32> = tracks.iter().map(|t| t.id).collect();
        assert_eq!(got, *ids, "ids at t = {time}");
        assert!(tracks.iter().all(|t| t.status == TrackStatus::Confirmed));
        if let Some(first) = tracks.first() {
            assert_eq!(first.age_s, *age, "age at t = {time}");
            let truth_of = truth.iter().find(|o| o.id == first.id).expect("from truth");
            assert_eq!(first.position_m, truth_of.position_m);
            assert_eq!(first.velocity_mps, truth_of.velocity_mps);
            assert_eq!(first.covariance, [[0.0; 6]; 6]);
        }
    }
}

#[test]
fn ideal_sonar() {
    // Inside range (surface at 90 m), outside (surface at 110 m), nearest first.
    check_ideal(
        &[(
            0.0,
            vec![
                ideal_obstacle(1, 150.0, 60.0),
                ideal_obstacle(2, 170.0, 60.0),
                ideal_obstacle(3, 80.0, 10.0),
            ],
        )],
        16,
        &[(&[3, 1], 0.0)],
    );
    // Capacity keeps the nearest.
    check_ideal(
        &[(
            0.0,
            vec![
                ideal_obstacle(1, 50.0, 1.0),
                ideal_obstacle(2, 20.0, 1.0),
                ideal_obstacle(3, 30.0, 1.0),
            ],
        )],
        2,
        &[(&[2, 3], 0.0)],
    );
    // Age counts from the first report.
    check_ideal(
        &[
            (0.0, vec![ideal_obstacle(4, 500.0, 1.0)]),
            (1.0, vec![ideal_obstacle(4, 60.0, 1.0)]),
            (3.5, vec![ideal_obstacle(4, 50.0, 1.0)]),
        ],
        16,
        &[(&[], 0.0), (&[4], 0.0), (&[4], 2.5)],
    );
    // Non-finite truth is never passed on.
    let mut bad = ideal_obstacle(5, 10.0, 1.0);
    bad.velocity_mps.x = f64::NAN;
    check_ideal(
        &[(0.0, vec![bad, ideal_obstacle(6, 10.0, 1.0)])],
        16,
        &[(&[6], 0.0)],
    );
}

/// At `control_rate_hz` with scans at `scan_rate_hz`, the cycles `k` (time `k / rate`, as the
/// plant computes it) at which a scan updates the one track are `expected` (a scan lowers
/// the covariance; between scans it only grows).
fn check_schedule(control_rate_hz: f64, scan_rate_hz: f64, cycles: u64, expected: &[u64]) {
    let config = realistic(|c| {
        c.scan_rate_hz = scan_rate_hz;
        c.detection_probability = 1.0;
        c.false_alarms_per_scan = 0.0;
    });
    let mut sonar = Sonar::new(SonarConfig {
        model: SonarModel::Realistic(config),
    })
    .expect("valid");
    let pose = VehiclePose::at(Vector3::zeros());
    let truth = [obstacle(1, [100.0, 0.0, 0.0], [0.0, 0.0, 0.0], 5.0)];
    let mut last_trace = f64::INFINITY;
    let mut scans = Vec::new();
    for k in 0..cycles {
        let time_s = k as f64 * (1.0 / control_rate_hz);
        let tracks = sonar.update(time_s, &pose, &truth, 16);
        let trace = tracks.first().map_or(f64::INFINITY, |t| {
            (0..6).map(|i| t.covariance[i][i]).sum::<f64>()
        });
        if trace < last_trace {
            scans.push(k);
        }
        last_trace = trace;
    }
    assert_eq!(
        scans, expected,
        "{control_rate_hz} Hz control, {scan_rate_hz} Hz scans"
    );
}

#[test]
fn scans_happen_on_the_first_cycle_at_or_after_each_scan_time() {
    check_schedule(50.0, 2.0, 80, &[0, 25, 50, 75]);
    check_schedule(50.0, 3.0, 60, &[0, 17, 34, 50]);
    check_schedule(10.0, 4.0, 12, &[0, 3, 5, 8, 10]);
    check_schedule(50.0, 50.0, 4, &[0, 1, 2, 3]);
}

/// A Fig. 17-like encounter seen from a vehicle moving and turning at 50 Hz for `cycles`.
fn run(config: RealisticConfig, cycles: u64) -> Vec<Vec<TrackEstimate>> {
    let mut sonar = Sonar::new(SonarConfig {
        model: SonarModel::Realistic(config),
    })
    .expect("valid");
    let world = [
        obstacle(1, [180.0, -177.0, 190.0], [-2.5, 1.0, -2.0], 60.0),
        obstacle(2, [180.0, -177.0, 190.0], [-0.6, 2.0, -1.2], 60.0),
    ];
    (0..cycles)
        .map(|k| {
            let t = k as f64 * 0.02;
            let pose = VehiclePose {
                position_m: Vector3::new(1.0, -1.0, 0.8) * t,
                yaw_rad: -0.8 + 0.002 * t,
                pitch_rad: -0.6,
            };
            let truth: Vec<TruthObstacle> = world.iter().map(|o| at_time(o, t)).collect();
            sonar.update(t, &pose, &truth, 16)
        })
        .collect()
}

#[test]
fn the_same_seed_gives_the_same_output() {
    let config = |seed| realistic(|c| c.seed = seed);
    let first = run(config(3), 1500);
    assert!(
        first.last().is_some_and(|l| l
            .iter()
            .filter(|t| t.status != TrackStatus::Tentative)
            .count()
            == 2),
        "both obstacles tracked: {:?}",
        first.last()
    );
    // Bit for bit: PartialEq on f64 is exact.
    assert_eq!(first, run(config(3), 1500));
    assert_ne!(first, run(config(4), 1500));
}
