use super::*;
use ipc_types::Header;

fn setup() -> MetricsSetup {
    MetricsSetup {
        waypoints_m: vec![[0.0, 0.0, 0.0], [100.0, 0.0, 0.0]],
        fin_limit_rad: 0.4,
        vehicle_radius_m: 20.0,
        period_s: 0.1,
        acceptance_radius_m: 10.0,
        avoidance_radius_m: 150.0,
    }
}

fn nav(cycle: u64, position_m: [f64; 3], rudder_rad: f64) -> NavState {
    NavState {
        header: Header::new(cycle, cycle as f64 * 0.1),
        position_m,
        rudder_rad,
        ..NavState::default()
    }
}

/// The truth of one cycle: one static obstacle of radius 10 m at (50, 30, 0).
fn one_obstacle(header: Header) -> ObstacleTruth {
    let mut truth = ObstacleTruth {
        header,
        count: 1,
        ..Default::default()
    };
    truth.obstacles[0] = Obstacle {
        id: 9,
        position_m: [50.0, 30.0, 0.0],
        radius_m: 10.0,
        ..Default::default()
    };
    truth
}

/// Feeds one (position, rudder, obstacle in avoidance?) per cycle with one obstacle of
/// radius 10 m at (50, 30, 0), and compares the summary with `expect`.
fn check(cycles: &[([f64; 3], f64, bool)], expect: impl Fn(&Summary)) {
    let mut metrics = Metrics::new(setup());
    for (k, (p, rudder, avoiding)) in cycles.iter().enumerate() {
        let n = nav(k as u64, *p, *rudder);
        let truth = one_obstacle(n.header);
        let guidance = Guidance {
            header: n.header,
            obstacle_count: u32::from(*avoiding),
            ..Guidance::default()
        };
        let fin = FinCommand {
            header: n.header,
            rudder_cmd_rad: *rudder,
            ..Default::default()
        };
        metrics.observe(&n, &truth, Some(&guidance), Some(&fin));
    }
    expect(&metrics.summary());
}

#[test]
fn metrics() {
    check(
        &[
            ([0.0, 3.0, 0.0], 0.0, false),
            ([10.0, 4.0, 0.0], 0.4, true),
            ([20.0, 0.0, 0.0], -0.4, false),
        ],
        |s| {
            assert_eq!(s.cycles, 3);
            assert!((s.path_length_m - (101f64.sqrt() + 116f64.sqrt())).abs() < 1e-12);
            assert!((s.cross_track.rms_m - ((9.0 + 16.0) / 3.0f64).sqrt()).abs() < 1e-12);
            assert_eq!(s.cross_track.max_m, 4.0);
            assert_eq!(s.cross_track_outside_avoidance.samples, 2);
            assert!((s.cross_track_outside_avoidance.rms_m - (4.5f64).sqrt()).abs() < 1e-12);
            assert_eq!(s.clearances.len(), 1);
            let c = &s.clearances[0];
            assert!((c.min_clearance_m - (900f64 + 900.0).sqrt() + 10.0).abs() < 1e-9);
            assert!(!s.collision && !s.circles_met);
            assert!(!c.collided() && !c.circles_met());
            assert_eq!(s.least_clearance_m(), Some(c.min_clearance_m));
            assert!((s.rudder.saturated_s - 0.2).abs() < 1e-12);
            assert!((s.rudder.mean_abs_deg - (0.8f64 / 3.0).to_degrees()).abs() < 1e-9);
            assert!((s.rudder.mean_abs_cmd_rate_dps - (6.0f64).to_degrees()).abs() < 1e-9);
            assert_eq!(s.time_to_last_waypoint_s, None);
        },
    );
    // Passing through the sphere is a collision; brushing the vehicle circle is flagged.
    check(&[([50.0, 25.0, 0.0], 0.0, true)], |s| {
        assert!(s.collision && s.circles_met);
        assert!(s.clearances[0].collided() && s.clearances[0].circles_met());
        assert_eq!(s.least_clearance_m(), Some(-5.0));
    });
    check(&[([50.0, 5.0, 0.0], 0.0, true)], |s| {
        assert!(!s.collision && s.circles_met);
        assert!(!s.clearances[0].collided() && s.clearances[0].circles_met());
    });
    // No obstacle, no least clearance.
    assert_eq!(Metrics::new(setup()).summary().least_clearance_m(), None);
}

