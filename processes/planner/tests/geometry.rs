//! Track and obstacle geometry: e_a, e_p, cross-track signs and rates, d_rel and its rate,
//! bearings in both planes, the coincident-centre fallback.

mod common;

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

use auv_planner::{wrap_angle, Leg, ObstacleGeometry, TrackGeometry};
use common::*;
use nalgebra::Vector3;

struct TrackCase {
    name: &'static str,
    leg: ([f64; 3], [f64; 3]),
    position: [f64; 3],
    velocity: [f64; 3],
    along_m: f64,
    right_m: f64,
    down_m: f64,
    right_rate_mps: f64,
    down_rate_mps: f64,
    error_rate_mps: f64,
    e_p: Vector3<f64>,
    e_a: Vector3<f64>,
}

fn check_track(case: &TrackCase) {
    let name = case.name;
    let leg = Leg::new(Vector3::from(case.leg.0), Vector3::from(case.leg.1))
        .unwrap_or_else(|| panic!("{name}: leg refused"));
    let g = TrackGeometry::compute(3, &leg, &vehicle(case.position, case.velocity, 0.0, 0.0));
    let error = case.right_m.hypot(case.down_m);
    assert_eq!(g.leg_index, 3, "{name}: leg index");
    assert_close(name, "along_track_m", g.along_track_m, case.along_m, 1e-9);
    assert_close(
        name,
        "cross_track_right_m",
        g.cross_track_right_m,
        case.right_m,
        1e-9,
    );
    assert_close(
        name,
        "cross_track_down_m",
        g.cross_track_down_m,
        case.down_m,
        1e-9,
    );
    assert_close(
        name,
        "cross_track_error_m",
        g.cross_track_error_m,
        error,
        1e-9,
    );
    assert_close(name, "|cross_track_m|", g.cross_track_m.norm(), error, 1e-9);
    assert_close(
        name,
        "cross_track_right_rate_mps",
        g.cross_track_right_rate_mps,
        case.right_rate_mps,
        1e-9,
    );
    assert_close(
        name,
        "cross_track_down_rate_mps",
        g.cross_track_down_rate_mps,
        case.down_rate_mps,
        1e-9,
    );
    assert_close(
        name,
        "cross_track_error_rate_mps",
        g.cross_track_error_rate_mps,
        case.error_rate_mps,
        1e-9,
    );
    assert_vec(name, "e_p", &g.e_p, &case.e_p, 1e-9);
    assert_vec(name, "e_a", &g.e_a, &case.e_a, 1e-9);
    // e_p is perpendicular to the track; the cross-track vector leads to the closest point.
    assert_close(name, "e_p . t", g.e_p.dot(&g.leg_direction), 0.0, 1e-12);
    let closest = Vector3::from(case.position) + g.cross_track_m;
    assert_vec(name, "closest point", &g.closest_point_m, &closest, 1e-9);
    let end = Vector3::from(case.leg.1);
    let distance = (end - Vector3::from(case.position)).norm();
    assert_close(
        name,
        "distance_to_target_m",
        g.distance_to_target_m,
        distance,
        1e-9,
    );
    // The path frame is right-handed and orthonormal.
    let (t, r, d) = (g.leg_direction, g.leg_right_unit, g.leg_down_unit);
    assert_vec(name, "t x n_right", &t.cross(&r), &d, 1e-12);
    assert_close(name, "|n_right|", r.norm(), 1.0, 1e-12);
    assert_close(name, "n_right . t", r.dot(&t), 0.0, 1e-12);
}

fn unit(x: f64, y: f64, z: f64) -> Vector3<f64> {
    v3(x, y, z).normalize()
}

