//! The encounter generator: [`EncounterSpec`] (the `[encounters]` table) and
//! [`generate`], which turns it and a seed into [`Encounter`]s, each a track, a start and a
//! set of spherical obstacles at constant velocity. Pure and deterministic: encounter `k`
//! depends only on the seed and `k`, never on how many are generated.
//!
//! # How an encounter is built
//!
//! The vehicle starts on the first waypoint of a track, heading and pitched along the first
//! leg, and would fly it at `vehicle_speed_mps`. An obstacle of class `c` is given a meeting
//! time `t_m`: had nobody manoeuvred, its centre would pass the vehicle at `t_m` at an offset
//! (lateral and vertical, in the leg's frame) drawn from `offset_m`, moving as its class says:
//!
//! | class | velocity in the leg's frame (along, right, down) |
//! |---|---|
//! | `head_on` | coming down the track: `-s` along, `s` in `head_on_speed_mps` |
//! | `crossing_port` | from port to starboard at the crossing angle `a` to the track: `s (cos a, sin a, 0)` |
//! | `crossing_starboard` | `s (cos a, -sin a, 0)` |
//! | `crossing_above` | from above, down through the track: `s (cos a, 0, sin a)`, `a` in `vertical_crossing_angle_deg` |
//! | `crossing_below` | `s (cos a, 0, -sin a)` |
//! | `overtaking` | a slower obstacle ahead the vehicle catches up: `s` along, `s` in `overtaking_speed_mps` |
//! | `overtaken` | a faster one from astern: `s` along, `s` in `overtaken_speed_mps` |
//! | `static_on_track` | at rest on the track (offset in `static_on_track_offset_m`) |
//! | `static_beside_track` | at rest beside it (lateral offset in `static_beside_offset_m`, either side) |
//! | `multiple` | `multiple_count` obstacles of the moving classes above, meeting within `multiple_spread_s` of each other |
//! | `random` | any direction (uniform on the sphere), `s` in `random_speed_mps` |
//!
//! Its start is the meeting point less `t_m` times its velocity. An encounter is drawn again
//! (with the next numbers of its own stream) when an obstacle starts closer to the vehicle
//! than `min_start_separation_m` or would sit on the last waypoint when the vehicle arrives
//! (closer than its radius, the vehicle circle and `goal_clearance_m`): the former would be a
//! collision at the start, the latter a goal nobody can reach.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// An encounter class.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EncounterClass {
    HeadOn,
    CrossingPort,
    CrossingStarboard,
    CrossingAbove,
    CrossingBelow,
    Overtaking,
    Overtaken,
    StaticOnTrack,
    StaticBesideTrack,
    Multiple,
    Random,
}

impl EncounterClass {
    /// Every class, in the report's order.
    pub const ALL: [EncounterClass; 11] = [
        EncounterClass::HeadOn,
        EncounterClass::CrossingPort,
        EncounterClass::CrossingStarboard,
        EncounterClass::CrossingAbove,
        EncounterClass::CrossingBelow,
        EncounterClass::Overtaking,
        EncounterClass::Overtaken,
        EncounterClass::StaticOnTrack,
        EncounterClass::StaticBesideTrack,
        EncounterClass::Multiple,
        EncounterClass::Random,
    ];

    /// The classes one obstacle of a `multiple` encounter is drawn from.
    const MOVING: [EncounterClass; 7] = [
        EncounterClass::HeadOn,
        EncounterClass::CrossingPort,
        EncounterClass::CrossingStarboard,
        EncounterClass::CrossingAbove,
        EncounterClass::CrossingBelow,
        EncounterClass::Overtaking,
        EncounterClass::Overtaken,
    ];

    /// The name used in campaign files and reports.
    pub fn name(self) -> &'static str {
        match self {
            EncounterClass::HeadOn => "head_on",
            EncounterClass::CrossingPort => "crossing_port",
            EncounterClass::CrossingStarboard => "crossing_starboard",
            EncounterClass::CrossingAbove => "crossing_above",
            EncounterClass::CrossingBelow => "crossing_below",
            EncounterClass::Overtaking => "overtaking",
            EncounterClass::Overtaken => "overtaken",
            EncounterClass::StaticOnTrack => "static_on_track",
            EncounterClass::StaticBesideTrack => "static_beside_track",
            EncounterClass::Multiple => "multiple",
            EncounterClass::Random => "random",
        }
    }
}

/// A track the encounters are flown on.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrackSpec {
    /// Its name in the report.
    pub name: String,
    /// Its waypoints, NED, m (at least two).
    pub waypoints_m: Vec<[f64; 3]>,
}

/// A range of values `[lo, hi]`, drawn uniformly.
pub type Range = [f64; 2];

