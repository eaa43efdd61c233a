//! The extension layers around the paper's method (`auv_planner::extensions`), each on its
//! own: arrival within the acceptance radius and the re-approach, the line-of-sight track
//! layer, and the velocity-obstacle guard (its choice, its starboard tie-break, its
//! committed side, its watch beyond the onset, astern of a faster crossing obstacle, a young
//! track kept in view), plus their configuration.

mod common;

use auv_planner::extensions::{layer_bits, GuardConfig, Profile};
use auv_planner::{
    ExtensionsConfig, MissionStatus, ObstacleInput, Planner, PlannerConfig, VehicleInput,
};
use common::*;
use std::f64::consts::FRAC_PI_4;

/// A level leg due north at 100 m depth, 600 m long.
const NORTH: [[f64; 3]; 2] = [[0.0, 0.0, 100.0], [600.0, 0.0, 100.0]];

/// The default planner (every layer on) on `waypoints`, with `change` applied.
fn extended(waypoints: &[[f64; 3]], change: impl Fn(&mut ExtensionsConfig)) -> Planner {
    let mut config = PlannerConfig {
        waypoints_m: waypoints.to_vec(),
        algorithm: auv_planner::Algorithm::Mvff(Box::default()),
        ..PlannerConfig::default()
    };
    change(&mut config.extensions);
    Planner::new(config).unwrap_or_else(|e| panic!("config refused: {e}"))
}

/// The vehicle at `position` flying north at 3 m/s.
fn north_at(position: [f64; 3]) -> VehicleInput {
    vehicle(position, [3.0, 0.0, 0.0], 0.0, 0.0)
}

#[test]
fn the_mission_ends_only_within_the_acceptance_radius() {
    /// A name, the vehicle positions flown in turn, the status after the last one, the misses
    /// and whether a re-approach is flown.
    type Case<'a> = (&'a str, &'a [[f64; 3]], MissionStatus, u32, bool);
    let cases: &[Case] = &[
        (
            "within the radius",
            &[[300.0, 0.0, 100.0], [595.0, 3.0, 100.0]],
            MissionStatus::Complete,
            0,
            false,
        ),
        (
            "past the plane 30 m off: a miss, flown again",
            &[[300.0, 0.0, 100.0], [601.0, 30.0, 100.0]],
            MissionStatus::Running,
            1,
            true,
        ),
        (
            // Past the outbound leg's end (150 m beyond the waypoint) the vehicle flies back.
            "the re-approach turns back after the outbound leg",
            &[[601.0, 30.0, 100.0], [760.0, 0.0, 100.0]],
            MissionStatus::Running,
            1,
            true,
        ),
        (
            "reached on the way back",
            &[
                [601.0, 30.0, 100.0],
                [760.0, 0.0, 100.0],
                [605.0, 2.0, 100.0],
            ],
            MissionStatus::Complete,
            0,
            false,
        ),
        (
            "three misses: given up",
            &[
                [601.0, 30.0, 100.0],
                [760.0, 0.0, 100.0],
                [590.0, 30.0, 100.0],
                [760.0, 0.0, 100.0],
                [590.0, 30.0, 100.0],
            ],
            MissionStatus::Missed,
            3,
            false,
        ),
    ];
    for (name, positions, status, misses, reapproach) in cases {
        let mut p = extended(&NORTH, |_| {});
        let mut last = None;
        for position in positions.iter() {
            // Heading north on the way out, south on the way back.
            let vx = if position[0] > 700.0 { 3.0 } else { -3.0 };
            let v = vehicle(*position, [vx, 0.0, 0.0], 0.0, 0.0);
            last = Some(p.step(&v, &[]));
        }
        let g = last.expect("a step");
        assert_eq!(g.status, *status, "{name}");
        assert_eq!(g.misses, *misses, "{name}: misses");
        assert_eq!(
            g.layers & layer_bits::REAPPROACH != 0,
            *reapproach,
            "{name}: re-approach bit"
        );
    }
    // The paper's rule, for comparison: the plane alone completes the mission.
    let mut paper = Planner::new(config_with(&NORTH)).expect("config");
    paper.step(&north_at([300.0, 0.0, 100.0]), &[]);
    let g = paper.step(&north_at([601.0, 30.0, 100.0]), &[]);
    assert_eq!(g.status, MissionStatus::Complete, "paper: plane crossed");
}

