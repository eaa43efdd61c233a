//! The 3D scene of a run for Foxglove, computed from the samples the logger receives: a pure
//! function of its [`SceneConfig`] and the samples, no IO.
//!
//! Frames: `world` is Foxglove's display frame with z up (x east, y north, z up); `ned` is the
//! stack's frame (x north, y east, z down), a child of `world` rotated by 180 degrees about the
//! north-east diagonal; `vehicle` is the body frame (x forward, y starboard, z down), a child
//! of `ned`. Every entity is drawn in `ned` with the samples' own coordinates.

use crate::foxglove::{
    ArrowPrimitive, Color, FoxgloveTime, FrameTransform, KeyValuePair, LinePrimitive, LineType,
    Point3, Pose, PoseInFrame, Quaternion, SceneEntity, SceneUpdate, SpherePrimitive,
    TextPrimitive, Vector3,
};
use crate::time::TimeBase;
use auv_vocabulary::check;
use ipc_types::{track_status, Guidance, Header, NavState, ObstacleTracks, ObstacleTruth};
use serde::{Deserialize, Serialize};
use std::any::Any;
use std::collections::BTreeMap;

/// The topic of the scene's `foxglove.SceneUpdate` messages.
pub const SCENE_TOPIC: &str = "auv/scene";
/// The topic of the scene's `foxglove.FrameTransform` messages (world to ned, ned to vehicle).
pub const TRANSFORM_TOPIC: &str = "auv/scene/transform";
/// The topic of the vehicle's `foxglove.PoseInFrame` in `ned`.
pub const POSE_TOPIC: &str = "auv/scene/pose";
/// Foxglove's display frame, z up.
pub const WORLD_FRAME: &str = "world";
/// The stack's NED frame.
pub const NED_FRAME: &str = "ned";
/// The vehicle's body frame.
pub const VEHICLE_FRAME: &str = "vehicle";
/// How the frames relate, as the log's metadata states it.
pub const FRAMES_NOTE: &str = "world: display frame, z up (x east, y north); ned: the stack's \
     frame (x north, y east, z down), child of world; vehicle: body frame (x forward, y \
     starboard, z down), child of ned. Scene entities are drawn in ned.";

/// What the scene needs beyond the samples: the launch file's geometry and the throttle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneConfig {
    /// The run's control period, s.
    pub control_period_s: f64,
    /// Simulation time between two scene updates, s.
    #[serde(default = "SceneConfig::default_update_period_s")]
    pub update_period_s: f64,
    /// Simulation time between two updates of the trail and the track line, s.
    #[serde(default = "SceneConfig::default_trail_period_s")]
    pub trail_period_s: f64,
    /// Most points the trail keeps; beyond it every other point is dropped.
    #[serde(default = "SceneConfig::default_trail_max_points")]
    pub trail_max_points: usize,
    /// Length of the arrow of a unit force, m.
    #[serde(default = "SceneConfig::default_force_arrow_m")]
    pub force_arrow_m: f64,
    /// The mission's waypoints, NED, m.
    pub waypoints_m: Vec<[f64; 3]>,
    /// Radius around a waypoint that counts as reached, m.
    pub acceptance_radius_m: f64,
    /// The vehicle's circle, m.
    pub vehicle_radius_m: f64,
    /// The planner's avoidance sphere around the vehicle, m.
    pub avoidance_radius_m: f64,
}

impl SceneConfig {
    /// 10 Hz of simulation time.
    pub const DEFAULT_UPDATE_PERIOD_S: f64 = 0.1;
    pub const DEFAULT_TRAIL_PERIOD_S: f64 = 1.0;
    pub const DEFAULT_TRAIL_MAX_POINTS: usize = 256;
    pub const DEFAULT_FORCE_ARROW_M: f64 = 30.0;

    fn default_update_period_s() -> f64 {
        Self::DEFAULT_UPDATE_PERIOD_S
    }
    fn default_trail_period_s() -> f64 {
        Self::DEFAULT_TRAIL_PERIOD_S
    }
    fn default_trail_max_points() -> usize {
        Self::DEFAULT_TRAIL_MAX_POINTS
    }
    fn default_force_arrow_m() -> f64 {
        Self::DEFAULT_FORCE_ARROW_M
    }

