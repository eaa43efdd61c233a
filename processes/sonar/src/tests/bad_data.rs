//! Bad numbers in the truth, the pose, the time, a detection or a track are refused and
//! counted, never passed on; nothing non-finite is ever output.

use super::{obstacle, realistic};
use crate::{
    Detection, FieldOfView, RejectCounts, Sonar, SonarConfig, SonarModel, Tracker, TrackerSettings,
    TruthObstacle, VehiclePose,
};
use nalgebra::{Matrix3, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn ideal() -> SonarModel {
    SonarModel::Ideal { range_m: 300.0 }
}

fn exact() -> SonarModel {
    SonarModel::Realistic(realistic(|c| {
        c.detection_probability = 1.0;
        c.false_alarms_per_scan = 0.0;
        c.confirm_hits = 1;
    }))
}

/// One input of a cycle of the whole estimator.
struct Cycle {
    time_s: f64,
    pose: VehiclePose,
    truth: Vec<TruthObstacle>,
}

fn cycle(time_s: f64, truth: Vec<TruthObstacle>) -> Cycle {
    Cycle {
        time_s,
        pose: VehiclePose::at(Vector3::zeros()),
        truth,
    }
}

/// Runs `model` over `cycles`; the counts at the end are `expected`, every output is finite,
/// and the ids reported in the last cycle are `last_ids`.
fn check(model: SonarModel, cycles: &[Cycle], expected: RejectCounts, last_ids: &[u32]) {
    let mut sonar = Sonar::new(SonarConfig { model }).expect("valid");
    let mut last = Vec::new();
    for c in cycles {
        last = sonar.update(c.time_s, &c.pose, &c.truth, 16);
        assert!(last.iter().all(|t| t.is_finite()), "{last:?}");
    }
    assert_eq!(sonar.rejected(), expected);
    let ids: Vec<u32> = last.iter().map(|t| t.id).collect();
    assert_eq!(ids, last_ids);
}

fn good() -> TruthObstacle {
    obstacle(7, [100.0, 0.0, 0.0], [0.0, 0.0, 0.0], 5.0)
}

fn bad_truth() -> Vec<TruthObstacle> {
    let with = |f: fn(&mut TruthObstacle)| {
        let mut o = obstacle(9, [90.0, 1.0, 0.0], [0.0, 0.0, 0.0], 5.0);
        f(&mut o);
        o
    };
    vec![
        with(|o| o.position_m.x = f64::NAN),
        with(|o| o.position_m.z = f64::INFINITY),
        with(|o| o.position_m.y = 1.0e9),
        with(|o| o.velocity_mps.y = f64::NEG_INFINITY),
        with(|o| o.velocity_mps.x = 1.0e3),
        with(|o| o.radius_m = f64::NAN),
        with(|o| o.radius_m = 0.0),
        with(|o| o.radius_m = -5.0),
        with(|o| o.radius_m = 1.0e6),
        good(),
    ]
}

#[test]
fn bad_truth_time_and_pose_are_refused_and_counted() {
    let truth_rejects = RejectCounts {
        truth_entries: 9,
        ..RejectCounts::default()
    };
    check(ideal(), &[cycle(0.0, bad_truth())], truth_rejects, &[7]);
    check(exact(), &[cycle(0.0, bad_truth())], truth_rejects, &[1]);
    // Non-finite time, a time going back, a bad pose: counted, the track stays and is finite.
    let bad_pose = |f: fn(&mut VehiclePose)| {
        let mut c = cycle(0.6, vec![good()]);
        f(&mut c.pose);
        c
    };
    check(
        exact(),
        &[
            cycle(0.0, vec![good()]),
            cycle(0.5, vec![good()]),
            cycle(f64::NAN, vec![good()]),
            cycle(f64::INFINITY, vec![good()]),
            cycle(2.0e9, vec![good()]),
            cycle(0.4, vec![good()]),
            bad_pose(|p| p.position_m.x = f64::NAN),
            bad_pose(|p| p.yaw_rad = f64::INFINITY),
            bad_pose(|p| p.pitch_rad = f64::NAN),
            bad_pose(|p| p.position_m.y = 1.0e12),
        ],
        RejectCounts {
            times: 4,
            vehicle_states: 4,
            ..RejectCounts::default()
        },
        &[1],
    );
    check(
        ideal(),
        &[
            cycle(f64::NAN, vec![good()]),
            Cycle {
                pose: VehiclePose::at(Vector3::new(f64::NAN, 0.0, 0.0)),
                ..cycle(0.0, vec![good()])
            },
            cycle(1.0, vec![good()]),
        ],
        RejectCounts {
            times: 1,
            vehicle_states: 1,
            ..RejectCounts::default()
        },
        &[7],
    );
}

/// Feeds `detections` to a fresh tracker in one scan; the counts are `expected` and `tracks`
/// tracks were started.
fn check_detections(detections: &[Detection], expected: RejectCounts, tracks: usize) {
    let config = realistic(|c| c.max_tracks = 2);
    let mut tracker = Tracker::new(TrackerSettings::from_config(&config).expect("valid"));
    let fov = FieldOfView {
        max_range_m: 300.0,
        half_horizontal_rad: 1.0,
        half_vertical_rad: 0.3,
    };
    tracker.scan(0.0, &VehiclePose::at(Vector3::zeros()), &fov, detections);
    assert_eq!(*tracker.rejected(), expected);
    assert_eq!(tracker.len(), tracks);
    let estimates = tracker.estimates(1.0, &Vector3::zeros(), 16);
    assert!(estimates.iter().all(|e| e.is_finite()));
}

#[test]
fn bad_detections_are_refused_and_counted() {
    let good = |x: f64| Detection {
        position_m: Vector3::new(x, 0.0, 0.0),
        covariance_m2: Matrix3::identity(),
        radius_m: 5.0,
    };
    let with = |f: fn(&mut Detection)| {
        let mut d = good(50.0);
        f(&mut d);
        d
    };
    let bad = [
        with(|d| d.position_m.x = f64::NAN),
        with(|d| d.position_m.y = f64::INFINITY),
        with(|d| d.position_m.z = -2.0e6),
        with(|d| d.radius_m = f64::NAN),
        with(|d| d.radius_m = 0.0),
        with(|d| d.covariance_m2[(1, 1)] = f64::NAN),
        with(|d| d.covariance_m2[(2, 2)] = 1.0e300),
        with(|d| d.covariance_m2[(0, 0)] = -1.0),
        // Not symmetric, and symmetric but not positive definite.
        with(|d| d.covariance_m2[(0, 1)] = 0.5),
        with(|d| {
            d.covariance_m2[(0, 1)] = 2.0;
            d.covariance_m2[(1, 0)] = 2.0;
        }),
    ];
    let detections = |n| RejectCounts {
        detections: n,
        ..RejectCounts::default()
    };
    check_detections(&bad, detections(10), 0);
    let mut mixed = bad.to_vec();
    mixed.push(good(100.0));
    check_detections(&mixed, detections(10), 1);
    // Beyond max_tracks (2): counted apart.
    check_detections(
        &[good(100.0), good(150.0), good(200.0)],
        RejectCounts {
            track_limit: 1,
            ..RejectCounts::default()
        },
        2,
    );
}

#[test]
fn diverged_tracks_are_dropped_and_counted() {
    let config = realistic(|c| c.confirm_hits = 1);
    let fov = FieldOfView {
        max_range_m: 300.0,
        half_horizontal_rad: 1.0,
        half_vertical_rad: 0.3,
    };
    let pose = VehiclePose::at(Vector3::zeros());
    let detection = Detection {
        position_m: Vector3::new(100.0, 0.0, 0.0),
        covariance_m2: Matrix3::identity(),
        radius_m: 5.0,
    };
    for (scale, at_scan) in [
        (f64::NAN, true),
        (-1.0, true),
        (f64::INFINITY, false),
        (-1.0, false),
    ] {
        let mut tracker = Tracker::new(TrackerSettings::from_config(&config).expect("valid"));
        tracker.scan(0.0, &pose, &fov, &[detection]);
        tracker.corrupt_first_track(scale);
        if at_scan {
            tracker.scan(0.5, &pose, &fov, &[]);
        } else {
            assert!(tracker.estimates(0.2, &pose.position_m, 16).is_empty());
        }
        assert_eq!(tracker.rejected().diverged_tracks, 1, "scale {scale}");
        assert!(tracker.is_empty());
    }
}

#[test]
fn extreme_but_valid_inputs_never_give_a_non_finite_output() {
    let config = realistic(|c| {
        c.false_alarms_per_scan = 3.0;
        c.process_noise_psd_m2ps3 = 1000.0;
        c.scan_rate_hz = 1000.0;
    });
    let mut sonar = Sonar::new(SonarConfig {
        model: SonarModel::Realistic(config),
    })
    .expect("valid");
    let mut rng = ChaCha8Rng::seed_from_u64(99);
    let mut time_s = 0.0;
    for _ in 0..1000 {
        time_s += rng.random_range(0.0..100.0);
        let big = |rng: &mut ChaCha8Rng| rng.random_range(-1.0e6..1.0e6);
        let pose = VehiclePose {
            position_m: Vector3::new(big(&mut rng), big(&mut rng), big(&mut rng)),
            yaw_rad: rng.random_range(-50.0..50.0),
            pitch_rad: rng.random_range(-50.0..50.0),
        };
        let truth: Vec<TruthObstacle> = (0..rng.random_range(0..16))
            .map(|i| {
                let near = pose.position_m
                    + Vector3::new(
                        rng.random_range(-300.0..300.0),
                        rng.random_range(-300.0..300.0),
                        rng.random_range(-300.0..300.0),
                    );
                obstacle(
                    i,
                    [near.x, near.y, near.z],
                    [
                        rng.random_range(-50.0..50.0),
                        0.0,
                        rng.random_range(-50.0..50.0),
                    ],
                    rng.random_range(1e-3..1e4),
                )
            })
            .collect();
        let out = sonar.update(time_s, &pose, &truth, 16);
        assert!(out.len() <= 16);
        assert!(out.iter().all(|t| t.is_finite()), "{out:?}");
    }
}