#[test]
fn track_geometry() {
    const NORTH: ([f64; 3], [f64; 3]) = ([0.0, 0.0, 0.0], [100.0, 0.0, 0.0]);
    const PAPER: ([f64; 3], [f64; 3]) = ([100.0, -100.0, 100.0], [500.0, -500.0, 500.0]);
    let sqrt3 = 3f64.sqrt();
    let cases = [
        TrackCase {
            name: "right of a north leg, closing",
            leg: NORTH,
            position: [50.0, 10.0, 0.0],
            velocity: [3.0, -1.0, 0.0],
            along_m: 50.0,
            right_m: 10.0,
            down_m: 0.0,
            right_rate_mps: -1.0,
            down_rate_mps: 0.0,
            error_rate_mps: -1.0,
            e_p: v3(0.0, -1.0, 0.0),
            e_a: unit(50.0, -10.0, 0.0),
        },
        TrackCase {
            name: "left of and above a north leg, drifting away",
            leg: NORTH,
            position: [50.0, -10.0, -5.0],
            velocity: [3.0, -1.0, -1.0],
            along_m: 50.0,
            right_m: -10.0,
            down_m: -5.0,
            right_rate_mps: -1.0,
            down_rate_mps: -1.0,
            error_rate_mps: 15.0 / 125f64.sqrt(),
            e_p: unit(0.0, 10.0, 5.0),
            e_a: unit(50.0, 10.0, 5.0),
        },
        TrackCase {
            name: "on the track, moving along it",
            leg: NORTH,
            position: [30.0, 0.0, 0.0],
            velocity: [3.0, 0.0, 0.0],
            along_m: 30.0,
            right_m: 0.0,
            down_m: 0.0,
            right_rate_mps: 0.0,
            down_rate_mps: 0.0,
            error_rate_mps: 0.0,
            e_p: Vector3::zeros(),
            e_a: v3(1.0, 0.0, 0.0),
        },
        TrackCase {
            name: "on the track, leaving it sideways",
            leg: NORTH,
            position: [30.0, 0.0, 0.0],
            velocity: [0.0, 2.0, 0.0],
            along_m: 30.0,
            right_m: 0.0,
            down_m: 0.0,
            right_rate_mps: 2.0,
            down_rate_mps: 0.0,
            error_rate_mps: 2.0,
            e_p: Vector3::zeros(),
            e_a: v3(1.0, 0.0, 0.0),
        },
        TrackCase {
            name: "before the leg's start: foot on the extension",
            leg: NORTH,
            position: [-20.0, 5.0, 0.0],
            velocity: [0.0, 0.0, 0.0],
            along_m: -20.0,
            right_m: 5.0,
            down_m: 0.0,
            right_rate_mps: 0.0,
            down_rate_mps: 0.0,
            error_rate_mps: 0.0,
            e_p: v3(0.0, -1.0, 0.0),
            e_a: unit(120.0, -5.0, 0.0),
        },
        TrackCase {
            name: "past the leg's end, below it",
            leg: NORTH,
            position: [120.0, 0.0, 3.0],
            velocity: [0.0, 0.0, 1.0],
            along_m: 120.0,
            right_m: 0.0,
            down_m: 3.0,
            right_rate_mps: 0.0,
            down_rate_mps: 1.0,
            error_rate_mps: 1.0,
            e_p: v3(0.0, 0.0, -1.0),
            e_a: unit(-20.0, 0.0, -3.0),
        },
        TrackCase {
            name: "paper start (Fig. 16) on the paper leg: left of and above the track",
            leg: PAPER,
            position: [120.0, -150.0, 120.0],
            velocity: [0.0, 0.0, 0.0],
            along_m: 90.0 / sqrt3,
            right_m: -30.0 / 2f64.sqrt(),
            down_m: -30.0 / 6f64.sqrt(),
            right_rate_mps: 0.0,
            down_rate_mps: 0.0,
            error_rate_mps: 0.0,
            e_p: unit(10.0, 20.0, 10.0),
            e_a: unit(380.0, -350.0, 380.0),
        },
        TrackCase {
            name: "vertical leg: n_right is east",
            leg: ([0.0, 0.0, 0.0], [0.0, 0.0, 100.0]),
            position: [0.0, 5.0, 50.0],
            velocity: [0.0, -1.0, 1.0],
            along_m: 50.0,
            right_m: 5.0,
            down_m: 0.0,
            right_rate_mps: -1.0,
            down_rate_mps: 0.0,
            error_rate_mps: -1.0,
            e_p: v3(0.0, -1.0, 0.0),
            e_a: unit(0.0, -5.0, 50.0),
        },
        TrackCase {
            name: "sitting on the target waypoint: e_a along the leg",
            leg: NORTH,
            position: [100.0, 0.0, 0.0],
            velocity: [0.0, 0.0, 0.0],
            along_m: 100.0,
            right_m: 0.0,
            down_m: 0.0,
            right_rate_mps: 0.0,
            down_rate_mps: 0.0,
            error_rate_mps: 0.0,
            e_p: Vector3::zeros(),
            e_a: v3(1.0, 0.0, 0.0),
        },
    ];
    for case in &cases {
        check_track(case);
    }
}

#[test]
fn legs_refuse_degenerate_input() {
    let cases: [(&str, [f64; 3], [f64; 3]); 3] = [
        ("coincident", [1.0, 2.0, 3.0], [1.0, 2.0, 3.0]),
        ("NaN", [f64::NAN, 0.0, 0.0], [1.0, 0.0, 0.0]),
        ("infinite", [0.0, 0.0, 0.0], [f64::INFINITY, 0.0, 0.0]),
    ];
    for (name, a, b) in cases {
        assert!(
            Leg::new(Vector3::from(a), Vector3::from(b)).is_none(),
            "{name}: leg accepted"
        );
    }
}