    /// A configuration with the default throttle and arrow scale.
    pub fn new(
        control_period_s: f64,
        waypoints_m: Vec<[f64; 3]>,
        acceptance_radius_m: f64,
        vehicle_radius_m: f64,
        avoidance_radius_m: f64,
    ) -> SceneConfig {
        SceneConfig {
            control_period_s,
            update_period_s: Self::DEFAULT_UPDATE_PERIOD_S,
            trail_period_s: Self::DEFAULT_TRAIL_PERIOD_S,
            trail_max_points: Self::DEFAULT_TRAIL_MAX_POINTS,
            force_arrow_m: Self::DEFAULT_FORCE_ARROW_M,
            waypoints_m,
            acceptance_radius_m,
            vehicle_radius_m,
            avoidance_radius_m,
        }
    }
}

/// A refused [`SceneConfig`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("scene: {key} must be {what}, not {value}")]
pub struct SceneError {
    pub key: &'static str,
    pub what: &'static str,
    pub value: String,
}

/// What one scene update writes: a `foxglove.SceneUpdate`, the two frame transforms and the
/// vehicle's pose, all at `log_time_ns` (the log time of the navigation sample of the cycle they show).
#[derive(Debug, Clone, PartialEq)]
pub struct SceneFrame {
    pub cycle: u64,
    pub log_time_ns: u64,
    pub update: SceneUpdate,
    pub transforms: Vec<FrameTransform>,
    pub pose: PoseInFrame,
}

/// The samples of one scene cycle gathered so far.
#[derive(Debug, Default, Clone)]
struct Gathered {
    nav: Option<NavState>,
    truth: Option<ObstacleTruth>,
    tracks: Option<ObstacleTracks>,
    guidance: Option<Guidance>,
}

impl Gathered {
    fn complete(&self) -> bool {
        self.nav.is_some()
            && self.truth.is_some()
            && self.tracks.is_some()
            && self.guidance.is_some()
    }
}

/// Scene cycles that may wait for their samples at once; an older one is drawn with what it has.
const MAX_WAITING_CYCLES: usize = 64;

/// Builds the scene: feed it every sample ([`Scene::nav`], [`Scene::truth`], [`Scene::tracks`],
/// [`Scene::guidance`]) in any order, then take the updates that are ready ([`Scene::ready`],
/// and [`Scene::finish`] at the end). Only every `update_period_s` of simulation time is drawn,
/// each from the samples of that one cycle.
#[derive(Debug)]
pub struct Scene {
    config: SceneConfig,
    every: u64,
    trail_every: u64,
    waiting: BTreeMap<u64, Gathered>,
    trail: Vec<[f64; 3]>,
    time: TimeBase,
}

/// The rotation of `ned` in `world` (z up): 180 degrees about the north-east diagonal, so
/// (north, east, down) becomes (east, north, up).
pub const NED_IN_WORLD: Quaternion = Quaternion {
    x: std::f64::consts::FRAC_1_SQRT_2,
    y: std::f64::consts::FRAC_1_SQRT_2,
    z: 0.0,
    w: 0.0,
};

/// The orientation of Euler angles (roll, pitch, yaw; zyx), rad.
pub fn quaternion_from_euler([roll, pitch, yaw]: [f64; 3]) -> Quaternion {
    let (sr, cr) = (roll / 2.0).sin_cos();
    let (sp, cp) = (pitch / 2.0).sin_cos();
    let (sy, cy) = (yaw / 2.0).sin_cos();
    Quaternion {
        x: sr * cp * cy - cr * sp * sy,
        y: cr * sp * cy + sr * cp * sy,
        z: cr * cp * sy - sr * sp * cy,
        w: cr * cp * cy + sr * sp * sy,
    }
}

/// The rotation that turns the +x axis into the direction of `v` (a Foxglove arrow points along
/// +x); `None` for a zero or non-finite vector.
pub fn quaternion_from_x_to(v: [f64; 3]) -> Option<Quaternion> {
    let norm = v.iter().map(|c| c * c).sum::<f64>().sqrt();
    if !(norm.is_finite() && norm > 0.0) {
        return None;
    }
    let d = v.map(|c| c / norm);
    // Half-way quaternion: (1 + x . d, x cross d), normalised.
    let (w, x, y, z) = (1.0 + d[0], 0.0, -d[2], d[1]);
    let n = (w * w + x * x + y * y + z * z).sqrt();
    if n < 1e-9 {
        // Opposite to +x: half a turn about z.
        return Some(Quaternion {
            x: 0.0,
            y: 0.0,
            z: 1.0,
            w: 0.0,
        });
    }
    Some(Quaternion {
        x: x / n,
        y: y / n,
        z: z / n,
        w: w / n,
    })
}

const fn rgba(r: f64, g: f64, b: f64, a: f64) -> Color {
    Color { r, g, b, a }
}