/// One cycle of [`trajectory`]: position, heading (deg), and whether the guard acted.
type Step = ([f64; 3], f64, bool);

/// Feeds `steps` (one per 0.1 s cycle) with one static obstacle of radius 10 m at
/// (50, 30, 0), the force field never considering it, and returns the summary.
fn trajectory(steps: &[Step]) -> Summary {
    let mut metrics = Metrics::new(setup());
    for (k, (p, heading_deg, guard)) in steps.iter().enumerate() {
        let mut n = nav(k as u64, *p, 0.0);
        n.euler_rad[2] = auv_vocabulary::wrap_angle_rad(heading_deg.to_radians());
        let truth = one_obstacle(n.header);
        let guidance = Guidance {
            header: n.header,
            layers: if *guard {
                ipc_types::layer_bits::GUARD
            } else {
                0
            },
            ..Guidance::default()
        };
        metrics.observe(&n, &truth, Some(&guidance), None);
    }
    metrics.summary()
}

#[test]
fn the_course_swing_counts_full_circles_not_back_and_forth() {
    let at = |heading: f64| ([0.0, 0.0, 0.0], heading, false);
    // (headings flown, swing expected)
    let cases: &[(&[f64], f64)] = &[
        (&[0.0, 45.0, 90.0, 45.0, 0.0, -45.0, -90.0], 180.0),
        // Across the +-180 seam: 20 deg, not 340.
        (&[170.0, 180.0, -170.0], 20.0),
        // A full circle to starboard, in 30 deg steps.
        (
            &[
                0.0, 30.0, 60.0, 90.0, 120.0, 150.0, 180.0, 210.0, 240.0, 270.0, 300.0, 330.0,
                360.0, 390.0,
            ],
            390.0,
        ),
    ];
    for (headings, swing) in cases {
        let steps: Vec<Step> = headings.iter().map(|h| at(*h)).collect();
        let s = trajectory(&steps);
        assert!(
            (s.course_swing_deg - swing).abs() < 1e-9,
            "{headings:?}: {}",
            s.course_swing_deg
        );
    }
}

#[test]
fn goal_passing_and_track_regained() {
    // Past the obstacle at 35 m from its centre for three cycles (a constant-distance
    // arc), then back to the track, ending 6 m from the last waypoint: the guard acted
    // during the arc.
    let steps: Vec<Step> = vec![
        ([0.0, 0.0, 0.0], 0.0, false),
        ([50.0, -5.0, 0.0], 0.0, true),
        (
            [50.0 + 35.0 * 0.6f64.sin(), 30.0 - 35.0 * 0.6f64.cos(), 0.0],
            0.0,
            true,
        ),
        (
            [50.0 + 35.0 * 1.0f64.sin(), 30.0 - 35.0 * 1.0f64.cos(), 0.0],
            0.0,
            true,
        ),
        ([80.0, -3.0, 0.0], 0.0, false),
        ([94.0, 0.0, 0.0], 0.0, false),
    ];
    let s = trajectory(&steps);
    let c = &s.clearances[0];
    assert!((c.cpa_distance_m - 35.0).abs() < 1e-9, "{c:?}");
    assert!((c.min_clearance_m - 25.0).abs() < 1e-9);
    assert!((c.at_time_s - 0.1).abs() < 1e-9, "the first time at 35 m");
    assert!(
        (c.passed_at_s - 0.3).abs() < 1e-9,
        "the last time within the band"
    );
    // Outside the 5 m band last at 0.3 s (11 m off the track at the arc's end), within it
    // from 0.4 s on: 0.1 s after passing.
    let regained = s.track_regained_s.expect("regained");
    assert!((regained - 0.1).abs() < 1e-9, "{regained}");
    assert!((s.final_distance_to_goal_m - 6.0).abs() < 1e-9);
    assert!(s.goal_reached, "6 m from the waypoint, within 10 m");
    assert_eq!(
        s.cross_track_inside_avoidance.samples, 3,
        "the guard's cycles"
    );
    assert_eq!(s.cross_track_outside_avoidance.samples, 3);
    // Ending 12 m away is not reaching the goal; ending off the track is not regaining it.
    let mut short = steps.clone();
    short[5] = ([88.0, 0.0, 0.0], 0.0, false);
    assert!(!trajectory(&short).goal_reached);
    let mut off = steps;
    off[5] = ([94.0, 9.0, 0.0], 0.0, false);
    assert_eq!(trajectory(&off).track_regained_s, None);
}