struct ObstacleCase {
    name: &'static str,
    /// Vehicle position, velocity, yaw, pitch.
    vehicle: ([f64; 3], [f64; 3], f64, f64),
    /// Obstacle position, velocity.
    obstacle: ([f64; 3], [f64; 3]),
    d_rel_m: f64,
    d_rel_rate_mps: f64,
    e_r: Vector3<f64>,
    fallback: bool,
    theta_h: f64,
    theta_v: f64,
    phi_h: f64,
    phi_v: f64,
    own_h: f64,
    own_v: f64,
}

const RADIUS_M: f64 = 60.0;
const VEHICLE_RADIUS_M: f64 = 20.0;

fn check_obstacle(case: &ObstacleCase) {
    let name = case.name;
    let (p, v, yaw, pitch) = case.vehicle;
    let veh = vehicle(p, v, yaw, pitch);
    // A north leg through the vehicle: n_right is east.
    let leg = Leg::new(Vector3::from(p), Vector3::from(p) + v3(100.0, 0.0, 0.0))
        .unwrap_or_else(|| panic!("{name}: leg refused"));
    let track = TrackGeometry::compute(0, &leg, &veh);
    let obs = obstacle(7, case.obstacle.0, case.obstacle.1, RADIUS_M);
    let g = ObstacleGeometry::compute(&veh, &obs, &track, VEHICLE_RADIUS_M);
    assert_eq!(g.id, 7, "{name}: id");
    assert_close(name, "d_rel_m", g.d_rel_m, case.d_rel_m, 1e-9);
    assert_close(
        name,
        "d_rel_rate_mps",
        g.d_rel_rate_mps,
        case.d_rel_rate_mps,
        1e-9,
    );
    assert_close(
        name,
        "clearance_m",
        g.clearance_m,
        case.d_rel_m - RADIUS_M - VEHICLE_RADIUS_M,
        1e-9,
    );
    assert_vec(name, "e_r", &g.e_r, &case.e_r, 1e-9);
    assert_eq!(g.e_r_fallback, case.fallback, "{name}: fallback");
    assert_angle(
        name,
        "theta_h",
        g.theta_obs_horizontal_rad,
        case.theta_h,
        1e-9,
    );
    assert_angle(
        name,
        "theta_v",
        g.theta_obs_vertical_rad,
        case.theta_v,
        1e-9,
    );
    assert_angle(name, "phi_h", g.phi_obs_horizontal_rad, case.phi_h, 1e-9);
    assert_angle(name, "phi_v", g.phi_obs_vertical_rad, case.phi_v, 1e-9);
    assert_angle(name, "own_h", g.own_course_horizontal_rad, case.own_h, 1e-9);
    assert_angle(name, "own_v", g.own_course_vertical_rad, case.own_v, 1e-9);
    for angle in [
        g.theta_obs_horizontal_rad,
        g.theta_obs_vertical_rad,
        g.phi_obs_horizontal_rad,
        g.phi_obs_vertical_rad,
    ] {
        assert!(
            angle > -PI && angle <= PI,
            "{name}: angle {angle} not in (-pi, pi]"
        );
    }
}