#[test]
fn the_reapproach_comes_back_along_the_leg() {
    let mut p = extended(&NORTH, |_| {});
    p.step(&north_at([300.0, 0.0, 100.0]), &[]);
    // Missed 30 m to starboard: the outbound leg runs on north, level at the vehicle's depth.
    let g = p.step(&north_at([601.0, 30.0, 100.0]), &[]);
    assert_angle("outbound", "heading", g.heading_cmd_rad, 0.0, 0.6);
    // Beyond its end the leg back heads south to the waypoint.
    let g = p.step(&north_at([760.0, 0.0, 100.0]), &[]);
    assert_angle(
        "inbound",
        "heading",
        g.heading_cmd_rad.abs(),
        std::f64::consts::PI,
        0.2,
    );
}

#[test]
fn line_of_sight_sets_the_track_part_of_the_command() {
    // The paper's track dives at 35.26 deg to the south-west... here a dive along north.
    let dive = [[0.0, 0.0, 100.0], [400.0, 0.0, 400.0]];
    let dive_pitch = -(300.0f64).atan2(400.0);
    /// A name, the waypoints, the vehicle's position, the heading and pitch expected.
    type Case<'a> = (&'a str, [[f64; 3]; 2], [f64; 3], f64, f64);
    let cases: &[Case] = &[
        ("on a level track", NORTH, [100.0, 0.0, 100.0], 0.0, 0.0),
        // 40 m to starboard with a 40 m look-ahead: back at 45 deg.
        (
            "40 m to starboard",
            NORTH,
            [100.0, 40.0, 100.0],
            -FRAC_PI_4,
            0.0,
        ),
        ("40 m to port", NORTH, [100.0, -40.0, 100.0], FRAC_PI_4, 0.0),
        // 40 m below: climb at 45 deg.
        ("40 m below", NORTH, [100.0, 0.0, 140.0], 0.0, FRAC_PI_4),
        // 10 m before the waypoint, 8 m to starboard: the aim point is the waypoint.
        (
            "close to the waypoint",
            NORTH,
            [590.0, 8.0, 100.0],
            -(8.0f64).atan2(10.0),
            0.0,
        ),
        (
            "on the diving track",
            dive,
            [80.0, 0.0, 160.0],
            0.0,
            dive_pitch,
        ),
    ];
    for (name, waypoints, position, heading, pitch) in cases {
        let mut p = extended(waypoints, |_| {});
        let v = vehicle(*position, [3.0, 0.0, 0.0], 0.0, 0.0);
        let g = p.step(&v, &[]);
        assert_angle(name, "heading", g.heading_cmd_rad, *heading, 1e-6);
        assert_close(name, "pitch", g.pitch_cmd_rad, *pitch, 1e-6);
        assert!(
            g.layers & layer_bits::TRACK_VERTICAL != 0,
            "{name}: layer bit"
        );
    }
    // 40 m above the diving track the line of sight asks 80 deg down; the pitch limit holds.
    let mut p = extended(&dive, |_| {});
    let g = p.step(&vehicle([80.0, 0.0, 20.0], [3.0, 0.0, 0.0], 0.0, 0.0), &[]);
    assert_close("above the dive", "pitch", g.pitch_cmd_rad, -FRAC_PI_4, 1e-9);
    assert!(g.pitch_limited);
}

/// The guard's decision for one obstacle seen from a vehicle flying north on [`NORTH`].
struct GuardCase {
    name: &'static str,
    vehicle: [f64; 3],
    obstacle: ObstacleInput,
    /// Whether the guard must replace the proposed direction.
    replaced: bool,
    /// The side the heading must turn to when replaced: +1 starboard, -1 port.
    turn: f64,
}

fn check_guard(case: &GuardCase) {
    let mut p = extended(&NORTH, |_| {});
    let g = p.step(&north_at(case.vehicle), &[case.obstacle]);
    let name = case.name;
    assert_eq!(
        g.layers & layer_bits::GUARD != 0,
        case.replaced,
        "{name}: guard"
    );
    if case.replaced {
        assert!(
            g.heading_cmd_rad * case.turn > 0.05,
            "{name}: heading {} deg",
            g.heading_cmd_rad.to_degrees()
        );
        // The flown direction clears the obstacle on a straight line: its closest point of
        // approach lies beyond the sphere, the vehicle circle and the margin.
        let u = v3(
            g.pitch_cmd_rad.cos() * g.heading_cmd_rad.cos(),
            g.pitch_cmd_rad.cos() * g.heading_cmd_rad.sin(),
            -g.pitch_cmd_rad.sin(),
        );
        let r = case.obstacle.position_m - v3(case.vehicle[0], case.vehicle[1], case.vehicle[2]);
        let w = case.obstacle.velocity_mps - u * 3.0;
        let t = (-r.dot(&w) / w.norm_squared()).max(0.0);
        let miss = (r + w * t).norm();
        let safe = case.obstacle.radius_m + 20.0 + GuardConfig::default().margin_m;
        // The guard allows for the time the turn takes, so the straight line from here is
        // a little clearer than the safe distance, never much less.
        assert!(miss > safe - 5.0, "{name}: miss {miss:.1} m for {safe} m");
    }
}

