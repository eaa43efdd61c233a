//! The fuzzy MVFF: what alpha, beta and gamma do in characteristic situations (through the
//! planner, as the launch file configures it), the direction of the forces, and the
//! validation and reading of its configuration.

mod common;

use std::f64::consts::{FRAC_1_SQRT_2, FRAC_PI_2, PI};

use auv_planner::fuzzy::{FuzzyError, Shape, TermConfig};
use auv_planner::{
    Algorithm, Guidance, Guide, Mvff, MvffConfig, ObstacleInput, Plane, Planner, PlannerConfig,
    PlannerConfigError, VehicleInput,
};
use common::*;

/// A level leg due north at 100 m depth.
const LEVEL_NORTH: [[f64; 3]; 2] = [[0.0, 0.0, 100.0], [2000.0, 0.0, 100.0]];
/// The paper's speed, m/s.
const SPEED_MPS: f64 = 3.0;
/// The paper's obstacle radius, m.
const OBSTACLE_RADIUS_M: f64 = 60.0;

fn mvff_config() -> PlannerConfig {
    PlannerConfig {
        waypoints_m: LEVEL_NORTH.to_vec(),
        algorithm: Algorithm::Mvff(Box::default()),
        ..paper_config()
    }
}

fn step(vehicle: &VehicleInput, obstacles: &[ObstacleInput]) -> Guidance {
    let mut planner = Planner::new(mvff_config()).unwrap_or_else(|e| panic!("refused: {e}"));
    planner.step(vehicle, obstacles)
}

/// The default plane scalings (gains are the outputs' ceilings).
fn scaling() -> (auv_planner::PlaneScaling, auv_planner::PlaneScaling) {
    let c = MvffConfig::default();
    (c.horizontal, c.vertical)
}

/// A bound on a magnitude, as a fraction of the plane's gain.
#[derive(Debug, Clone, Copy)]
enum Bound {
    /// Within `tol` of `fraction * gain`.
    Near(f64),
    /// At least `fraction * gain`.
    AtLeast(f64),
    /// At most `fraction * gain`.
    AtMost(f64),
}

fn check_bound(name: &str, what: &str, value: f64, gain: f64, bound: Bound) {
    const TOL: f64 = 1e-9;
    let ok = match bound {
        Bound::Near(f) => (value - f * gain).abs() <= TOL,
        Bound::AtLeast(f) => value >= f * gain - TOL,
        Bound::AtMost(f) => value <= f * gain + TOL,
    };
    assert!(ok, "{name}: {what} = {value} (gain {gain}), want {bound:?}");
}

struct TrackCase {
    name: &'static str,
    vehicle: VehicleInput,
    alpha: Bound,
    beta: Bound,
}

fn check_track(case: &TrackCase) {
    let (h, _) = scaling();
    let g = step(&case.vehicle, &[]);
    check_bound(
        case.name,
        "alpha_h",
        g.alpha.horizontal,
        h.alpha_gain,
        case.alpha,
    );
    check_bound(
        case.name,
        "beta_h",
        g.beta.horizontal,
        h.beta_gain,
        case.beta,
    );
    // d_alpha is the 3D distance: alpha is the same in both planes with equal scalings.
    assert_close(
        case.name,
        "alpha_v",
        g.alpha.vertical,
        g.alpha.horizontal,
        1e-12,
    );
    assert!(
        g.forces.resultant.iter().all(|c| c.is_finite()),
        "{}",
        case.name
    );
}