#[test]
fn obstacle_geometry() {
    const ORIGIN: [f64; 3] = [0.0, 0.0, 0.0];
    const NORTH_3: [f64; 3] = [3.0, 0.0, 0.0];
    const STILL: [f64; 3] = [0.0, 0.0, 0.0];
    let cases = [
        ObstacleCase {
            name: "static, dead ahead: closing, relative motion straight back",
            vehicle: (ORIGIN, NORTH_3, 0.0, 0.0),
            obstacle: ([100.0, 0.0, 0.0], STILL),
            d_rel_m: 100.0,
            d_rel_rate_mps: -3.0,
            e_r: v3(-1.0, 0.0, 0.0),
            fallback: false,
            theta_h: 0.0,
            theta_v: 0.0,
            phi_h: PI,
            phi_v: PI,
            own_h: 0.0,
            own_v: 0.0,
        },
        ObstacleCase {
            name: "starboard beam, crossing toward the vehicle",
            vehicle: (ORIGIN, NORTH_3, 0.0, 0.0),
            obstacle: ([0.0, 50.0, 0.0], [0.0, -1.0, 0.0]),
            d_rel_m: 50.0,
            d_rel_rate_mps: -1.0,
            e_r: v3(0.0, -1.0, 0.0),
            fallback: false,
            theta_h: FRAC_PI_2,
            theta_v: 0.0,
            phi_h: (-1.0f64).atan2(-3.0),
            phi_v: PI,
            own_h: -FRAC_PI_2,
            own_v: 0.0,
        },
        ObstacleCase {
            name: "astern, running away: opening",
            vehicle: (ORIGIN, NORTH_3, 0.0, 0.0),
            obstacle: ([-100.0, 0.0, 0.0], [-5.0, 0.0, 0.0]),
            d_rel_m: 100.0,
            d_rel_rate_mps: 8.0,
            e_r: v3(1.0, 0.0, 0.0),
            fallback: false,
            theta_h: PI,
            theta_v: PI,
            phi_h: PI,
            phi_v: PI,
            own_h: PI,
            own_v: PI,
        },
        ObstacleCase {
            name: "ahead and above, level vehicle",
            vehicle: (ORIGIN, NORTH_3, 0.0, 0.0),
            obstacle: ([100.0, 0.0, -100.0], STILL),
            d_rel_m: 100.0 * 2f64.sqrt(),
            d_rel_rate_mps: -300.0 / (100.0 * 2f64.sqrt()),
            e_r: unit(-1.0, 0.0, 1.0),
            fallback: false,
            theta_h: 0.0,
            theta_v: FRAC_PI_4,
            phi_h: PI,
            phi_v: PI,
            own_h: 0.0,
            own_v: 0.0,
        },
        ObstacleCase {
            name: "ahead and above, vehicle pitched up 45 deg: on the nose",
            vehicle: (ORIGIN, [0.0, 0.0, 0.0], 0.0, FRAC_PI_4),
            obstacle: ([100.0, 0.0, -100.0], STILL),
            d_rel_m: 100.0 * 2f64.sqrt(),
            d_rel_rate_mps: 0.0,
            e_r: unit(-1.0, 0.0, 1.0),
            fallback: false,
            theta_h: 0.0,
            theta_v: 0.0,
            phi_h: 0.0,
            phi_v: 0.0,
            own_h: 0.0,
            own_v: 0.0,
        },
        ObstacleCase {
            name: "vehicle heading east, obstacle to the north: port beam",
            vehicle: (ORIGIN, [0.0, 3.0, 0.0], FRAC_PI_2, 0.0),
            obstacle: ([100.0, 0.0, 0.0], STILL),
            d_rel_m: 100.0,
            d_rel_rate_mps: 0.0,
            e_r: v3(-1.0, 0.0, 0.0),
            fallback: false,
            theta_h: -FRAC_PI_2,
            theta_v: 0.0,
            phi_h: PI,
            phi_v: PI,
            own_h: 0.0,
            own_v: 0.0,
        },
        ObstacleCase {
            name: "below, climbing toward the vehicle",
            vehicle: (ORIGIN, STILL, 0.0, 0.0),
            obstacle: ([0.0, 0.0, 50.0], [0.0, 0.0, -2.0]),
            d_rel_m: 50.0,
            d_rel_rate_mps: -2.0,
            e_r: v3(0.0, 0.0, -1.0),
            fallback: false,
            theta_h: 0.0,
            theta_v: -FRAC_PI_2,
            phi_h: 0.0,
            phi_v: FRAC_PI_2,
            own_h: 0.0,
            own_v: FRAC_PI_2,
        },
        ObstacleCase {
            name: "centres coincide: escape to starboard of the leg, distance grows",
            vehicle: (ORIGIN, NORTH_3, 0.0, 0.0),
            obstacle: (ORIGIN, STILL),
            d_rel_m: 0.0,
            d_rel_rate_mps: 3.0,
            e_r: v3(0.0, 1.0, 0.0),
            fallback: true,
            theta_h: 0.0,
            theta_v: 0.0,
            phi_h: PI,
            phi_v: PI,
            own_h: 0.0,
            own_v: 0.0,
        },
    ];
    for case in &cases {
        check_obstacle(case);
    }
}

#[test]
fn angles_wrap_into_half_open_interval() {
    let cases = [
        (0.0, 0.0),
        (PI, PI),
        (-PI, PI),
        (3.0 * PI, PI),
        (FRAC_PI_2 + 2.0 * PI, FRAC_PI_2),
        (-FRAC_PI_2 - 4.0 * PI, -FRAC_PI_2),
    ];
    for (input, want) in cases {
        let got = wrap_angle(input);
        assert!(got > -PI && got <= PI, "wrap({input}) = {got}");
        assert_close("wrap", "angle", got, want, 1e-9);
    }
}