#[test]
fn the_guard_turns_away_from_conflicts_and_to_starboard_on_a_tie() {
    let at = |x: f64, y: f64, vx: f64, vy: f64| obstacle(1, [x, y, 100.0], [vx, vy, 0.0], 60.0);
    for case in [
        GuardCase {
            name: "static on the track: a tie, to starboard",
            vehicle: [100.0, 0.0, 100.0],
            obstacle: at(240.0, 0.0, 0.0, 0.0),
            replaced: true,
            turn: 1.0,
        },
        GuardCase {
            name: "head-on: to starboard",
            vehicle: [100.0, 0.0, 100.0],
            obstacle: at(340.0, 0.0, -2.0, 0.0),
            replaced: true,
            turn: 1.0,
        },
        GuardCase {
            name: "static a little to starboard: the short way, to port",
            vehicle: [100.0, 0.0, 100.0],
            obstacle: at(240.0, 25.0, 0.0, 0.0),
            replaced: true,
            turn: -1.0,
        },
        GuardCase {
            name: "passing well clear: nothing to do",
            vehicle: [100.0, 0.0, 100.0],
            obstacle: at(240.0, 140.0, 0.0, 0.0),
            replaced: false,
            turn: 0.0,
        },
        GuardCase {
            name: "astern and receding: nothing to do",
            vehicle: [300.0, 0.0, 100.0],
            obstacle: at(150.0, 0.0, 0.0, 0.0),
            replaced: false,
            turn: 0.0,
        },
        GuardCase {
            // 250 m out, beyond the 150 m onset: the force field does not see it yet.
            name: "fast head-on beyond the onset",
            vehicle: [100.0, 0.0, 100.0],
            obstacle: at(350.0, 0.0, -5.0, 0.0),
            replaced: true,
            turn: 1.0,
        },
    ] {
        check_guard(&case);
    }
}

#[test]
fn the_guard_watches_only_within_its_radius() {
    let far = obstacle(1, [350.0, 0.0, 100.0], [-5.0, 0.0, 0.0], 60.0);
    for (watch_radius_m, acts) in [(300.0, true), (150.0, false)] {
        let mut p = extended(&NORTH, |e| e.guard.watch_radius_m = watch_radius_m);
        let g = p.step(&north_at([100.0, 0.0, 100.0]), &[far]);
        assert_eq!(
            g.layers & layer_bits::GUARD != 0,
            acts,
            "watch radius {watch_radius_m} m"
        );
        assert_eq!(
            g.obstacle_count, 0,
            "the force field considers it only inside 150 m"
        );
    }
}

#[test]
fn the_guard_s_margin_grows_with_the_time_to_the_closest_approach() {
    // A static obstacle the vehicle would pass 95 m off, 5 m beyond the sphere, the circle and
    // the 10 m margin: 80 s ahead the forecast is worth 8 m less, and the guard acts; with no
    // growth it does not, and 5 s ahead it does not either.
    for (ahead_s, growth, acts) in [(80.0, 0.1, true), (80.0, 0.0, false), (5.0, 0.1, false)] {
        let beside = obstacle(1, [100.0 + 3.0 * ahead_s, 95.0, 100.0], [0.0; 3], 60.0);
        let mut p = extended(&NORTH, |e| e.guard.margin_growth_mps = growth);
        let g = p.step(&north_at([100.0, 0.0, 100.0]), &[beside]);
        assert_eq!(
            g.layers & layer_bits::GUARD != 0,
            acts,
            "{ahead_s} s ahead, {growth} m/s: heading {} deg",
            g.heading_cmd_rad.to_degrees()
        );
    }
}