#[test]
fn alpha_and_beta_from_the_track() {
    let (h, _) = scaling();
    let far = 3.0 * h.d_alpha_m.max(h.e_beta_m);
    let cases = [
        TrackCase {
            name: "on the track, along it: alpha B, beta Z",
            vehicle: vehicle([100.0, 0.0, 100.0], [SPEED_MPS, 0.0, 0.0], 0.0, 0.0),
            alpha: Bound::Near(1.0),
            beta: Bound::Near(0.0),
        },
        TrackCase {
            name: "far off the track, along it: alpha small, beta S",
            vehicle: vehicle([100.0, far, 100.0], [SPEED_MPS, 0.0, 0.0], 0.0, 0.0),
            alpha: Bound::Near(1.0 / 3.0),
            beta: Bound::Near(0.5),
        },
        TrackCase {
            name: "far off the track, moving away: alpha small, beta B",
            vehicle: vehicle([100.0, far, 100.0], [0.0, SPEED_MPS, 0.0], FRAC_PI_2, 0.0),
            alpha: Bound::Near(1.0 / 3.0),
            beta: Bound::Near(1.0),
        },
        TrackCase {
            name: "far off the track, closing on it fast: beta Z (returning already)",
            vehicle: vehicle([100.0, far, 100.0], [0.0, -SPEED_MPS, 0.0], -FRAC_PI_2, 0.0),
            alpha: Bound::AtMost(1.0 / 3.0),
            beta: Bound::Near(0.0),
        },
        TrackCase {
            name: "on the track, crossing it: beta S",
            vehicle: vehicle([100.0, 0.0, 100.0], [0.0, SPEED_MPS, 0.0], FRAC_PI_2, 0.0),
            alpha: Bound::Near(1.0),
            beta: Bound::AtLeast(0.5),
        },
        TrackCase {
            name: "a little off the track: alpha between, beta small",
            vehicle: vehicle(
                [100.0, 0.25 * h.e_beta_m, 100.0],
                [SPEED_MPS, 0.0, 0.0],
                0.0,
                0.0,
            ),
            alpha: Bound::AtLeast(1.0 / 3.0),
            beta: Bound::AtMost(0.25),
        },
    ];
    for case in &cases {
        check_track(case);
    }
}

struct ObstacleCase {
    name: &'static str,
    vehicle: VehicleInput,
    obstacle: ObstacleInput,
    gamma_h: Bound,
    gamma_v: Bound,
}

fn check_obstacle(case: &ObstacleCase) {
    let (h, v) = scaling();
    let g = step(&case.vehicle, &[case.obstacle]);
    assert_eq!(g.obstacle_count, 1, "{}: not considered", case.name);
    let term = g.active_obstacles()[0];
    check_bound(
        case.name,
        "gamma_h",
        term.gamma.horizontal,
        h.gamma_gain,
        case.gamma_h,
    );
    check_bound(
        case.name,
        "gamma_v",
        term.gamma.vertical,
        v.gamma_gain,
        case.gamma_v,
    );
    // F_r = gamma e_r, away from the obstacle.
    let toward = case.obstacle.position_m - case.vehicle.position_m;
    assert!(
        term.force.dot(&toward) <= 0.0,
        "{}: F_r {:?} points at the obstacle",
        case.name,
        term.force
    );
}