/// The scene's palette.
const VEHICLE_COLOR: Color = rgba(1.0, 0.85, 0.1, 1.0);
const AVOIDANCE_COLOR: Color = rgba(0.2, 0.6, 1.0, 0.12);
const TRAIL_COLOR: Color = rgba(1.0, 0.85, 0.1, 0.9);
const TRACK_LINE_COLOR: Color = rgba(0.3, 1.0, 0.3, 0.9);
const WAYPOINT_COLOR: Color = rgba(0.3, 1.0, 0.3, 0.35);
const OBSTACLE_COLOR: Color = rgba(0.9, 0.2, 0.2, 0.5);
const TENTATIVE_COLOR: Color = rgba(0.7, 0.7, 0.7, 0.3);
const CONFIRMED_COLOR: Color = rgba(1.0, 0.55, 0.0, 0.35);
const COASTING_COLOR: Color = rgba(0.7, 0.3, 1.0, 0.3);
const ATTRACT_COLOR: Color = rgba(0.2, 0.9, 0.2, 1.0);
const TRACK_FORCE_COLOR: Color = rgba(0.2, 0.5, 1.0, 1.0);
const REPULSE_COLOR: Color = rgba(1.0, 0.2, 0.2, 1.0);
const RESULTANT_COLOR: Color = rgba(1.0, 1.0, 1.0, 1.0);
const TEXT_COLOR: Color = rgba(1.0, 1.0, 1.0, 1.0);
/// Line widths and label sizes, m.
const LINE_THICKNESS_M: f64 = 1.0;
const LABEL_SIZE_M: f64 = 8.0;
/// An arrow's shaft and head as shares of the vehicle's circle and of the arrow's length.
const SHAFT_DIAMETER_SHARE: f64 = 0.15;
const HEAD_DIAMETER_SHARE: f64 = 0.4;
const HEAD_LENGTH_SHARE: f64 = 0.2;

fn sphere(center: [f64; 3], radius_m: f64, color: Color) -> SpherePrimitive {
    SpherePrimitive {
        pose: Pose::at(center.into()),
        size: Vector3::from([2.0 * radius_m; 3]),
        color,
    }
}

fn label(at: [f64; 3], text: String) -> TextPrimitive {
    TextPrimitive {
        pose: Pose::at(at.into()),
        billboard: true,
        font_size: LABEL_SIZE_M,
        scale_invariant: false,
        color: TEXT_COLOR,
        text,
    }
}

fn line(points: &[[f64; 3]], color: Color) -> LinePrimitive {
    LinePrimitive {
        line_type: LineType::LineStrip,
        pose: Pose::at(Vector3::default()),
        thickness: LINE_THICKNESS_M,
        scale_invariant: false,
        points: points.iter().map(|p| Point3::from(*p)).collect(),
        color,
        colors: Vec::new(),
        indices: Vec::new(),
    }
}

fn meta(key: &str, value: impl ToString) -> KeyValuePair {
    KeyValuePair {
        key: key.to_string(),
        value: value.to_string(),
    }
}

fn status_name(status: u32) -> &'static str {
    match status {
        track_status::TENTATIVE => "tentative",
        track_status::CONFIRMED => "confirmed",
        track_status::COASTING => "coasting",
        _ => "unknown",
    }
}

fn status_color(status: u32) -> Color {
    match status {
        track_status::CONFIRMED => CONFIRMED_COLOR,
        track_status::COASTING => COASTING_COLOR,
        _ => TENTATIVE_COLOR,
    }
}

/// A positive, finite number (the shared [`check::positive`]); refused as the scene says it.
fn positive(key: &'static str, value: f64) -> Result<(), SceneError> {
    check::positive(key, value).map_err(|_| SceneError {
        key,
        what: "a positive number",
        value: value.to_string(),
    })
}

impl Scene {
    /// Validates `config` and starts an empty scene whose updates are stamped on `time`.
    pub fn new(config: SceneConfig, time: TimeBase) -> Result<Scene, SceneError> {
        positive("control_period_s", config.control_period_s)?;
        positive("update_period_s", config.update_period_s)?;
        positive("trail_period_s", config.trail_period_s)?;
        positive("force_arrow_m", config.force_arrow_m)?;
        positive("avoidance_radius_m", config.avoidance_radius_m)?;
        positive("vehicle_radius_m", config.vehicle_radius_m)?;
        positive("acceptance_radius_m", config.acceptance_radius_m)?;
        if config.trail_max_points < 2 {
            return Err(SceneError {
                key: "trail_max_points",
                what: "at least 2",
                value: config.trail_max_points.to_string(),
            });
        }
        if config.waypoints_m.iter().flatten().any(|c| !c.is_finite()) {
            return Err(SceneError {
                key: "waypoints_m",
                what: "finite",
                value: format!("{:?}", config.waypoints_m),
            });
        }
        let cycles = |period_s: f64| ((period_s / config.control_period_s).round() as u64).max(1);
        let every = cycles(config.update_period_s);
        // The trail is drawn on scene cycles only.
        let trail_every = cycles(config.trail_period_s).div_ceil(every) * every;
        Ok(Scene {
            every,
            trail_every,
            waiting: BTreeMap::new(),
            trail: Vec::new(),
            config,
            time,
        })
    }

