//! Tracker scenarios with known truth: confirmation, missed detections, false alarms, an
//! obstacle leaving the field of view, crossing obstacles.

use super::{at_time, obstacle, realistic};
use crate::{
    FieldOfView, RealisticConfig, SensorModel, TrackEstimate, TrackStatus, Tracker,
    TrackerSettings, TruthObstacle, VehiclePose,
};
use nalgebra::Vector3;
use std::collections::BTreeMap;
use TrackStatus::{Coasting, Confirmed, Tentative};

/// A scripted run of the sensor and tracker, one scan per step at the configured rate.
struct Scenario {
    config: RealisticConfig,
    /// The vehicle's pose at each scan.
    pose: fn(usize) -> VehiclePose,
    /// Truth at time 0 (moving at constant velocity).
    obstacles: Vec<TruthObstacle>,
    /// (scan, truth id): that obstacle is not detected in that scan.
    missed: Vec<(usize, u32)>,
    /// (scan, NED point): a false alarm there in that scan.
    false_alarms: Vec<(usize, [f64; 3])>,
    scans: usize,
}

/// What must hold.
enum Expect {
    /// At this scan, the statuses of the tracks whose nearest obstacle (within 10 m) has this
    /// truth id, sorted; truth id 0 stands for the tracks near no obstacle.
    Statuses(usize, u32, &'static [TrackStatus]),
    /// The one track of this truth id has the same track id at both scans.
    SameTrack(u32, usize, usize),
    /// No track of this truth id is ever confirmed or coasting.
    NeverConfirmed(u32),
}

/// Which obstacle each track belongs to, by nearest centre within 10 m (0: none).
fn label(estimate: &TrackEstimate, truth: &[TruthObstacle]) -> u32 {
    truth
        .iter()
        .map(|o| ((o.position_m - estimate.position_m).norm(), o.id))
        .filter(|(d, _)| *d < 10.0)
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .map_or(0, |(_, id)| id)
}

/// Runs `scenario` and checks every expectation; also that every output is finite and that
/// nothing was refused.
fn check(scenario: Scenario, expected: &[Expect]) {
    let mut sensor = SensorModel::new(&scenario.config).expect("valid");
    let mut tracker = Tracker::new(TrackerSettings::from_config(&scenario.config).expect("valid"));
    let fov: FieldOfView = *sensor.field_of_view();
    // Per scan: truth id -> [(track id, status)].
    let mut history: Vec<BTreeMap<u32, Vec<(u32, TrackStatus)>>> = Vec::new();
    for scan in 0..scenario.scans {
        let time_s = scan as f64 / scenario.config.scan_rate_hz;
        let pose = (scenario.pose)(scan);
        let truth: Vec<TruthObstacle> = scenario
            .obstacles
            .iter()
            .map(|o| at_time(o, time_s))
            .collect();
        let detected: Vec<TruthObstacle> = truth
            .iter()
            .filter(|o| !scenario.missed.contains(&(scan, o.id)))
            .copied()
            .collect();
        let (mut detections, _) = sensor.scan(&pose, &detected);
        for (_, p) in scenario.false_alarms.iter().filter(|(s, _)| *s == scan) {
            let polar = FieldOfView::to_polar(&pose, &Vector3::from(*p));
            assert!(
                fov.contains(&polar),
                "scripted false alarm {p:?} out of view"
            );
            detections.push(sensor.detection_at(&pose, &polar, 1.0));
        }
        tracker.scan(time_s, &pose, &fov, &detections);
        let estimates = tracker.estimates(time_s, &pose.position_m, 16);
        let mut by_truth: BTreeMap<u32, Vec<(u32, TrackStatus)>> = BTreeMap::new();
        for e in &estimates {
            assert!(e.is_finite(), "scan {scan}: {e:?}");
            by_truth
                .entry(label(e, &truth))
                .or_default()
                .push((e.id, e.status));
        }
        history.push(by_truth);
    }
    assert_eq!(tracker.rejected().total(), 0, "{:?}", tracker.rejected());
    let order = |s: &TrackStatus| match s {
        Tentative => 0,
        Confirmed => 1,
        Coasting => 2,
    };
    for e in expected {
        match e {
            Expect::Statuses(scan, id, statuses) => {
                let mut got: Vec<TrackStatus> = history[*scan]
                    .get(id)
                    .map(|v| v.iter().map(|(_, s)| *s).collect())
                    .unwrap_or_default();
                got.sort_by_key(order);
                assert_eq!(
                    got, *statuses,
                    "scan {scan}, truth {id}: {:?}",
                    history[*scan]
                );
            }
            Expect::SameTrack(id, a, b) => {
                let track = |scan: usize| match history[scan].get(id).map(Vec::as_slice) {
                    Some([(track, _)]) => *track,
                    other => panic!("scan {scan}: truth {id} has tracks {other:?}"),
                };
                assert_eq!(track(*a), track(*b), "truth {id}: scans {a} and {b}");
            }
            Expect::NeverConfirmed(id) => {
                for (scan, by_truth) in history.iter().enumerate() {
                    let tracks = by_truth.get(id).map(Vec::as_slice).unwrap_or_default();
                    assert!(
                        tracks.iter().all(|(_, s)| *s == Tentative),
                        "scan {scan}: truth {id} has {tracks:?}"
                    );
                }
            }
        }
    }
}

/// Exact detections, no random misses or false alarms: the tracker's logic alone.
fn scripted() -> RealisticConfig {
    realistic(|c| {
        c.detection_probability = 1.0;
        c.false_alarms_per_scan = 0.0;
    })
}

fn north(_: usize) -> VehiclePose {
    VehiclePose::at(Vector3::zeros())
}

fn one_ahead() -> Vec<TruthObstacle> {
    vec![obstacle(1, [150.0, 10.0, 5.0], [-1.0, 0.5, 0.0], 5.0)]
}

#[test]
fn confirmation_and_missed_detections() {
    // M = 3 of N = 4: tentative for two scans, confirmed at the third.
    check(
        Scenario {
            config: scripted(),
            pose: north,
            obstacles: one_ahead(),
            missed: vec![],
            false_alarms: vec![],
            scans: 4,
        },
        &[
            Expect::Statuses(0, 1, &[Tentative]),
            Expect::Statuses(1, 1, &[Tentative]),
            Expect::Statuses(2, 1, &[Confirmed]),
            Expect::Statuses(3, 1, &[Confirmed]),
            Expect::SameTrack(1, 0, 3),
        ],
    );
    // Confirmation with a miss in between: hit, miss, hit, hit.
    check(
        Scenario {
            config: scripted(),
            pose: north,
            obstacles: one_ahead(),
            missed: vec![(1, 1)],
            false_alarms: vec![],
            scans: 4,
        },
        &[
            Expect::Statuses(2, 1, &[Tentative]),
            Expect::Statuses(3, 1, &[Confirmed]),
            Expect::SameTrack(1, 0, 3),
        ],
    );
    // Two misses in the first three scans: it can no longer make 3 of 4 and goes; the next
    // detection starts a new track.
    check(
        Scenario {
            config: scripted(),
            pose: north,
            obstacles: one_ahead(),
            missed: vec![(1, 1), (2, 1)],
            false_alarms: vec![],
            scans: 4,
        },
        &[
            Expect::Statuses(1, 1, &[Tentative]),
            Expect::Statuses(2, 1, &[]),
            Expect::Statuses(3, 1, &[Tentative]),
        ],
    );
    // A confirmed track missed K - 1 = 4 times coasts and is confirmed again, the same track.
    check(
        Scenario {
            config: scripted(),
            pose: north,
            obstacles: one_ahead(),
            missed: (5..9).map(|s| (s, 1)).collect(),
            false_alarms: vec![],
            scans: 12,
        },
        &[
            Expect::Statuses(4, 1, &[Confirmed]),
            Expect::Statuses(5, 1, &[Coasting]),
            Expect::Statuses(8, 1, &[Coasting]),
            Expect::Statuses(9, 1, &[Confirmed]),
            Expect::SameTrack(1, 4, 11),
        ],
    );
    // K = 5 consecutive misses in view delete it.
    check(
        Scenario {
            config: scripted(),
            pose: north,
            obstacles: one_ahead(),
            missed: (5..10).map(|s| (s, 1)).collect(),
            false_alarms: vec![],
            scans: 11,
        },
        &[
            Expect::Statuses(8, 1, &[Coasting]),
            Expect::Statuses(9, 1, &[]),
            Expect::Statuses(10, 1, &[Tentative]),
        ],
    );
}

#[test]
fn false_alarms_do_not_become_confirmed_tracks() {
    // One false alarm: a tentative track that goes after two misses; two at the same place
    // in a row: still only two hits of four.
    check(
        Scenario {
            config: scripted(),
            pose: north,
            obstacles: one_ahead(),
            missed: vec![],
            false_alarms: vec![
                (3, [100.0, -40.0, 0.0]),
                (6, [200.0, 50.0, 10.0]),
                (7, [200.0, 50.5, 10.0]),
            ],
            scans: 11,
        },
        &[
            Expect::Statuses(3, 0, &[Tentative]),
            Expect::Statuses(4, 0, &[Tentative]),
            Expect::Statuses(5, 0, &[]),
            Expect::Statuses(7, 0, &[Tentative]),
            Expect::Statuses(8, 0, &[Tentative]),
            Expect::Statuses(9, 0, &[]),
            Expect::Statuses(10, 1, &[Confirmed]),
        ],
    );
    // Random false alarms only, for 2000 scans (1000 s): at the default rate, and at eight times
    // it with 4 of 5 to confirm; no track is ever confirmed.
    for (rate, hits, window) in [(0.5, 3, 4), (4.0, 4, 5)] {
        check(
            Scenario {
                config: realistic(|c| {
                    c.false_alarms_per_scan = rate;
                    c.confirm_hits = hits;
                    c.confirm_window = window;
                    c.seed = 5;
                }),
                pose: north,
                obstacles: vec![],
                missed: vec![],
                false_alarms: vec![],
                scans: 2000,
            },
            &[Expect::NeverConfirmed(0)],
        );
    }
}

#[test]
fn out_of_view_tracks_coast() {
    // An obstacle crossing ahead at 10 m/s leaves the sector after about 18 s: its track
    // coasts, unharmed by the miss rule, until max_coast_s (20 s) after its last update.
    check(
        Scenario {
            config: RealisticConfig {
                max_coast_s: 20.0,
                ..scripted()
            },
            pose: north,
            obstacles: vec![obstacle(1, [100.0, 0.0, 0.0], [0.0, 10.0, 0.0], 5.0)],
            missed: vec![],
            false_alarms: vec![],
            scans: 100,
        },
        &[
            Expect::Statuses(10, 1, &[Confirmed]),
            Expect::Statuses(60, 1, &[Coasting]),
            Expect::Statuses(99, 1, &[]),
            Expect::SameTrack(1, 10, 60),
        ],
    );
    // The vehicle turns away for 5 s (10 scans: more than K) and back, and the obstacle is no
    // longer detected: misses count again from there, and K of them delete the track.
    fn turning(scan: usize) -> VehiclePose {
        let yaw_rad = if (10..20).contains(&scan) {
            std::f64::consts::PI
        } else {
            0.0
        };
        VehiclePose {
            yaw_rad,
            ..VehiclePose::at(Vector3::zeros())
        }
    }
    check(
        Scenario {
            config: scripted(),
            pose: turning,
            obstacles: vec![obstacle(1, [150.0, 0.0, 0.0], [0.0, 0.0, 0.0], 5.0)],
            missed: (20..30).map(|s| (s, 1)).collect(),
            false_alarms: vec![],
            scans: 30,
        },
        &[
            Expect::Statuses(9, 1, &[Confirmed]),
            Expect::Statuses(19, 1, &[Coasting]),
            Expect::Statuses(23, 1, &[Coasting]),
            Expect::Statuses(24, 1, &[]),
            Expect::SameTrack(1, 9, 23),
        ],
    );
}

#[test]
fn crossing_obstacles_keep_their_identities() {
    // Two obstacles 150 m ahead cross at 53 deg and at 28 deg (closest at t = 20 s, scan 40),
    // with the default noise, misses and false alarms, for several seeds: each keeps its track
    // from 5 s before the crossing (5 to 10 m apart) to 5 s after.
    for seed in 1..=8 {
        for lateral_mps in [1.0, 0.5] {
            check(
                Scenario {
                    config: realistic(|c| c.seed = seed),
                    pose: north,
                    obstacles: vec![
                        obstacle(
                            1,
                            [150.0 - 20.0 * lateral_mps, -40.0, 0.0],
                            [lateral_mps, 2.0, 0.0],
                            5.0,
                        ),
                        obstacle(
                            2,
                            [150.0 + 20.0 * lateral_mps, -40.0, 0.0],
                            [-lateral_mps, 2.0, 0.0],
                            5.0,
                        ),
                    ],
                    missed: vec![],
                    false_alarms: vec![],
                    scans: 80,
                },
                &[
                    Expect::SameTrack(1, 30, 50),
                    Expect::SameTrack(2, 30, 50),
                    Expect::NeverConfirmed(0),
                ],
            );
        }
    }
}