#[test]
fn gamma_from_the_obstacle() {
    let (h, _) = scaling();
    let cruising = vehicle([100.0, 0.0, 100.0], [SPEED_MPS, 0.0, 0.0], 0.0, 0.0);
    // Centre distance for a given clearance (centre minus both radii).
    let at = |clearance: f64| OBSTACLE_RADIUS_M + 20.0 + clearance;
    let near = at(0.0);
    let far = at(h.d_rel_m);
    let cases = [
        ObstacleCase {
            name: "dead ahead, static, touching: VB",
            vehicle: cruising,
            obstacle: obstacle(1, [100.0 + near, 0.0, 100.0], [0.0; 3], OBSTACLE_RADIUS_M),
            gamma_h: Bound::AtLeast(0.9),
            gamma_v: Bound::AtLeast(0.9),
        },
        ObstacleCase {
            name: "dead ahead, coming at the vehicle, far: at least M",
            vehicle: cruising,
            obstacle: obstacle(
                1,
                [100.0 + far, 0.0, 100.0],
                [-SPEED_MPS, 0.0, 0.0],
                OBSTACLE_RADIUS_M,
            ),
            gamma_h: Bound::AtLeast(0.5),
            gamma_v: Bound::AtLeast(0.5),
        },
        ObstacleCase {
            name: "astern, far, receding: Z",
            vehicle: cruising,
            obstacle: obstacle(1, [100.0 - far, 0.0, 100.0], [0.0; 3], OBSTACLE_RADIUS_M),
            gamma_h: Bound::Near(0.0),
            gamma_v: Bound::Near(0.0),
        },
        ObstacleCase {
            name: "abeam to starboard, far, static: Z",
            vehicle: cruising,
            obstacle: obstacle(1, [100.0, far, 100.0], [0.0; 3], OBSTACLE_RADIUS_M),
            gamma_h: Bound::AtMost(0.3),
            gamma_v: Bound::AtMost(1.0),
        },
        ObstacleCase {
            name: "abeam to starboard, touching, crossing toward the vehicle: VB",
            vehicle: cruising,
            obstacle: obstacle(
                1,
                [100.0, near, 100.0],
                [SPEED_MPS, -3.0, 0.0],
                OBSTACLE_RADIUS_M,
            ),
            gamma_h: Bound::AtLeast(0.9),
            gamma_v: Bound::AtMost(1.0),
        },
        ObstacleCase {
            name: "ahead on the port bow, touching, crossing to starboard (toward our path): VB",
            vehicle: cruising,
            obstacle: obstacle(
                1,
                [100.0 + near * FRAC_1_SQRT_2, -near * FRAC_1_SQRT_2, 100.0],
                [SPEED_MPS, 3.0, 0.0],
                OBSTACLE_RADIUS_M,
            ),
            gamma_h: Bound::AtLeast(0.9),
            gamma_v: Bound::AtMost(1.0),
        },
        ObstacleCase {
            name: "ahead on the port bow, touching, moving away to port: S",
            vehicle: cruising,
            obstacle: obstacle(
                1,
                [100.0 + near * FRAC_1_SQRT_2, -near * FRAC_1_SQRT_2, 100.0],
                [SPEED_MPS, -3.0, 0.0],
                OBSTACLE_RADIUS_M,
            ),
            gamma_h: Bound::AtMost(0.3),
            gamma_v: Bound::AtMost(1.0),
        },
        ObstacleCase {
            name: "straight ahead and above, touching, static: vertical VB",
            vehicle: cruising,
            obstacle: obstacle(
                1,
                [100.0 + near * 0.9, 0.0, 100.0 - near * 0.2],
                [0.0; 3],
                OBSTACLE_RADIUS_M,
            ),
            gamma_h: Bound::AtLeast(0.75),
            gamma_v: Bound::AtLeast(0.75),
        },
    ];
    for case in &cases {
        check_obstacle(case);
    }
}

#[test]
fn gamma_grows_as_the_obstacle_closes_in() {
    let m = Mvff::new(&MvffConfig::default()).unwrap_or_else(|e| panic!("{e}"));
    let (h, _) = scaling();
    // Dead ahead, static, the vehicle closing at its speed: gamma never falls as the clearance
    // shrinks, and is larger for a faster closing.
    let mut last = 0.0;
    for i in (0..=20).rev() {
        let clearance = h.d_rel_m * f64::from(i) / 20.0;
        let g = m.gamma(Plane::Horizontal, clearance, -SPEED_MPS, 0.0, PI);
        assert!(g >= last - 1e-12, "clearance {clearance}: {g} < {last}");
        last = g;
    }
    let slow = m.gamma(Plane::Horizontal, h.d_rel_m / 2.0, -0.5, 0.0, PI);
    let fast = m.gamma(Plane::Horizontal, h.d_rel_m / 2.0, -SPEED_MPS, 0.0, PI);
    assert!(fast > slow, "closing faster: {fast} <= {slow}");
    // Receding at the same distance: weaker.
    let away = m.gamma(Plane::Horizontal, h.d_rel_m / 2.0, SPEED_MPS, 0.0, PI);
    assert!(away < fast, "receding {away} >= closing {fast}");
}