/// The `[encounters]` table. Every key may be left out and takes the default named.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EncounterSpec {
    /// How many encounters. Default 100. Classes and tracks take turns: encounter `k` is of
    /// class `classes[k % classes]` on track `tracks[(k / classes) % tracks]`.
    pub count: usize,
    /// The classes. Default: all of them.
    pub classes: Vec<EncounterClass>,
    /// The tracks. Default: the paper's diving track (100, -100, 100) to (500, -500, 500),
    /// 35 deg down, and a level one of 700 m at 150 m depth.
    pub tracks: Vec<TrackSpec>,
    /// The speed the vehicle flies at, m/s. Default 3 (the paper's): it places the meetings.
    pub vehicle_speed_mps: f64,
    /// Radius of every obstacle, m. Default 60 (the paper's).
    pub radius_m: f64,
    /// When the obstacle would meet the vehicle had nobody manoeuvred, s. Default 50 to 130.
    pub meeting_time_s: Range,
    /// Lateral and vertical offset of that meeting from the track, m. Default -20 to 20.
    pub offset_m: Range,
    /// Default 0.5 to 5 m/s.
    pub head_on_speed_mps: Range,
    /// Default 1 to 5 m/s.
    pub crossing_speed_mps: Range,
    /// Angle between a horizontal crosser's course and the track, deg. Default 45 to 135.
    pub crossing_angle_deg: Range,
    /// Angle between a vertical crosser's motion and the track, deg. Default 30 to 90.
    pub vertical_crossing_angle_deg: Range,
    /// Default 0.3 to 2 m/s (slower than the vehicle).
    pub overtaking_speed_mps: Range,
    /// Default 3.5 to 5 m/s (faster than the vehicle).
    pub overtaken_speed_mps: Range,
    /// Default 0 to 5 m/s.
    pub random_speed_mps: Range,
    /// Default -10 to 10 m.
    pub static_on_track_offset_m: Range,
    /// Lateral offset of a static obstacle beside the track, m, either side. Default 50 to
    /// 100 m (its sphere reaches into the track's corridor, 80 m from the track).
    pub static_beside_offset_m: Range,
    /// How many obstacles a `multiple` encounter has: `[lo, hi]`, inclusive. Default 2 to 3.
    pub multiple_count: [usize; 2],
    /// Their meeting times lie within this of the first one's, s. Default 20.
    pub multiple_spread_s: f64,
    /// Least distance of an obstacle's centre from the vehicle at the start, m. Default 200
    /// (50 m beyond the default 150 m avoidance onset).
    pub min_start_separation_m: f64,
    /// Room kept free around the last waypoint, beyond the obstacle's radius and the 20 m
    /// vehicle circle, when the vehicle would arrive, m. Default 30.
    pub goal_clearance_m: f64,
}

/// The paper's vehicle circle, m: with `goal_clearance_m` it keeps the goal reachable.
const VEHICLE_CIRCLE_M: f64 = auv_vocabulary::paper::VEHICLE_RADIUS_M;
/// Draws before an encounter that keeps failing its checks is taken as it is.
const MAX_DRAWS: usize = 1000;

impl Default for EncounterSpec {
    fn default() -> Self {
        EncounterSpec {
            count: 100,
            classes: EncounterClass::ALL.to_vec(),
            tracks: vec![
                TrackSpec {
                    name: "diving".into(),
                    waypoints_m: vec![[100.0, -100.0, 100.0], [500.0, -500.0, 500.0]],
                },
                TrackSpec {
                    name: "level".into(),
                    waypoints_m: vec![[0.0, 0.0, 150.0], [700.0, 0.0, 150.0]],
                },
            ],
            vehicle_speed_mps: 3.0,
            radius_m: 60.0,
            meeting_time_s: [50.0, 130.0],
            offset_m: [-20.0, 20.0],
            head_on_speed_mps: [0.5, 5.0],
            crossing_speed_mps: [1.0, 5.0],
            crossing_angle_deg: [45.0, 135.0],
            vertical_crossing_angle_deg: [30.0, 90.0],
            overtaking_speed_mps: [0.3, 2.0],
            overtaken_speed_mps: [3.5, 5.0],
            random_speed_mps: [0.0, 5.0],
            static_on_track_offset_m: [-10.0, 10.0],
            static_beside_offset_m: [50.0, 100.0],
            multiple_count: [2, 3],
            multiple_spread_s: 20.0,
            min_start_separation_m: 200.0,
            goal_clearance_m: 30.0,
        }
    }
}

/// One obstacle of an encounter at the start.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ObstacleStart {
    /// Centre at t = 0, NED, m.
    pub position_m: [f64; 3],
    /// Constant velocity, NED, m/s.
    pub velocity_mps: [f64; 3],
    /// Sphere radius, m.
    pub radius_m: f64,
    /// Its class (for a `multiple` encounter, the class it was drawn from).
    pub class: EncounterClass,
    /// When it would have met the unmanoeuvring vehicle, s.
    pub meeting_time_s: f64,
}

/// One generated encounter.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Encounter {
    /// Its number in the campaign.
    pub index: usize,
    /// Its class.
    pub class: EncounterClass,
    /// The track's name.
    pub track: String,
    /// The track's waypoints, NED, m.
    pub waypoints_m: Vec<[f64; 3]>,
    /// Where the vehicle starts (the first waypoint), NED, m.
    pub start_m: [f64; 3],
    /// Its heading at the start, deg.
    pub heading_deg: f64,
    /// Its pitch at the start, deg, positive nose up.
    pub pitch_deg: f64,
    /// The obstacles.
    pub obstacles: Vec<ObstacleStart>,
}