#[test]
fn track_errors_go_to_the_nearest_obstacle() {
    use ipc_types::{track_status, Track};
    let mut metrics = Metrics::new(setup());
    let mut truth = ObstacleTruth {
        count: 2,
        ..Default::default()
    };
    truth.obstacles[0] = Obstacle {
        id: 4,
        position_m: [0.0, 0.0, 0.0],
        velocity_mps: [1.0, 0.0, 0.0],
        radius_m: 5.0,
        ..Default::default()
    };
    truth.obstacles[1] = Obstacle {
        id: 9,
        position_m: [100.0, 0.0, 0.0],
        radius_m: 5.0,
        ..Default::default()
    };
    let mut tracks = ObstacleTracks {
        count: 3,
        ..Default::default()
    };
    let track = |x: f64, vx: f64, status: u32| Track {
        position_m: [x, 0.0, 0.0],
        velocity_mps: [vx, 0.0, 0.0],
        status,
        ..Default::default()
    };
    tracks.tracks[0] = track(3.0, 1.0, track_status::CONFIRMED);
    tracks.tracks[1] = track(96.0, 2.0, track_status::CONFIRMED);
    tracks.tracks[2] = track(1.0, 0.0, track_status::TENTATIVE);
    tracks.tracks[3] = track(99.0, 0.0, track_status::COASTING);
    metrics.observe_tracks(&truth, &tracks);
    let s = metrics.summary();
    let e: Vec<(u32, f64, f64)> = s
        .estimation
        .iter()
        .map(|e| (e.obstacle_id, e.position.rms_m, e.velocity.rms_m))
        .collect();
    assert_eq!(e, [(4, 3.0, 0.0), (9, 4.0, 2.0)]);
}

#[test]
fn polyline_distance() {
    let track = [[0.0, 0.0, 0.0], [10.0, 0.0, 0.0], [10.0, 10.0, 0.0]];
    for (p, d) in [
        ([5.0, 2.0, 0.0], 2.0),
        ([-3.0, 4.0, 0.0], 5.0),
        ([12.0, 5.0, 0.0], 2.0),
        ([10.0, 13.0, 4.0], 5.0),
    ] {
        assert!(
            (distance_to_polyline(&Vector3::from(p), &track) - d).abs() < 1e-12,
            "{p:?}"
        );
    }
}

#[test]
fn a_cycle_counts_when_it_has_its_navigation_state_and_truth() {
    let mut metrics = Metrics::new(setup());
    let header = |k| Header::new(k, k as f64 * 0.1);
    let full = |k: u64| Cycle {
        nav: Some(nav(k, [k as f64, 0.0, 0.0], 0.0)),
        truth: Some(one_obstacle(header(k))),
        tracks: Some(ObstacleTracks {
            header: header(k),
            ..Default::default()
        }),
        guidance: Some(Guidance::default()),
        fin: Some(FinCommand::default()),
    };
    // (cycle, taken, complete)
    let cases = [
        (full(0), true, true),
        (
            Cycle {
                tracks: None,
                ..full(1)
            },
            true,
            false,
        ),
        (
            Cycle {
                guidance: None,
                fin: None,
                ..full(2)
            },
            true,
            false,
        ),
        (
            Cycle {
                truth: None,
                ..full(3)
            },
            false,
            false,
        ),
        (
            Cycle {
                nav: None,
                ..full(4)
            },
            false,
            false,
        ),
        (Cycle::default(), false, false),
    ];
    for (i, (cycle, taken, complete)) in cases.iter().enumerate() {
        assert_eq!(metrics.observe_cycle(cycle), *taken, "case {i}");
        assert_eq!(cycle.complete(), *complete, "case {i}");
    }
    assert_eq!(metrics.summary().cycles, 3);
}