    /// Whether cycle `k` is drawn.
    pub fn draws(&self, cycle: u64) -> bool {
        cycle.is_multiple_of(self.every)
    }

    fn slot(&mut self, header: &Header) -> Option<&mut Gathered> {
        if !self.draws(header.cycle) {
            return None;
        }
        Some(self.waiting.entry(header.cycle).or_default())
    }

    pub fn nav(&mut self, sample: &NavState) {
        if let Some(slot) = self.slot(&sample.header) {
            slot.nav = Some(*sample);
        }
    }

    pub fn truth(&mut self, sample: &ObstacleTruth) {
        if let Some(slot) = self.slot(&sample.header) {
            slot.truth = Some(*sample);
        }
    }

    pub fn tracks(&mut self, sample: &ObstacleTracks) {
        if let Some(slot) = self.slot(&sample.header) {
            slot.tracks = Some(*sample);
        }
    }

    pub fn guidance(&mut self, sample: &Guidance) {
        if let Some(slot) = self.slot(&sample.header) {
            slot.guidance = Some(*sample);
        }
    }

    /// The updates that are ready, oldest first: every cycle whose samples are all in, and any
    /// older cycle (drawn with what it has: a stage may have dropped its output).
    pub fn ready(&mut self) -> Vec<SceneFrame> {
        let newest_complete = self
            .waiting
            .iter()
            .rev()
            .find(|(_, g)| g.complete())
            .map(|(k, _)| *k);
        let overflow = self.waiting.len().saturating_sub(MAX_WAITING_CYCLES);
        let oldest_kept = self.waiting.keys().nth(overflow).copied();
        let due: Vec<u64> = self
            .waiting
            .keys()
            .copied()
            .filter(|k| {
                newest_complete.is_some_and(|n| *k <= n) || oldest_kept.is_some_and(|o| *k < o)
            })
            .collect();
        self.draw(due)
    }

    /// Everything still waiting, drawn with what it has (the end of the log).
    pub fn finish(&mut self) -> Vec<SceneFrame> {
        let all: Vec<u64> = self.waiting.keys().copied().collect();
        self.draw(all)
    }

    fn draw(&mut self, cycles: Vec<u64>) -> Vec<SceneFrame> {
        cycles
            .into_iter()
            .filter_map(|k| {
                let gathered = self.waiting.remove(&k)?;
                self.frame(k, &gathered)
            })
            .collect()
    }

    /// The trail with `position` added, at most `trail_max_points` long.
    fn extend_trail(&mut self, position: [f64; 3]) {
        if self.trail.len() >= self.config.trail_max_points {
            // Every other point goes; the first stays, so the trail still starts at the start.
            let mut i = 0;
            self.trail.retain(|_| {
                i += 1;
                i % 2 == 1
            });
        }
        self.trail.push(position);
    }

