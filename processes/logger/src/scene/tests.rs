use super::*;
use ipc_types::{Obstacle, Track};

fn rotate(q: Quaternion, v: [f64; 3]) -> [f64; 3] {
    let u = [q.x, q.y, q.z];
    let cross = |a: [f64; 3], b: [f64; 3]| {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    };
    let uv = cross(u, v);
    let uuv = cross(u, uv);
    [0, 1, 2].map(|i| v[i] + 2.0 * q.w * uv[i] + 2.0 * uuv[i])
}

/// `q` turns `from` into `to`, and is a unit quaternion.
fn check_rotation(what: &str, q: Quaternion, from: [f64; 3], to: [f64; 3]) {
    let norm = (q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w).sqrt();
    assert!((norm - 1.0).abs() < 1e-12, "{what}: |q| = {norm}");
    let got = rotate(q, from);
    for i in 0..3 {
        assert!(
            (got[i] - to[i]).abs() < 1e-12,
            "{what}: {from:?} -> {got:?}, not {to:?}"
        );
    }
}

#[test]
fn frames_and_arrows_point_where_the_samples_say() {
    let deg = f64::to_radians;
    let s = std::f64::consts::FRAC_1_SQRT_2;
    for (what, q, from, to) in [
        (
            "ned north is world y",
            NED_IN_WORLD,
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
        ),
        (
            "ned east is world x",
            NED_IN_WORLD,
            [0.0, 1.0, 0.0],
            [1.0, 0.0, 0.0],
        ),
        (
            "ned down is world -z",
            NED_IN_WORLD,
            [0.0, 0.0, 1.0],
            [0.0, 0.0, -1.0],
        ),
        (
            "level, north",
            quaternion_from_euler([0.0; 3]),
            [1.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
        ),
        (
            "yaw 90: bow east",
            quaternion_from_euler([0.0, 0.0, deg(90.0)]),
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
        ),
        (
            "yaw -45: bow north-west",
            quaternion_from_euler([0.0, 0.0, deg(-45.0)]),
            [1.0, 0.0, 0.0],
            [s, -s, 0.0],
        ),
        (
            "pitch 30 up: bow rises",
            quaternion_from_euler([0.0, deg(30.0), 0.0]),
            [1.0, 0.0, 0.0],
            [deg(30.0).cos(), 0.0, -deg(30.0).sin()],
        ),
        (
            "roll 90: starboard down",
            quaternion_from_euler([deg(90.0), 0.0, 0.0]),
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
        ),
        (
            "arrow along x",
            quaternion_from_x_to([2.0, 0.0, 0.0]).expect("q"),
            [1.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
        ),
        (
            "arrow against x",
            quaternion_from_x_to([-3.0, 0.0, 0.0]).expect("q"),
            [1.0, 0.0, 0.0],
            [-1.0, 0.0, 0.0],
        ),
        (
            "arrow east",
            quaternion_from_x_to([0.0, 0.5, 0.0]).expect("q"),
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
        ),
        (
            "arrow down",
            quaternion_from_x_to([0.0, 0.0, 4.0]).expect("q"),
            [1.0, 0.0, 0.0],
            [0.0, 0.0, 1.0],
        ),
        (
            "arrow oblique",
            quaternion_from_x_to([1.0, -2.0, 2.0]).expect("q"),
            [1.0, 0.0, 0.0],
            [1.0 / 3.0, -2.0 / 3.0, 2.0 / 3.0],
        ),
    ] {
        check_rotation(what, q, from, to);
    }
    assert_eq!(quaternion_from_x_to([0.0; 3]), None);
    assert_eq!(quaternion_from_x_to([f64::NAN, 0.0, 0.0]), None);
}

const PERIOD_S: f64 = 0.02;

fn config() -> SceneConfig {
    SceneConfig::new(
        PERIOD_S,
        vec![[0.0, 0.0, 30.0], [100.0, 0.0, 30.0]],
        10.0,
        5.0,
        60.0,
    )
}

/// When the samples of `cycle` were published, CLOCK_MONOTONIC ns: apart from their
/// simulation time, so that a frame stamped on the wrong clock shows.
fn published_ns(cycle: u64) -> u64 {
    5_000_333 + cycle * 19_000_000
}

fn header(cycle: u64) -> Header {
    let mut h = Header::new(cycle, cycle as f64 * PERIOD_S);
    h.publish_ns = published_ns(cycle);
    h
}

/// CLOCK_REALTIME minus CLOCK_MONOTONIC of the wall-clock scenes of these tests, ns.
const WALL_OFFSET_NS: i64 = 1_765_000_000_000_000_000;

/// The log time a base gives the frame of a cycle.
type FrameTime = fn(u64) -> u64;

/// The scene's time bases, and the log time each gives the frame of a cycle.
fn time_bases() -> [(TimeBase, FrameTime); 2] {
    [
        (TimeBase::Simulation, |k| {
            (k as f64 * PERIOD_S * 1e9).round() as u64
        }),
        (
            TimeBase::Wall {
                realtime_minus_monotonic_ns: WALL_OFFSET_NS,
            },
            |k| WALL_OFFSET_NS as u64 + published_ns(k),
        ),
    ]
}

fn nav(cycle: u64) -> NavState {
    NavState {
        header: header(cycle),
        position_m: [cycle as f64, 0.0, 30.0],
        ..NavState::default()
    }
}

fn truth(cycle: u64) -> ObstacleTruth {
    let mut t = ObstacleTruth {
        header: header(cycle),
        count: 2,
        ..ObstacleTruth::default()
    };
    for (i, radius_m) in [(0, 10.0), (1, 25.0)] {
        t.obstacles[i] = Obstacle {
            id: i as u32 + 1,
            position_m: [50.0, 10.0 * i as f64, 30.0],
            radius_m,
            ..Obstacle::default()
        };
    }
    t
}

fn tracks(cycle: u64) -> ObstacleTracks {
    let mut t = ObstacleTracks {
        header: header(cycle),
        count: 3,
        ..ObstacleTracks::default()
    };
    for (i, status) in [
        track_status::TENTATIVE,
        track_status::CONFIRMED,
        track_status::COASTING,
    ]
    .into_iter()
    .enumerate()
    {
        t.tracks[i] = Track {
            id: 7 + i as u32,
            status,
            position_m: [50.0, 0.0, 30.0],
            radius_m: 12.0,
            ..Track::default()
        };
    }
    t
}

fn guidance(cycle: u64) -> Guidance {
    Guidance {
        header: header(cycle),
        force_attract: [1.0, 0.0, 0.0],
        force_track: [0.0, 0.0, 0.0],
        force_repulse: [0.0, -0.5, 0.0],
        resultant: [1.0, -0.5, 0.0],
        ..Guidance::default()
    }
}

/// A batch of samples as the logger drains it: one topic after the other.
#[derive(Clone, Copy)]
enum Feed {
    Nav(u64),
    Truth(u64),
    Tracks(u64),
    Guidance(u64),
    /// [`Scene::ready`]: the cycles of the updates it returns must be these.
    Ready(&'static [u64]),
    /// [`Scene::finish`].
    Finish(&'static [u64]),
}

/// Feeds `feeds` in order into a fresh scene, once per time base, and checks every
/// `Ready`/`Finish` against it.
fn check(name: &str, feeds: &[Feed]) {
    for (base, log_time_ns) in time_bases() {
        check_on(name, feeds, base, log_time_ns);
    }
}

fn check_on(name: &str, feeds: &[Feed], base: TimeBase, log_time_ns: FrameTime) {
    let mut scene = Scene::new(config(), base).expect("config");
    for (i, feed) in feeds.iter().enumerate() {
        let frames = match *feed {
            Feed::Nav(k) => {
                scene.nav(&nav(k));
                continue;
            }
            Feed::Truth(k) => {
                scene.truth(&truth(k));
                continue;
            }
            Feed::Tracks(k) => {
                scene.tracks(&tracks(k));
                continue;
            }
            Feed::Guidance(k) => {
                scene.guidance(&guidance(k));
                continue;
            }
            Feed::Ready(expected) => (scene.ready(), expected),
            Feed::Finish(expected) => (scene.finish(), expected),
        };
        let (frames, expected) = frames;
        let cycles: Vec<u64> = frames.iter().map(|f| f.cycle).collect();
        assert_eq!(cycles, expected, "{name}: step {i}");
        for f in &frames {
            let t = log_time_ns(f.cycle);
            assert_eq!(f.log_time_ns, t, "{name} {base:?}");
            assert_eq!(
                f.pose.timestamp,
                FoxgloveTime::from_ns(t),
                "{name} {base:?}"
            );
            for transform in &f.transforms {
                assert_eq!(transform.timestamp, f.pose.timestamp, "{name} {base:?}");
            }
            for entity in &f.update.entities {
                assert_eq!(entity.timestamp, f.pose.timestamp, "{name} {base:?}");
            }
            assert_eq!(
                f.pose.pose.position.x, f.cycle as f64,
                "{name}: drawn from its own cycle"
            );
        }
    }
}

fn all(k: u64) -> [Feed; 4] {
    [
        Feed::Nav(k),
        Feed::Truth(k),
        Feed::Tracks(k),
        Feed::Guidance(k),
    ]
}

#[test]
fn one_update_per_period_of_simulation_time_from_the_samples_of_its_cycle() {
    use Feed::*;
    // 0.1 s at 50 Hz: every 5th cycle.
    check(
        "cycle by cycle",
        &[
            &all(0)[..],
            &[Ready(&[0])],
            &all(1),
            &[Ready(&[])],
            &all(5),
            &[Ready(&[5])],
        ]
        .concat(),
    );
    // A batch of many cycles, topic by topic: each update is drawn from its own cycle.
    check(
        "batch",
        &[
            Nav(0),
            Nav(5),
            Nav(10),
            Truth(0),
            Truth(5),
            Truth(10),
            Tracks(0),
            Tracks(5),
            Tracks(10),
            Ready(&[]),
            Guidance(0),
            Guidance(5),
            Ready(&[0, 5]),
            Guidance(10),
            Ready(&[10]),
        ],
    );
    // A cycle whose guidance never comes (a dropped output) is drawn once a later one is
    // complete; one without a navigation sample is not drawn at all.
    check(
        "dropped",
        &[
            &[Nav(0), Truth(0), Tracks(0), Truth(5)][..],
            &all(10),
            &[Ready(&[0, 10])],
        ]
        .concat(),
    );
    check(
        "end",
        &[Nav(0), Truth(0), Ready(&[]), Finish(&[0]), Finish(&[])],
    );
}

#[test]
fn entities_show_the_vehicle_the_track_the_obstacles_the_tracks_and_the_forces() {
    let mut scene = Scene::new(config(), TimeBase::Simulation).expect("config");
    scene.nav(&nav(0));
    scene.truth(&truth(0));
    scene.tracks(&tracks(0));
    scene.guidance(&guidance(0));
    let frame = scene.ready().pop().expect("frame");
    let entity = |id: &str| {
        frame
            .update
            .entities
            .iter()
            .find(|e| e.id == id)
            .unwrap_or_else(|| panic!("no entity {id}"))
            .clone()
    };
    assert!(frame
        .update
        .entities
        .iter()
        .all(|e| e.frame_id == NED_FRAME));
    let vehicle = entity("vehicle");
    let sizes: Vec<f64> = vehicle.spheres.iter().map(|s| s.size.x).collect();
    assert_eq!(
        sizes,
        [10.0, 120.0],
        "vehicle circle and avoidance sphere: diameters"
    );
    let obstacles = entity("obstacles");
    let sizes: Vec<f64> = obstacles.spheres.iter().map(|s| s.size.x).collect();
    assert_eq!(sizes, [20.0, 50.0]);
    let estimates = entity("tracks");
    let colors: Vec<Color> = estimates.spheres.iter().map(|s| s.color).collect();
    assert_eq!(colors, [TENTATIVE_COLOR, CONFIRMED_COLOR, COASTING_COLOR]);
    assert_eq!(estimates.texts[1].text, "track 8 (confirmed)");
    let track = entity("track");
    assert_eq!(track.lines[0].points.len(), 2);
    assert_eq!(track.spheres[0].size.x, 20.0);
    // The zero track force draws no arrow; each other arrow is as long as its force says.
    let forces = entity("forces");
    let lengths: Vec<f64> = forces
        .arrows
        .iter()
        .map(|a| a.shaft_length + a.head_length)
        .collect();
    let m = SceneConfig::DEFAULT_FORCE_ARROW_M;
    let expected = [m, 0.5 * m, 1.25f64.sqrt() * m];
    assert_eq!(lengths.len(), expected.len());
    for (got, want) in lengths.iter().zip(expected) {
        assert!((got - want).abs() < 1e-9, "{lengths:?}");
    }
    assert_eq!(frame.transforms.len(), 2);
    assert_eq!(frame.transforms[0].rotation, NED_IN_WORLD);
    assert_eq!(frame.transforms[1].child_frame_id, VEHICLE_FRAME);
    // The trail and the track line come once per trail period, not with every update.
    scene.nav(&nav(5));
    let frame = scene.finish().pop().expect("frame");
    assert!(frame
        .update
        .entities
        .iter()
        .all(|e| e.id != "trail" && e.id != "track"));
}

#[test]
fn the_trail_keeps_its_start_and_stays_short() {
    let mut config = config();
    config.trail_max_points = 8;
    config.trail_period_s = config.update_period_s;
    let mut scene = Scene::new(config, TimeBase::Simulation).expect("config");
    let mut longest = 0;
    for k in (0..500).step_by(5) {
        scene.nav(&nav(k));
        let frame = scene.finish().pop().expect("frame");
        let trail = frame
            .update
            .entities
            .iter()
            .find(|e| e.id == "trail")
            .expect("trail");
        let points = &trail.lines[0].points;
        longest = longest.max(points.len());
        assert_eq!(points[0].x, 0.0);
        assert_eq!(points[points.len() - 1].x, k as f64);
    }
    assert!(longest <= 8, "{longest}");
}

#[test]
fn bad_configurations_are_refused() {
    for (key, change) in [
        (
            "update_period_s",
            (|c: &mut SceneConfig| c.update_period_s = 0.0) as fn(&mut SceneConfig),
        ),
        ("control_period_s", |c| c.control_period_s = f64::NAN),
        ("trail_max_points", |c| c.trail_max_points = 1),
        ("waypoints_m", |c| c.waypoints_m[0][1] = f64::INFINITY),
        ("avoidance_radius_m", |c| c.avoidance_radius_m = -1.0),
    ] {
        let mut c = config();
        change(&mut c);
        assert_eq!(
            Scene::new(c, TimeBase::Simulation)
                .map(|_| ())
                .map_err(|e| e.key),
            Err(key)
        );
    }
}