#[test]
fn the_planner_reports_mvff_and_its_magnitudes() {
    let mut planner = Planner::new(mvff_config()).unwrap_or_else(|e| panic!("{e}"));
    assert!(matches!(planner.algorithm(), Guide::Mvff(_)));
    let v = vehicle([100.0, 0.0, 100.0], [SPEED_MPS, 0.0, 0.0], 0.0, 0.0);
    let o = obstacle(7, [200.0, 5.0, 100.0], [0.0; 3], OBSTACLE_RADIUS_M);
    let g = planner.step(&v, &[o]);
    let term = g.active_obstacles()[0];
    assert_eq!(term.geometry.id, 7);
    // The assembly applies the magnitudes per plane.
    assert_vec(
        "F_r",
        "per plane",
        &term.force,
        &term.gamma.apply(&term.geometry.e_r),
        1e-12,
    );
    assert_vec(
        "F_a",
        "per plane",
        &g.forces.attract,
        &g.alpha.apply(&g.track.e_a),
        1e-12,
    );
    // The obstacle ahead, slightly to starboard: the command turns to port.
    assert!(g.heading_cmd_rad < 0.0, "heading {}", g.heading_cmd_rad);
}

// ---------------------------------------------------------------------------------------------
// Configuration.

type Mutate = fn(&mut MvffConfig);
type Expect = fn(&PlannerConfigError) -> bool;

struct ValidationCase {
    name: &'static str,
    mutate: Mutate,
    /// None: valid.
    expect: Option<Expect>,
    /// Text the message must contain (the key).
    key: &'static str,
}

fn check_validation(case: &ValidationCase) {
    let mut mvff = MvffConfig::default();
    (case.mutate)(&mut mvff);
    let config = PlannerConfig {
        algorithm: Algorithm::Mvff(Box::new(mvff)),
        ..paper_config()
    };
    let result = config.validate();
    assert_eq!(
        Planner::new(config).is_ok(),
        result.is_ok(),
        "{}: Planner::new disagrees with validate",
        case.name
    );
    match (&result, case.expect) {
        (Ok(()), None) => {}
        (Err(e), Some(expect)) => {
            assert!(expect(e), "{}: unexpected error {e:?}", case.name);
            assert!(
                e.to_string().contains(case.key),
                "{}: {e} does not name {}",
                case.name,
                case.key
            );
        }
        _ => panic!("{}: got {result:?}", case.name),
    }
}

fn fuzzy(e: &PlannerConfigError, f: fn(&FuzzyError) -> bool) -> bool {
    matches!(e, PlannerConfigError::Fuzzy(inner) if f(inner))
}