#[test]
fn the_guard_passes_astern_of_a_faster_crossing_obstacle() {
    // Crossing from port at 3.5 m/s, faster than the vehicle, on a collision course 40 s out
    // (meeting at 220 m on the leg): ahead of
    // it (to starboard, with it) the vehicle is safe over the horizon but still has it close
    // at the horizon's end, an escort; astern of it (to port) the encounter is over. Without
    // the cost of an unresolved encounter the guard takes the nearer side, ahead.
    let crossing = obstacle(1, [220.0, -140.0, 100.0], [0.0, 3.5, 0.0], 60.0);
    for (unresolved_cost_deg, turn) in [
        (GuardConfig::default().unresolved_cost_deg, -1.0),
        (0.0, 1.0),
    ] {
        let mut p = extended(&NORTH, |e| {
            e.guard.unresolved_cost_deg = unresolved_cost_deg
        });
        let g = p.step(&north_at([100.0, 0.0, 100.0]), &[crossing]);
        assert!(
            g.layers & layer_bits::GUARD != 0,
            "cost {unresolved_cost_deg}: acts"
        );
        assert!(
            g.heading_cmd_rad * turn > 0.05,
            "cost {unresolved_cost_deg}: heading {} deg",
            g.heading_cmd_rad.to_degrees()
        );
    }
}

#[test]
fn the_guard_keeps_the_side_it_chose() {
    // A static obstacle on the track; once the guard has gone to starboard, the obstacle
    // appearing a little to port (the vehicle has moved right) keeps it to starboard, and so
    // does the same obstacle appearing a little to starboard (where, alone, the guard would
    // go to port).
    let on_track = obstacle(1, [240.0, 0.0, 100.0], [0.0; 3], 60.0);
    let mut p = extended(&NORTH, |_| {});
    let first = p.step(&north_at([100.0, 0.0, 100.0]), &[on_track]);
    assert!(first.heading_cmd_rad > 0.0, "first: starboard");
    let shifted = obstacle(1, [240.0, 8.0, 100.0], [0.0; 3], 60.0);
    let then = p.step(&north_at([100.5, 0.0, 100.0]), &[shifted]);
    assert!(
        then.heading_cmd_rad > 0.0,
        "committed: still starboard, {} deg",
        then.heading_cmd_rad.to_degrees()
    );
    let mut fresh = extended(&NORTH, |_| {});
    let alone = fresh.step(&north_at([100.5, 0.0, 100.0]), &[shifted]);
    assert!(alone.heading_cmd_rad < 0.0, "uncommitted: port");
}

#[test]
fn the_paper_profile_turns_every_layer_off() {
    let obstacle_ahead = obstacle(1, [240.0, 0.0, 100.0], [0.0; 3], 60.0);
    let paper = ExtensionsConfig::paper();
    assert!(paper.arrival().is_none() && paper.track().is_none() && paper.guard().is_none());
    let all = ExtensionsConfig::default();
    assert_eq!(all.profile, Profile::Extended);
    assert!(all.arrival().is_some() && all.track().is_some() && all.guard().is_some());
    // The paper's planner with the extensions off computes what it computed before them:
    // the same command as a configuration that never heard of them.
    let mut with = extended(&NORTH, |e| *e = ExtensionsConfig::paper());
    let mut without = Planner::new(PlannerConfig {
        waypoints_m: NORTH.to_vec(),
        algorithm: auv_planner::Algorithm::Mvff(Box::default()),
        ..paper_config()
    })
    .expect("config");
    for x in [100.0, 150.0, 200.0] {
        let v = north_at([x, 5.0, 102.0]);
        let a = with.step(&v, &[obstacle_ahead]);
        let b = without.step(&v, &[obstacle_ahead]);
        assert_eq!(a, b, "at x = {x}");
        assert_eq!(a.layers, 0);
    }
}