/// SplitMix64: a small, fast, well-mixed generator; enough for drawing encounters.
#[derive(Debug, Clone)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// The stream of `seed`.
    pub fn new(seed: u64) -> SplitMix64 {
        SplitMix64(seed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in `[lo, hi]`.
    pub fn range(&mut self, [lo, hi]: Range) -> f64 {
        lo + (hi - lo) * self.unit()
    }

    /// Uniform integer in `[lo, hi]`.
    pub fn int(&mut self, [lo, hi]: [usize; 2]) -> usize {
        let span = hi.saturating_sub(lo) as u64 + 1;
        lo + (self.next_u64() % span) as usize
    }
}

/// The seed of item `index` of a campaign seeded with `seed` (encounters, sensor seeds): a
/// hash of both, so that items do not depend on each other.
pub fn derived_seed(seed: u64, index: u64) -> u64 {
    let mut g = SplitMix64::new(seed ^ index.wrapping_mul(0xD1B5_4A32_D192_ED03));
    g.next_u64()
}

impl EncounterSpec {
    /// Checks the values; the error is the key (within the table) and the reason.
    pub fn validate(&self) -> Result<(), (String, String)> {
        let bad = |k: &str, m: &str| Err((k.to_string(), m.to_string()));
        if self.count == 0 {
            return bad("count", "must be at least 1");
        }
        if self.classes.is_empty() {
            return bad("classes", "needs at least one class");
        }
        if self.tracks.is_empty() {
            return bad("tracks", "needs at least one track");
        }
        for (i, t) in self.tracks.iter().enumerate() {
            if t.waypoints_m.len() < 2 || t.waypoints_m.iter().flatten().any(|c| !c.is_finite()) {
                return Err((
                    format!("tracks[{i}].waypoints_m"),
                    "needs at least two finite waypoints".into(),
                ));
            }
            let first = Vector3::from(t.waypoints_m[0]);
            let second = Vector3::from(t.waypoints_m[1]);
            if (second - first).norm() < 1.0 {
                return Err((
                    format!("tracks[{i}].waypoints_m"),
                    "the first leg must be at least 1 m long".into(),
                ));
            }
        }
        for (key, value) in [
            ("vehicle_speed_mps", self.vehicle_speed_mps),
            ("radius_m", self.radius_m),
            ("multiple_spread_s", self.multiple_spread_s),
            ("min_start_separation_m", self.min_start_separation_m),
            ("goal_clearance_m", self.goal_clearance_m),
        ] {
            if !(value.is_finite() && value >= 0.0) || (key == "vehicle_speed_mps" && value == 0.0)
            {
                return bad(key, "must be finite and positive");
            }
        }
        for (key, [lo, hi]) in [
            ("meeting_time_s", self.meeting_time_s),
            ("offset_m", self.offset_m),
            ("head_on_speed_mps", self.head_on_speed_mps),
            ("crossing_speed_mps", self.crossing_speed_mps),
            ("crossing_angle_deg", self.crossing_angle_deg),
            (
                "vertical_crossing_angle_deg",
                self.vertical_crossing_angle_deg,
            ),
            ("overtaking_speed_mps", self.overtaking_speed_mps),
            ("overtaken_speed_mps", self.overtaken_speed_mps),
            ("random_speed_mps", self.random_speed_mps),
            ("static_on_track_offset_m", self.static_on_track_offset_m),
            ("static_beside_offset_m", self.static_beside_offset_m),
        ] {
            if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
                return bad(key, "must be [lo, hi] with lo <= hi, both finite");
            }
            let non_negative = key.ends_with("_mps") || key == "meeting_time_s";
            if non_negative && lo < 0.0 {
                return bad(key, "must not be negative");
            }
        }
        let [lo, hi] = self.multiple_count;
        if lo < 1 || lo > hi || hi > ipc_types::MAX_OBSTACLES {
            return bad(
                "multiple_count",
                "must be [lo, hi] with 1 <= lo <= hi <= 16",
            );
        }
        Ok(())
    }
}

/// The leg frame: along, right, down unit vectors of the leg from `a` to `b`.
fn frame(a: &Vector3<f64>, b: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
    let t = (b - a).normalize();
    let right = Vector3::z()
        .cross(&t)
        .try_normalize(1e-9)
        .unwrap_or_else(Vector3::y);
    let down = t.cross(&right);
    (t, right, down)
}

/// Generates encounter `index` of a campaign seeded with `seed`.
pub fn generate_one(spec: &EncounterSpec, seed: u64, index: usize) -> Encounter {
    let classes = spec.classes.len();
    let class = spec.classes[index % classes];
    let track = &spec.tracks[(index / classes) % spec.tracks.len()];
    let a = Vector3::from(track.waypoints_m[0]);
    let b = Vector3::from(track.waypoints_m[1]);
    let (t, right, down) = frame(&a, &b);
    let heading_deg = t.y.atan2(t.x).to_degrees();
    let pitch_deg = (-t.z).clamp(-1.0, 1.0).asin().to_degrees();
    let goal = Vector3::from(*track.waypoints_m.last().unwrap_or(&track.waypoints_m[1]));
    let track_length: f64 = track
        .waypoints_m
        .windows(2)
        .map(|w| (Vector3::from(w[1]) - Vector3::from(w[0])).norm())
        .sum();
    let arrival_s = track_length / spec.vehicle_speed_mps;
    let mut rng = SplitMix64::new(derived_seed(seed, index as u64));
    let mut obstacles = Vec::new();
    for _ in 0..MAX_DRAWS {
        obstacles = draw(spec, class, &mut rng, &a, (t, right, down));
        let fits = obstacles.iter().all(|o| {
            let p = Vector3::from(o.position_m);
            let v = Vector3::from(o.velocity_mps);
            let at_goal = p + v * arrival_s;
            (p - a).norm() >= spec.min_start_separation_m
                && (at_goal - goal).norm() >= o.radius_m + VEHICLE_CIRCLE_M + spec.goal_clearance_m
        });
        if fits {
            break;
        }
    }
    Encounter {
        index,
        class,
        track: track.name.clone(),
        waypoints_m: track.waypoints_m.clone(),
        start_m: track.waypoints_m[0],
        heading_deg,
        pitch_deg,
        obstacles,
    }
}