#[test]
fn mvff_config_validation() {
    let cases = [
        ValidationCase {
            name: "the default is valid",
            mutate: |_| {},
            expect: None,
            key: "",
        },
        ValidationCase {
            name: "zero distance scale",
            mutate: |c| c.horizontal.d_alpha_m = 0.0,
            expect: Some(|e| matches!(e, PlannerConfigError::InvalidSetting { .. })),
            key: "algorithm.horizontal.d_alpha_m",
        },
        ValidationCase {
            name: "NaN vertical gain",
            mutate: |c| c.vertical.gamma_gain = f64::NAN,
            expect: Some(|e| matches!(e, PlannerConfigError::InvalidSetting { .. })),
            key: "algorithm.vertical.gamma_gain",
        },
        ValidationCase {
            name: "negative range-rate scale",
            mutate: |c| c.vertical.dd_rel_mps = -3.0,
            expect: Some(|e| matches!(e, PlannerConfigError::InvalidSetting { .. })),
            key: "algorithm.vertical.dd_rel_mps",
        },
        ValidationCase {
            name: "a term renamed: the rules' name is missing",
            mutate: |c| c.terms.d_alpha[0].name = "Zero".to_string(),
            expect: Some(|e| {
                fuzzy(
                    e,
                    |f| matches!(f, FuzzyError::MissingTerm { name, .. } if name == "Z"),
                )
            }),
            key: "algorithm.terms.d_alpha",
        },
        ValidationCase {
            name: "an extra term no rule uses",
            mutate: |c| {
                c.terms
                    .gamma
                    .push(TermConfig::new("XB", Shape::Triangle, &[1.0, 1.25, 1.5]))
            },
            expect: Some(|e| {
                fuzzy(
                    e,
                    |f| matches!(f, FuzzyError::UnusedTerm { name, .. } if name == "XB"),
                )
            }),
            key: "algorithm.terms.gamma",
        },
        ValidationCase {
            name: "unordered breakpoints",
            mutate: |c| c.terms.theta_obs[2].points = vec![0.0, -0.25, 0.5],
            expect: Some(|e| fuzzy(e, |f| matches!(f, FuzzyError::UnorderedPoints { .. }))),
            key: "algorithm.terms.theta_obs[2].points",
        },
        ValidationCase {
            name: "a term removed leaves a gap",
            mutate: |c| c.terms.theta_obs.retain(|t| t.name != "F"),
            expect: Some(|e| fuzzy(e, |f| matches!(f, FuzzyError::Uncovered { .. }))),
            key: "algorithm.terms.theta_obs",
        },
        ValidationCase {
            name: "an infinite point",
            mutate: |c| c.terms.dd_rel[1].points[0] = f64::INFINITY,
            expect: Some(|e| fuzzy(e, |f| matches!(f, FuzzyError::NonFinitePoint { .. }))),
            key: "algorithm.terms.dd_rel[1].points[0]",
        },
        ValidationCase {
            name: "a shoulder in an output set",
            mutate: |c| c.terms.beta[2] = TermConfig::new("B", Shape::RightShoulder, &[0.5, 1.0]),
            expect: Some(|e| fuzzy(e, |f| matches!(f, FuzzyError::UnboundedOutput { .. }))),
            key: "algorithm.terms.beta[2]",
        },
        ValidationCase {
            name: "wrong number of points",
            mutate: |c| c.terms.e_beta[1].points.push(2.0),
            expect: Some(|e| fuzzy(e, |f| matches!(f, FuzzyError::WrongPointCount { .. }))),
            key: "algorithm.terms.e_beta[1].points",
        },
        ValidationCase {
            name: "a trapezoid instead of a triangle is fine",
            mutate: |c| {
                c.terms.v_alpha[1] = TermConfig::new("M", Shape::Trapezoid, &[0.0, 0.4, 0.6, 1.0])
            },
            expect: None,
            key: "",
        },
    ];
    for case in &cases {
        check_validation(case);
    }
}

const PLANNER_HEAD: &str = r#"
waypoints_m = [[100.0, -100.0, 100.0], [500.0, -500.0, 500.0]]
acceptance_radius_m = 10.0
vehicle_radius_m = 20.0
avoidance_radius_m = 150.0
max_pitch_cmd_deg = 45.0
"#;

struct TomlCase {
    name: &'static str,
    algorithm: String,
    /// The MVFF configuration it must give, or None when it must be refused.
    want: Option<fn() -> MvffConfig>,
}