    /// One update; cycles without a navigation sample are not drawn.
    fn frame(&mut self, cycle: u64, g: &Gathered) -> Option<SceneFrame> {
        let nav = g.nav?;
        let log_time_ns = self.time.log_time_ns(&nav.header);
        let t = FoxgloveTime::from_ns(log_time_ns);
        let position = nav.position_m;
        let orientation = quaternion_from_euler(nav.euler_rad);
        self.extend_trail(position);
        let mut entities = Vec::new();

        let mut vehicle = SceneEntity::new(t, NED_FRAME, "vehicle");
        vehicle.spheres.push(sphere(
            position,
            self.config.vehicle_radius_m,
            VEHICLE_COLOR,
        ));
        vehicle.spheres.push(sphere(
            position,
            self.config.avoidance_radius_m,
            AVOIDANCE_COLOR,
        ));
        vehicle.metadata.push(meta("cycle", cycle));
        vehicle
            .metadata
            .push(meta("sim_time_s", nav.header.sim_time_s));
        entities.push(vehicle);

        if cycle.is_multiple_of(self.trail_every) {
            let mut trail = SceneEntity::new(t, NED_FRAME, "trail");
            trail.lines.push(line(&self.trail, TRAIL_COLOR));
            entities.push(trail);
            let mut track = SceneEntity::new(t, NED_FRAME, "track");
            track
                .lines
                .push(line(&self.config.waypoints_m, TRACK_LINE_COLOR));
            for (i, w) in self.config.waypoints_m.iter().enumerate() {
                track
                    .spheres
                    .push(sphere(*w, self.config.acceptance_radius_m, WAYPOINT_COLOR));
                track.texts.push(label(*w, format!("waypoint {i}")));
            }
            entities.push(track);
        }

        if let Some(truth) = &g.truth {
            let mut obstacles = SceneEntity::new(t, NED_FRAME, "obstacles");
            for o in truth.active() {
                obstacles
                    .spheres
                    .push(sphere(o.position_m, o.radius_m, OBSTACLE_COLOR));
                obstacles
                    .texts
                    .push(label(o.position_m, format!("obstacle {}", o.id)));
            }
            obstacles.metadata.push(meta("count", truth.count));
            entities.push(obstacles);
        }

        if let Some(tracks) = &g.tracks {
            let mut estimates = SceneEntity::new(t, NED_FRAME, "tracks");
            for track in tracks.active() {
                estimates.spheres.push(sphere(
                    track.position_m,
                    track.radius_m,
                    status_color(track.status),
                ));
                estimates.texts.push(label(
                    track.position_m,
                    format!("track {} ({})", track.id, status_name(track.status)),
                ));
            }
            estimates.metadata.push(meta("count", tracks.count));
            entities.push(estimates);
        }

        if let Some(guidance) = &g.guidance {
            let mut forces = SceneEntity::new(t, NED_FRAME, "forces");
            for (name, force, color) in [
                ("attract", guidance.force_attract, ATTRACT_COLOR),
                ("track", guidance.force_track, TRACK_FORCE_COLOR),
                ("repulse", guidance.force_repulse, REPULSE_COLOR),
                ("resultant", guidance.resultant, RESULTANT_COLOR),
            ] {
                let magnitude = force.iter().map(|c| c * c).sum::<f64>().sqrt();
                forces.metadata.push(meta(name, magnitude));
                let Some(direction) = quaternion_from_x_to(force) else {
                    continue;
                };
                let length = magnitude * self.config.force_arrow_m;
                forces.arrows.push(ArrowPrimitive {
                    pose: Pose {
                        position: position.into(),
                        orientation: direction,
                    },
                    shaft_length: length * (1.0 - HEAD_LENGTH_SHARE),
                    shaft_diameter: SHAFT_DIAMETER_SHARE * self.config.vehicle_radius_m,
                    head_length: length * HEAD_LENGTH_SHARE,
                    head_diameter: HEAD_DIAMETER_SHARE * self.config.vehicle_radius_m,
                    color,
                });
            }
            entities.push(forces);
        }

        let transforms = vec![
            FrameTransform {
                timestamp: t,
                parent_frame_id: WORLD_FRAME.to_string(),
                child_frame_id: NED_FRAME.to_string(),
                translation: Vector3::default(),
                rotation: NED_IN_WORLD,
            },
            FrameTransform {
                timestamp: t,
                parent_frame_id: NED_FRAME.to_string(),
                child_frame_id: VEHICLE_FRAME.to_string(),
                translation: position.into(),
                rotation: orientation,
            },
        ];
        let pose = PoseInFrame {
            timestamp: t,
            frame_id: NED_FRAME.to_string(),
            pose: Pose {
                position: position.into(),
                orientation,
            },
        };
        Some(SceneFrame {
            cycle,
            log_time_ns,
            update: SceneUpdate {
                deletions: Vec::new(),
                entities,
            },
            transforms,
            pose,
        })
    }
}

impl Scene {
    /// Hands any topic's sample to the scene, which takes what it draws from (the navigation
    /// state, the truth, the tracks and the guidance) and ignores the rest, so the logger can
    /// feed it every topic it writes without knowing which.
    pub fn feed<T: ipc_types::Topic>(&mut self, sample: &T) {
        let sample: &dyn Any = sample;
        if let Some(nav) = sample.downcast_ref::<NavState>() {
            self.nav(nav);
        } else if let Some(truth) = sample.downcast_ref::<ObstacleTruth>() {
            self.truth(truth);
        } else if let Some(tracks) = sample.downcast_ref::<ObstacleTracks>() {
            self.tracks(tracks);
        } else if let Some(guidance) = sample.downcast_ref::<Guidance>() {
            self.guidance(guidance);
        }
    }
}

#[cfg(test)]
mod tests;