/// The first `spec.count` encounters of a campaign seeded with `seed`.
pub fn generate(spec: &EncounterSpec, seed: u64) -> Vec<Encounter> {
    (0..spec.count)
        .map(|k| generate_one(spec, seed, k))
        .collect()
}

fn draw(
    spec: &EncounterSpec,
    class: EncounterClass,
    rng: &mut SplitMix64,
    start: &Vector3<f64>,
    leg: (Vector3<f64>, Vector3<f64>, Vector3<f64>),
) -> Vec<ObstacleStart> {
    if class == EncounterClass::Multiple {
        let count = rng.int(spec.multiple_count);
        let first = rng.range(spec.meeting_time_s);
        return (0..count)
            .map(|i| {
                let pick = EncounterClass::MOVING[(rng.next_u64() % 7) as usize];
                let spread = if i == 0 {
                    0.0
                } else {
                    rng.range([-spec.multiple_spread_s, spec.multiple_spread_s])
                };
                let meeting = (first + spread).max(spec.meeting_time_s[0]);
                single(spec, pick, meeting, rng, start, leg)
            })
            .collect();
    }
    let meeting = rng.range(spec.meeting_time_s);
    vec![single(spec, class, meeting, rng, start, leg)]
}

fn single(
    spec: &EncounterSpec,
    class: EncounterClass,
    meeting_time_s: f64,
    rng: &mut SplitMix64,
    start: &Vector3<f64>,
    (t, right, down): (Vector3<f64>, Vector3<f64>, Vector3<f64>),
) -> ObstacleStart {
    let meet = start + t * (spec.vehicle_speed_mps * meeting_time_s);
    let mut lateral = rng.range(spec.offset_m);
    let mut vertical = rng.range(spec.offset_m);
    let in_frame = |along: f64, r: f64, d: f64| t * along + right * r + down * d;
    let velocity = match class {
        EncounterClass::HeadOn => -t * rng.range(spec.head_on_speed_mps),
        EncounterClass::CrossingPort | EncounterClass::CrossingStarboard => {
            let s = rng.range(spec.crossing_speed_mps);
            let a = rng.range(spec.crossing_angle_deg).to_radians();
            let side = if class == EncounterClass::CrossingPort {
                1.0
            } else {
                -1.0
            };
            in_frame(s * a.cos(), side * s * a.sin(), 0.0)
        }
        EncounterClass::CrossingAbove | EncounterClass::CrossingBelow => {
            let s = rng.range(spec.crossing_speed_mps);
            let a = rng.range(spec.vertical_crossing_angle_deg).to_radians();
            let side = if class == EncounterClass::CrossingAbove {
                1.0
            } else {
                -1.0
            };
            in_frame(s * a.cos(), 0.0, side * s * a.sin())
        }
        EncounterClass::Overtaking => t * rng.range(spec.overtaking_speed_mps),
        EncounterClass::Overtaken => t * rng.range(spec.overtaken_speed_mps),
        EncounterClass::StaticOnTrack => {
            lateral = rng.range(spec.static_on_track_offset_m);
            vertical = rng.range(spec.static_on_track_offset_m);
            Vector3::zeros()
        }
        EncounterClass::StaticBesideTrack => {
            let side = if rng.unit() < 0.5 { -1.0 } else { 1.0 };
            lateral = side * rng.range(spec.static_beside_offset_m);
            vertical = rng.range(spec.static_on_track_offset_m);
            Vector3::zeros()
        }
        EncounterClass::Random | EncounterClass::Multiple => {
            let s = rng.range(spec.random_speed_mps);
            // Uniform on the sphere: z uniform in [-1, 1], azimuth uniform.
            let z = 2.0 * rng.unit() - 1.0;
            let phi = std::f64::consts::TAU * rng.unit();
            let r = (1.0 - z * z).max(0.0).sqrt();
            Vector3::new(r * phi.cos(), r * phi.sin(), z) * s
        }
    };
    let meet = meet + right * lateral + down * vertical;
    let position = meet - velocity * meeting_time_s;
    ObstacleStart {
        position_m: position.into(),
        velocity_mps: velocity.into(),
        radius_m: spec.radius_m,
        class,
        meeting_time_s,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const EPS: f64 = 1e-9;

    fn within(x: f64, [lo, hi]: Range) -> bool {
        x >= lo - EPS && x <= hi + EPS
    }

    /// The leg frame of the first leg, computed here from its definition (t along the leg,
    /// right = z × t normalised, down = t × right) rather than with [`frame`].
    fn leg(e: &Encounter) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        let a = Vector3::from(e.waypoints_m[0]);
        let b = Vector3::from(e.waypoints_m[1]);
        let t = (b - a).normalize();
        let right = Vector3::new(0.0, 0.0, 1.0).cross(&t).normalize();
        let down = t.cross(&right);
        (t, right, down)
    }

    /// `v` in the leg frame: (along, right, down).
    fn in_leg(e: &Encounter, v: Vector3<f64>) -> (f64, f64, f64) {
        let (t, right, down) = leg(e);
        (v.dot(&t), v.dot(&right), v.dot(&down))
    }

    /// A spec unlike the default in every range (disjoint speed ranges, an asymmetric offset,
    /// another vehicle speed, a climbing first leg and a three-waypoint track), so that a
    /// range used for the wrong class or a hard-coded default shows.
    fn custom_spec() -> EncounterSpec {
        EncounterSpec {
            count: 11 * 2 * 10,
            tracks: vec![
                TrackSpec {
                    name: "east".into(),
                    waypoints_m: vec![
                        [0.0, 0.0, 200.0],
                        [0.0, 600.0, 150.0],
                        [300.0, 600.0, 150.0],
                    ],
                },
                TrackSpec {
                    name: "south".into(),
                    waypoints_m: vec![[500.0, 0.0, 80.0], [-200.0, -50.0, 120.0]],
                },
            ],
            vehicle_speed_mps: 2.5,
            radius_m: 40.0,
            meeting_time_s: [60.0, 120.0],
            offset_m: [-15.0, 10.0],
            head_on_speed_mps: [2.0, 2.4],
            crossing_speed_mps: [1.0, 1.6],
            crossing_angle_deg: [60.0, 120.0],
            vertical_crossing_angle_deg: [40.0, 80.0],
            overtaking_speed_mps: [0.5, 0.9],
            overtaken_speed_mps: [3.5, 4.0],
            random_speed_mps: [4.0, 4.5],
            static_on_track_offset_m: [-5.0, 3.0],
            static_beside_offset_m: [60.0, 90.0],
            multiple_count: [2, 4],
            multiple_spread_s: 15.0,
            min_start_separation_m: 120.0,
            goal_clearance_m: 20.0,
            ..EncounterSpec::default()
        }
    }

    fn default_spec(count: usize) -> EncounterSpec {
        EncounterSpec {
            count,
            ..EncounterSpec::default()
        }
    }

    #[test]
    fn splitmix_known_answers() {
        // Vigna's reference SplitMix64, seed 0.
        let mut g = SplitMix64::new(0);
        for expected in [
            0xe220a8397b1dcdaf_u64,
            0x6e789e6aa1b965f4,
            0x06c45d188009454f,
        ] {
            assert_eq!(g.next_u64(), expected);
        }
        // derived_seed(0, 0) is the first output of stream 0.
        assert_eq!(derived_seed(0, 0), 0xe220a8397b1dcdaf);
    }

    #[test]
    fn splitmix_ranges() {
        let mut g = SplitMix64::new(12345);
        let n = 20_000;
        let mut sum = 0.0;
        for _ in 0..n {
            let u = g.unit();
            assert!((0.0..1.0).contains(&u), "unit() gave {u}");
            sum += u;
        }
        assert!(
            (sum / n as f64 - 0.5).abs() < 0.01,
            "mean {}",
            sum / n as f64
        );
        for range in [[-3.0, 7.5], [2.0, 2.0], [0.0, 1e-3], [-20.0, -10.0]] {
            for _ in 0..1000 {
                let x = g.range(range);
                assert!(x >= range[0] && x <= range[1], "{x} outside {range:?}");
            }
        }
        for bounds in [[3_usize, 5], [7, 7], [0, 1], [1, 16]] {
            let mut seen = vec![false; bounds[1] - bounds[0] + 1];
            for _ in 0..2000 {
                let k = g.int(bounds);
                assert!(k >= bounds[0] && k <= bounds[1], "{k} outside {bounds:?}");
                seen[k - bounds[0]] = true;
            }
            assert!(
                seen.iter().all(|s| *s),
                "{bounds:?}: not every value drawn: {seen:?}"
            );
        }
    }

    #[test]
    fn derived_seeds_differ() {
        let mut seeds: Vec<u64> = (0..100)
            .flat_map(|i| {
                [
                    derived_seed(0, i),
                    derived_seed(1, i),
                    derived_seed(20261217, i),
                ]
            })
            .collect();
        let n = seeds.len();
        seeds.sort_unstable();
        seeds.dedup();
        assert_eq!(seeds.len(), n, "derived seeds collide");
        assert_eq!(derived_seed(5, 3), derived_seed(5, 3));
    }

    #[test]
    fn deterministic_and_independent_of_count() {
        for spec in [default_spec(100), custom_spec()] {
            let many = generate(&spec, 42);
            assert_eq!(many.len(), spec.count);
            let few = generate(
                &EncounterSpec {
                    count: 10,
                    ..spec.clone()
                },
                42,
            );
            assert_eq!(few.len(), 10);
            assert_eq!(few[..], many[..10], "encounter k depends on count");
            assert_eq!(generate(&spec, 42), many, "not deterministic");
            for k in [0, 7, 33, spec.count - 1] {
                assert_eq!(generate_one(&spec, 42, k), many[k]);
                assert_eq!(many[k].index, k);
            }
            // Each encounter draws its own numbers: no two share a meeting time.
            let mut times: Vec<f64> = many.iter().map(|e| e.obstacles[0].meeting_time_s).collect();
            times.sort_by(f64::total_cmp);
            assert!(
                times.windows(2).all(|w| w[0] != w[1]),
                "encounters repeat their draws"
            );
            let other = generate(
                &EncounterSpec {
                    count: 10,
                    ..spec.clone()
                },
                43,
            );
            for (a, b) in few.iter().zip(&other) {
                assert_eq!((a.class, &a.track), (b.class, &b.track));
                assert_ne!(
                    a.obstacles, b.obstacles,
                    "seeds 42 and 43 agree on {}",
                    a.index
                );
            }
        }
    }

    #[test]
    fn classes_and_tracks_take_turns() {
        let spec = EncounterSpec {
            count: 20,
            classes: vec![
                EncounterClass::Random,
                EncounterClass::HeadOn,
                EncounterClass::StaticOnTrack,
            ],
            ..custom_spec()
        };
        let encounters = generate(&spec, 3);
        // (track, heading, pitch) of the custom tracks' first legs.
        let east_pitch = (50.0_f64 / 600.0).atan().to_degrees();
        let south_heading = (-50.0_f64).atan2(-700.0).to_degrees();
        let south_pitch = -(40.0_f64 / (700.0_f64.powi(2) + 50.0_f64.powi(2)).sqrt())
            .atan()
            .to_degrees();
        let tracks = [
            ("east", 90.0, east_pitch),
            ("south", south_heading, south_pitch),
        ];
        for (k, e) in encounters.iter().enumerate() {
            assert_eq!(e.index, k);
            assert_eq!(e.class, spec.classes[k % 3], "class of {k}");
            let track = &spec.tracks[(k / 3) % 2];
            let (name, heading, pitch) = tracks[(k / 3) % 2];
            assert_eq!(
                (e.track.as_str(), &e.waypoints_m),
                (name, &track.waypoints_m),
                "{k}"
            );
            assert_eq!(e.start_m, track.waypoints_m[0]);
            assert!(
                (e.heading_deg - heading).abs() < 1e-9,
                "{k}: heading {}",
                e.heading_deg
            );
            assert!(
                (e.pitch_deg - pitch).abs() < 1e-9,
                "{k}: pitch {}",
                e.pitch_deg
            );
            assert_eq!(e.obstacles.len(), 1, "{k}");
        }
    }

    #[test]
    fn leg_frame_is_along_starboard_down() {
        // Heading north, level: starboard is east, down is down.
        let e = generate_one(
            &EncounterSpec {
                tracks: vec![TrackSpec {
                    name: "north".into(),
                    waypoints_m: vec![[0.0, 0.0, 50.0], [400.0, 0.0, 50.0]],
                }],
                ..EncounterSpec::default()
            },
            0,
            0,
        );
        let (t, right, down) = leg(&e);
        assert!((t - Vector3::x()).norm() < EPS);
        assert!((right - Vector3::y()).norm() < EPS);
        assert!((down - Vector3::z()).norm() < EPS);
        // The generator's own frame agrees with the definition on a diving leg.
        let d = generate_one(&EncounterSpec::default(), 0, 0);
        let ours = leg(&d);
        let theirs = frame(
            &Vector3::from(d.waypoints_m[0]),
            &Vector3::from(d.waypoints_m[1]),
        );
        for (a, b) in [(ours.0, theirs.0), (ours.1, theirs.1), (ours.2, theirs.2)] {
            assert!((a - b).norm() < EPS, "{a:?} != {b:?}");
        }
    }

    /// Checks one obstacle of `e` against its class and `spec`, recomputing the meeting.
    fn check_obstacle(spec: &EncounterSpec, e: &Encounter, o: &ObstacleStart) {
        use EncounterClass as C;
        let what = format!("encounter {} ({:?}), obstacle {:?}", e.index, e.class, o);
        let (t, _, _) = leg(e);
        let a = Vector3::from(e.waypoints_m[0]);
        let p = Vector3::from(o.position_m);
        let v = Vector3::from(o.velocity_mps);
        let tm = o.meeting_time_s;
        assert_eq!(o.radius_m, spec.radius_m, "{what}");
        // The meeting, had nobody manoeuvred.
        let vehicle = a + t * (spec.vehicle_speed_mps * tm);
        let (along, lateral, vertical) = in_leg(e, p + v * tm - vehicle);
        assert!(along.abs() < 1e-6, "{what}: along-track offset {along}");
        let (lateral_ok, vertical_ok) = match o.class {
            C::StaticOnTrack => (
                within(lateral, spec.static_on_track_offset_m),
                within(vertical, spec.static_on_track_offset_m),
            ),
            C::StaticBesideTrack => (
                within(lateral.abs(), spec.static_beside_offset_m),
                within(vertical, spec.static_on_track_offset_m),
            ),
            _ => (
                within(lateral, spec.offset_m),
                within(vertical, spec.offset_m),
            ),
        };
        assert!(
            lateral_ok && vertical_ok,
            "{what}: offset {lateral} {vertical}"
        );
        // The velocity.
        let (va, vr, vd) = in_leg(e, v);
        let s = v.norm();
        let angle = || (va / s).clamp(-1.0, 1.0).acos().to_degrees();
        let (start_along, start_right, start_down) = in_leg(e, p - a);
        let ok = match o.class {
            C::HeadOn => {
                vr.abs() < EPS && vd.abs() < EPS && va < 0.0 && within(s, spec.head_on_speed_mps)
            }
            C::CrossingPort | C::CrossingStarboard => {
                let side = if o.class == C::CrossingPort {
                    1.0
                } else {
                    -1.0
                };
                // Moving across the track from its side, starting on that side.
                vd.abs() < EPS
                    && side * vr > 0.0
                    && side * start_right < 0.0
                    && within(s, spec.crossing_speed_mps)
                    && within(angle(), spec.crossing_angle_deg)
            }
            C::CrossingAbove | C::CrossingBelow => {
                let side = if o.class == C::CrossingAbove {
                    1.0
                } else {
                    -1.0
                };
                vr.abs() < EPS
                    && side * vd > 0.0
                    && side * start_down < 0.0
                    && within(s, spec.crossing_speed_mps)
                    && within(angle(), spec.vertical_crossing_angle_deg)
            }
            C::Overtaking => {
                vr.abs() < EPS
                    && vd.abs() < EPS
                    && va > 0.0
                    && s < spec.vehicle_speed_mps
                    && start_along > 0.0
                    && within(s, spec.overtaking_speed_mps)
            }
            C::Overtaken => {
                vr.abs() < EPS
                    && vd.abs() < EPS
                    && va > 0.0
                    && s > spec.vehicle_speed_mps
                    && start_along < 0.0
                    && within(s, spec.overtaken_speed_mps)
            }
            C::StaticOnTrack | C::StaticBesideTrack => s == 0.0,
            C::Random => within(s, spec.random_speed_mps),
            C::Multiple => false,
        };
        assert!(ok, "{what}: velocity ({va}, {vr}, {vd}) in the leg frame");
    }

    #[test]
    fn geometry_per_class() {
        for spec in [default_spec(11 * 2 * 10), custom_spec()] {
            let encounters = generate(&spec, 2026);
            let mut beside_sides = [0, 0];
            for e in &encounters {
                if e.class != EncounterClass::Multiple {
                    assert_eq!(e.obstacles.len(), 1);
                    let o = &e.obstacles[0];
                    assert_eq!(o.class, e.class);
                    assert!(within(o.meeting_time_s, spec.meeting_time_s), "{o:?}");
                    if o.class == EncounterClass::StaticBesideTrack {
                        let (_, lateral, _) =
                            in_leg(e, Vector3::from(o.position_m) - Vector3::from(e.start_m));
                        beside_sides[usize::from(lateral > 0.0)] += 1;
                    }
                }
                for o in &e.obstacles {
                    check_obstacle(&spec, e, o);
                }
            }
            // Static obstacles beside the track are put on both sides.
            assert!(
                beside_sides.iter().all(|n| *n > 0),
                "sides {beside_sides:?}"
            );
        }
    }

    #[test]
    fn multiple_encounters() {
        for spec in [
            EncounterSpec {
                classes: vec![EncounterClass::Multiple],
                count: 60,
                ..EncounterSpec::default()
            },
            EncounterSpec {
                classes: vec![EncounterClass::Multiple],
                count: 60,
                ..custom_spec()
            },
            EncounterSpec {
                classes: vec![EncounterClass::Multiple],
                count: 10,
                multiple_count: [5, 5],
                ..custom_spec()
            },
        ] {
            let [lo, hi] = spec.multiple_count;
            let mut counts = vec![0; hi + 1];
            for e in generate(&spec, 9) {
                assert_eq!(e.class, EncounterClass::Multiple);
                let n = e.obstacles.len();
                assert!((lo..=hi).contains(&n), "{n} obstacles, not in {lo}..={hi}");
                counts[n] += 1;
                let first = e.obstacles[0].meeting_time_s;
                assert!(within(first, spec.meeting_time_s), "first meeting {first}");
                for o in &e.obstacles {
                    assert!(EncounterClass::MOVING.contains(&o.class), "{:?}", o.class);
                    let tm = o.meeting_time_s;
                    let spread_ok = (tm - first).abs() <= spec.multiple_spread_s + EPS;
                    let clamped = tm == spec.meeting_time_s[0];
                    assert!(spread_ok || clamped, "meeting {tm}, first {first}");
                    assert!(
                        tm >= spec.meeting_time_s[0],
                        "meeting {tm} before the range"
                    );
                    check_obstacle(&spec, &e, o);
                }
            }
            assert!(counts[lo] > 0 && counts[hi] > 0, "counts {counts:?}");
        }
    }

    /// An obstacle's start and arrival distances, recomputed: (from the vehicle's start, from
    /// the last waypoint when the vehicle would arrive there).
    fn start_and_goal_distance(
        spec: &EncounterSpec,
        e: &Encounter,
        o: &ObstacleStart,
    ) -> (f64, f64) {
        let length: f64 = e
            .waypoints_m
            .windows(2)
            .map(|w| (Vector3::from(w[1]) - Vector3::from(w[0])).norm())
            .sum();
        let arrival_s = length / spec.vehicle_speed_mps;
        let p = Vector3::from(o.position_m);
        let v = Vector3::from(o.velocity_mps);
        let goal = Vector3::from(*e.waypoints_m.last().unwrap());
        (
            (p - Vector3::from(e.start_m)).norm(),
            (p + v * arrival_s - goal).norm(),
        )
    }

    #[test]
    fn rejection_keeps_start_and_goal_free() {
        for (spec, seed) in [
            (default_spec(330), 1),
            (default_spec(110), 77),
            (custom_spec(), 5),
        ] {
            let least_goal = spec.radius_m + VEHICLE_CIRCLE_M + spec.goal_clearance_m;
            assert_eq!(VEHICLE_CIRCLE_M, 20.0);
            for e in generate(&spec, seed) {
                for o in &e.obstacles {
                    let (start, goal) = start_and_goal_distance(&spec, &e, o);
                    assert!(
                        start >= spec.min_start_separation_m,
                        "{}: starts {start} m away",
                        e.index
                    );
                    assert!(goal >= least_goal, "{}: {goal} m from the goal", e.index);
                }
            }
        }
        // Not vacuous: raw draws of some classes do break the rules, often.
        let spec = EncounterSpec::default();
        let e = generate_one(
            &EncounterSpec {
                classes: vec![EncounterClass::Overtaken],
                ..spec.clone()
            },
            0,
            0,
        );
        let a = Vector3::from(e.waypoints_m[0]);
        let b = Vector3::from(e.waypoints_m[1]);
        let mut rng = SplitMix64::new(1);
        let broken = (0..100)
            .filter(|_| {
                draw(
                    &spec,
                    EncounterClass::Overtaken,
                    &mut rng,
                    &a,
                    frame(&a, &b),
                )
                .iter()
                .any(|o| start_and_goal_distance(&spec, &e, o).0 < spec.min_start_separation_m)
            })
            .count();
        assert!(
            broken > 50,
            "only {broken} of 100 raw draws start too close"
        );
    }

    #[test]
    fn validate_names_the_key() {
        type Change = fn(&mut EncounterSpec);
        let cases: &[(Change, Option<&str>)] = &[
            (|_| {}, None),
            (|s| s.count = 0, Some("count")),
            (|s| s.classes.clear(), Some("classes")),
            (|s| s.tracks.clear(), Some("tracks")),
            (
                |s| s.tracks[1].waypoints_m.truncate(1),
                Some("tracks[1].waypoints_m"),
            ),
            (
                |s| s.tracks[0].waypoints_m[1][2] = f64::NAN,
                Some("tracks[0].waypoints_m"),
            ),
            (
                |s| s.tracks[0].waypoints_m[1] = [100.5, -100.0, 100.0],
                Some("tracks[0].waypoints_m"),
            ),
            (|s| s.vehicle_speed_mps = 0.0, Some("vehicle_speed_mps")),
            (|s| s.vehicle_speed_mps = -3.0, Some("vehicle_speed_mps")),
            (|s| s.radius_m = -1.0, Some("radius_m")),
            (|s| s.radius_m = f64::INFINITY, Some("radius_m")),
            (|s| s.multiple_spread_s = -1.0, Some("multiple_spread_s")),
            (
                |s| s.min_start_separation_m = f64::NAN,
                Some("min_start_separation_m"),
            ),
            (|s| s.goal_clearance_m = -0.1, Some("goal_clearance_m")),
            (|s| s.meeting_time_s = [130.0, 50.0], Some("meeting_time_s")),
            (|s| s.meeting_time_s = [-1.0, 50.0], Some("meeting_time_s")),
            (|s| s.offset_m = [5.0, -5.0], Some("offset_m")),
            (|s| s.offset_m = [-30.0, -10.0], None),
            (
                |s| s.head_on_speed_mps = [-0.5, 1.0],
                Some("head_on_speed_mps"),
            ),
            (
                |s| s.crossing_speed_mps = [2.0, 1.0],
                Some("crossing_speed_mps"),
            ),
            (
                |s| s.crossing_angle_deg = [f64::NAN, 90.0],
                Some("crossing_angle_deg"),
            ),
            (
                |s| s.vertical_crossing_angle_deg = [60.0, 30.0],
                Some("vertical_crossing_angle_deg"),
            ),
            (
                |s| s.overtaking_speed_mps = [-1.0, 1.0],
                Some("overtaking_speed_mps"),
            ),
            (
                |s| s.overtaken_speed_mps = [5.0, 4.0],
                Some("overtaken_speed_mps"),
            ),
            (
                |s| s.random_speed_mps = [-1.0, 1.0],
                Some("random_speed_mps"),
            ),
            (
                |s| s.static_on_track_offset_m = [1.0, -1.0],
                Some("static_on_track_offset_m"),
            ),
            (|s| s.static_on_track_offset_m = [-10.0, -5.0], None),
            (
                |s| s.static_beside_offset_m = [100.0, 50.0],
                Some("static_beside_offset_m"),
            ),
            (|s| s.multiple_count = [0, 2], Some("multiple_count")),
            (|s| s.multiple_count = [3, 2], Some("multiple_count")),
            (|s| s.multiple_count = [1, 17], Some("multiple_count")),
            (|s| s.multiple_count = [1, 16], None),
            (|s| s.multiple_count = [16, 16], None),
        ];
        for (i, (change, key)) in cases.iter().enumerate() {
            let mut spec = EncounterSpec::default();
            change(&mut spec);
            let got = spec.validate();
            assert_eq!(
                got.as_ref().err().map(|(k, _)| k.as_str()),
                *key,
                "case {i}: {got:?}"
            );
            if let Err((_, message)) = got {
                assert!(!message.is_empty(), "case {i}");
            }
        }
    }
}