#[test]
fn extension_settings_are_read_and_checked() {
    let parse = |text: &str| toml::from_str::<ExtensionsConfig>(text);
    let paper = parse("profile = \"paper\"\n[guard]\nenabled = true\n").expect("parses");
    assert!(paper.guard().is_some() && paper.arrival().is_none() && paper.track().is_none());
    let off = parse("[track]\nenabled = false\n").expect("parses");
    assert!(off.track().is_none() && off.guard().is_some());
    assert!(parse("[guard]\nmargin = 3.0\n").is_err(), "unknown key");
    // (setting, key named in the error)
    for (text, key) in [
        ("[guard]\nhorizon_s = 0.0\n", "extensions.guard.horizon_s"),
        ("[guard]\nmargin_m = -1.0\n", "extensions.guard.margin_m"),
        (
            "[guard]\nheading_step_deg = 120.0\n",
            "extensions.guard.heading_step_deg",
        ),
        (
            "[track]\nvertical_lookahead_m = 0.0\n",
            "extensions.track.vertical_lookahead_m",
        ),
        (
            "[arrival]\nmax_approaches = 0\n",
            "extensions.arrival.max_approaches",
        ),
        (
            "[arrival]\nreapproach_max_slope_deg = 90.0\n",
            "extensions.arrival.reapproach_max_slope_deg",
        ),
    ] {
        let config = parse(text).expect("parses");
        let error = config.validate().expect_err(text).to_string();
        assert!(error.contains(key), "{text}: {error}");
        let planner = PlannerConfig {
            extensions: config,
            ..PlannerConfig::default()
        };
        assert!(
            Planner::new(planner).is_err(),
            "{text}: the planner refuses it too"
        );
    }
}

#[test]
fn the_guard_does_not_flip_between_manoeuvres_close_in() {
    // A crossing obstacle from port, 140 m off: the guard turns to port to pass astern of it.
    // A cycle later the obstacle is seen a little closer and slower (a young track's estimate
    // moves): passing ahead of it, to starboard, is now the cheaper direction by a little.
    // Without the switch cost the command flips 135 deg to starboard; with it, the guard holds
    // to port, within 45 deg of its previous command.
    let first = obstacle(1, [220.0, -100.0, 100.0], [0.0, 3.5, 0.0], 60.0);
    let then = obstacle(1, [200.0, -110.0, 100.0], [0.0, 2.5, 0.0], 60.0);
    for (switch_cost_deg, holds) in [(GuardConfig::default().switch_cost_deg, true), (0.0, false)] {
        let mut p = extended(&NORTH, |e| e.guard.switch_cost_deg = switch_cost_deg);
        let g1 = p.step(&north_at([100.0, 0.0, 100.0]), &[first]);
        let g2 = p.step(&north_at([100.3, 0.0, 100.0]), &[then]);
        assert!(
            g1.layers & g2.layers & layer_bits::GUARD != 0,
            "cost {switch_cost_deg}: the guard acts"
        );
        assert!(
            g1.heading_cmd_rad < -0.5,
            "cost {switch_cost_deg}: to port first"
        );
        let turn = (g2.heading_cmd_rad - g1.heading_cmd_rad).abs().to_degrees();
        assert_eq!(
            turn <= 45.0,
            holds,
            "cost {switch_cost_deg}: {} then {} deg",
            g1.heading_cmd_rad.to_degrees(),
            g2.heading_cmd_rad.to_degrees()
        );
    }
}

#[test]
fn the_guard_keeps_a_young_track_in_view() {
    // Crossing from port at 3.5 m/s, 180 m off at 60 deg to port, the edge of a 60 deg
    // sonar: the guard can run ahead of it (to starboard, the obstacle then astern and out of
    // view) or pass astern of it (to port, toward it, in view). With a firm track (0.1 m/s)
    // it runs ahead; with a young one (1.5 m/s, a few detections) it keeps it in view, unless
    // the view cost does not weigh the track's velocity.
    let weight = GuardConfig::default().view_velocity_std_weight;
    let b = (-60f64).to_radians();
    for (velocity_std_mps, w, turn) in [(0.1, weight, 1.0), (1.5, weight, -1.0), (1.5, 0.0, 1.0)] {
        let crossing = ObstacleInput {
            velocity_std_mps,
            ..obstacle(
                1,
                [100.0 + 180.0 * b.cos(), 180.0 * b.sin(), 100.0],
                [0.0, 3.5, 0.0],
                60.0,
            )
        };
        let mut p = extended(&NORTH, |e| {
            e.guard.view_half_angles_deg = Some([60.0, 20.0]);
            e.guard.view_velocity_std_weight = w;
        });
        let g = p.step(&north_at([100.0, 0.0, 100.0]), &[crossing]);
        let name = format!("velocity std {velocity_std_mps} m/s, weight {w}");
        assert!(g.layers & layer_bits::GUARD != 0, "{name}: acts");
        assert!(
            g.heading_cmd_rad * turn > 0.05,
            "{name}: heading {} deg",
            g.heading_cmd_rad.to_degrees()
        );
    }
}