fn check_toml(case: &TomlCase) {
    let text = format!("{PLANNER_HEAD}{}", case.algorithm);
    let parsed: Result<PlannerConfig, toml::de::Error> = toml::from_str(&text);
    match (parsed, case.want) {
        (Ok(config), Some(want)) => {
            assert_eq!(
                config.algorithm,
                Algorithm::Mvff(Box::new(want())),
                "{}",
                case.name
            );
            config
                .validate()
                .unwrap_or_else(|e| panic!("{}: invalid: {e}", case.name));
        }
        (Err(_), None) => {}
        (Ok(config), None) => panic!("{}: accepted {:?}", case.name, config.algorithm),
        (Err(e), Some(_)) => panic!("{}: refused: {e}", case.name),
    }
}

#[test]
fn mvff_config_from_toml() {
    let full = || {
        let mut c = MvffConfig::default();
        c.horizontal.gamma_gain = 3.5;
        c.vertical.e_beta_m = 44.0;
        c.terms.d_rel = vec![
            TermConfig::new("Near", Shape::LeftShoulder, &[0.1, 0.9]),
            TermConfig::new("Far", Shape::RightShoulder, &[0.1, 0.9]),
        ];
        c
    };
    let plane = |name: &str, s: &auv_planner::PlaneScaling| {
        format!(
            "[algorithm.{name}]\nd_alpha_m = {}\nv_alpha_mps = {}\ne_beta_m = {}\nde_beta_mps = {}\n\
             d_rel_m = {}\ndd_rel_mps = {}\nalpha_gain = {}\nbeta_gain = {}\ngamma_gain = {}\n",
            s.d_alpha_m,
            s.v_alpha_mps,
            s.e_beta_m,
            s.de_beta_mps,
            s.d_rel_m,
            s.dd_rel_mps,
            s.alpha_gain,
            s.beta_gain,
            s.gamma_gain
        )
    };
    let f = full();
    let full_text = format!(
        "[algorithm]\nkind = \"mvff\"\n{}{}[algorithm.terms]\nd_rel = [\n  {{ name = \"Near\", shape = \"left_shoulder\", points = [0.1, 0.9] }},\n  {{ name = \"Far\", shape = \"right_shoulder\", points = [0.1, 0.9] }},\n]\n",
        plane("horizontal", &f.horizontal),
        plane("vertical", &f.vertical)
    );
    let round_trip = toml::to_string(&PlannerConfig {
        algorithm: Algorithm::Mvff(Box::new(full())),
        ..paper_config()
    })
    .unwrap_or_else(|e| panic!("does not serialize: {e}"));
    let round_trip_algorithm = round_trip[round_trip
        .find("[algorithm]")
        .unwrap_or_else(|| panic!("no [algorithm] in {round_trip}"))..]
        .to_string();
    let cases = [
        TomlCase {
            name: "inline, every table at its default",
            algorithm: "algorithm = { kind = \"mvff\" }\n".to_string(),
            want: Some(MvffConfig::default),
        },
        TomlCase {
            name: "full tables",
            algorithm: full_text.clone(),
            want: Some(full),
        },
        TomlCase {
            name: "round trip through the serializer (as the supervisor passes it on)",
            algorithm: round_trip_algorithm,
            want: Some(full),
        },
        TomlCase {
            name: "a plane table missing a key",
            algorithm: full_text.replace("gamma_gain = 3.5\n", ""),
            want: None,
        },
        TomlCase {
            name: "an unknown scaling key",
            algorithm: full_text
                .replace("gamma_gain = 3.5\n", "gamma_gain = 3.5\ndelta_gain = 1\n"),
            want: None,
        },
        TomlCase {
            name: "an unknown term set",
            algorithm: format!("{full_text}epsilon = []\n"),
            want: None,
        },
        TomlCase {
            name: "an unknown shape",
            algorithm: full_text.replace("left_shoulder", "bell"),
            want: None,
        },
        TomlCase {
            name: "VFF keys in an MVFF table",
            algorithm: "algorithm = { kind = \"mvff\", attract_magnitude = 1.0 }\n".to_string(),
            want: None,
        },
    ];
    for case in &cases {
        check_toml(case);
    }
}
