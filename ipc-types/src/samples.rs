//! The samples: every struct that crosses a process boundary, and the codes their fields
//! carry (track status, algorithm, mission status, layer bits, end reasons, timing and actuator
//! flags, event kinds).

use crate::json::{no_limit_as_null, stamp_as_text, StampText};
use crate::{ProcessKind, MAX_OBSTACLES};
#[cfg(feature = "shm")]
use iceoryx2::prelude::ZeroCopySend;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// Starts every sample.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[repr(C)]
#[cfg_attr(feature = "shm", derive(ZeroCopySend), type_name("auv.Header.v1"))]
pub struct Header {
    /// Control cycle `k`, counted from 0 at the start of the mission.
    pub cycle: u64,
    /// Simulation time at the start of cycle `k`, s (`k * control_period_s`).
    pub sim_time_s: f64,
    /// When the sample was published, ns of CLOCK_MONOTONIC; stamped by the runtime on send.
    /// The only field that differs between two lockstep runs of one launch file. Logged as a
    /// decimal string (see [`StampText`]).
    #[serde(with = "stamp_as_text")]
    #[schemars(with = "StampText")]
    pub publish_ns: u64,
}

impl Header {
    pub const fn new(cycle: u64, sim_time_s: f64) -> Self {
        Header {
            cycle,
            sim_time_s,
            publish_ns: 0,
        }
    }
}

/// The vehicle's state at the start of cycle `k`, published by the plant.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[repr(C)]
#[cfg_attr(feature = "shm", derive(ZeroCopySend), type_name("auv.NavState.v1"))]
pub struct NavState {
    pub header: Header,
    /// Position in NED, m.
    pub position_m: [f64; 3],
    /// Euler angles (roll phi, pitch theta, yaw psi), rad; pitch positive nose up, yaw from north
    /// toward east.
    pub euler_rad: [f64; 3],
    /// Body-frame velocity (surge u, sway v, heave w), m/s.
    pub velocity_body_mps: [f64; 3],
    /// World-frame (NED) velocity, m/s.
    pub velocity_ned_mps: [f64; 3],
    /// Body-frame angular rates (p, q, r), rad/s.
    pub rates_body_radps: [f64; 3],
    /// Actual rudder angle, rad (the plant's sign convention, see `auv-plant`).
    pub rudder_rad: f64,
    /// Actual stern-plane angle, rad.
    pub stern_rad: f64,
    /// Propeller speed, rad/s.
    pub propeller_radps: f64,
}

/// One sphere of the simulated world.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[repr(C)]
#[cfg_attr(feature = "shm", derive(ZeroCopySend), type_name("auv.Obstacle.v1"))]
pub struct Obstacle {
    /// Identifier from the launch file.
    pub id: u32,
    pub _reserved: u32,
    /// Centre in NED, m.
    pub position_m: [f64; 3],
    /// Velocity in NED, m/s.
    pub velocity_mps: [f64; 3],
    /// Radius of the obstacle's sphere, m.
    pub radius_m: f64,
}

/// Ground truth of every obstacle at the start of cycle `k`, published by the plant. Only the
/// sonar reads it; the planner never does.
#[derive(Debug, Clone, Copy, Default, PartialEq, JsonSchema)]
#[repr(C)]
#[cfg_attr(
    feature = "shm",
    derive(ZeroCopySend),
    type_name("auv.ObstacleTruth.v1")
)]
pub struct ObstacleTruth {
    pub header: Header,
    /// Number of valid entries at the front of `obstacles`.
    pub count: u32,
    #[schemars(skip)]
    pub _reserved: u32,
    /// Logged: the valid entries only.
    #[schemars(with = "Vec<Obstacle>", length(max = 16))]
    pub obstacles: [Obstacle; MAX_OBSTACLES],
}

impl ObstacleTruth {
    /// The valid entries.
    pub fn active(&self) -> &[Obstacle] {
        &self.obstacles[..(self.count as usize).min(MAX_OBSTACLES)]
    }
}

/// Track status codes of [`Track::status`].
pub mod track_status {
    /// Seen but not yet confirmed.
    pub const TENTATIVE: u32 = 0;
    /// Confirmed: the planner acts on it.
    pub const CONFIRMED: u32 = 1;
    /// Not seen lately; predicted only.
    pub const COASTING: u32 = 2;
}

/// One obstacle estimate.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[repr(C)]
#[cfg_attr(feature = "shm", derive(ZeroCopySend), type_name("auv.Track.v1"))]
pub struct Track {
    /// Track identifier, stable while the track lives.
    pub id: u32,
    /// One of [`track_status`].
    pub status: u32,
    /// Estimated centre in NED, m.
    pub position_m: [f64; 3],
    /// Estimated velocity in NED, m/s.
    pub velocity_mps: [f64; 3],
    /// Radius of the obstacle's sphere, m.
    pub radius_m: f64,
    /// Time since the track was created, s.
    pub age_s: f64,
    /// Covariance of (x, y, z, vx, vy, vz), row-major, m^2, m^2/s and m^2/s^2.
    pub covariance: [[f64; 6]; 6],
}

/// The obstacle estimates of cycle `k`, published by the sonar; the planner's only view of
/// obstacles.
#[derive(Debug, Clone, Copy, Default, PartialEq, JsonSchema)]
#[repr(C)]
#[cfg_attr(
    feature = "shm",
    derive(ZeroCopySend),
    type_name("auv.ObstacleTracks.v1")
)]
pub struct ObstacleTracks {
    pub header: Header,
    /// Number of valid entries at the front of `tracks`.
    pub count: u32,
    #[schemars(skip)]
    pub _reserved: u32,
    /// Logged: the valid entries only.
    #[schemars(with = "Vec<Track>", length(max = 16))]
    pub tracks: [Track; MAX_OBSTACLES],
}

impl ObstacleTracks {
    /// The valid entries.
    pub fn active(&self) -> &[Track] {
        &self.tracks[..(self.count as usize).min(MAX_OBSTACLES)]
    }
}

/// Guidance algorithm codes of [`Guidance::algorithm`].
pub mod algorithm {
    /// The paper's baseline virtual force field (optionally with a constant track force).
    pub const VFF: u32 = 0;
    /// The paper's fuzzy modified virtual force field.
    pub const MVFF: u32 = 1;
}

/// Mission status codes of [`Guidance::status`] and [`FinCommand::status`].
pub mod mission_status {
    pub const RUNNING: u32 = 0;
    /// The last waypoint was reached; the plant ends the run on this cycle.
    pub const COMPLETE: u32 = 1;
    /// The planner gave up on a waypoint it kept missing; the plant ends the run on this
    /// cycle.
    pub const MISSED: u32 = 2;
}

/// Bits of [`crate::Guidance::layers`]: the layers that changed this cycle's commands.
pub mod layer_bits {
    /// The guard replaced the proposed direction by a safe one.
    pub const GUARD: u32 = 1;
    /// The guard found no safe direction and flew the one with the largest miss distance.
    pub const GUARD_NO_SAFE: u32 = 2;
    /// The track layer set the pitch (vertical line of sight).
    pub const TRACK_VERTICAL: u32 = 4;
    /// The track layer set the heading (horizontal line of sight).
    pub const TRACK_HORIZONTAL: u32 = 8;
    /// The planner flies a re-approach to a missed waypoint.
    pub const REAPPROACH: u32 = 16;
}

/// The planner's output for cycle `k`: the commands and why.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[repr(C)]
#[cfg_attr(feature = "shm", derive(ZeroCopySend), type_name("auv.Guidance.v2"))]
pub struct Guidance {
    pub header: Header,
    /// One of [`algorithm`].
    pub algorithm: u32,
    /// One of [`mission_status`].
    pub status: u32,
    /// Index of the waypoint the vehicle is heading for.
    pub target_waypoint: u32,
    /// Number of valid entries in `gamma` and `gamma_track_ids`.
    pub obstacle_count: u32,
    /// Heading command psi_d, rad.
    pub heading_cmd_rad: f64,
    /// Pitch command theta_d, rad, positive nose up.
    pub pitch_cmd_rad: f64,
    /// Magnitude alpha of the attractive force F_a, horizontal and vertical plane (the paper
    /// infers each plane with its own scaling).
    pub alpha: [f64; 2],
    /// Magnitude beta of the track-keeping force F_p, horizontal and vertical plane.
    pub beta: [f64; 2],
    /// Magnitude gamma of the repulsive force of each obstacle in the avoidance sphere,
    /// horizontal plane.
    pub gamma_horizontal: [f64; MAX_OBSTACLES],
    /// The same, vertical plane.
    pub gamma_vertical: [f64; MAX_OBSTACLES],
    /// Track id of each `gamma` entry.
    pub gamma_track_ids: [u32; MAX_OBSTACLES],
    /// Distance from the vehicle's centre to each obstacle's centre, m (d_rel).
    pub obstacle_distance_m: [f64; MAX_OBSTACLES],
    /// F_a = alpha e_a in NED.
    pub force_attract: [f64; 3],
    /// F_p = beta e_p in NED.
    pub force_track: [f64; 3],
    /// Sum of the repulsive forces in NED.
    pub force_repulse: [f64; 3],
    /// Resultant R in NED.
    pub resultant: [f64; 3],
    /// Distance from the vehicle to the current track leg, m.
    pub cross_track_m: f64,
    /// Distance from the vehicle to the target waypoint, m.
    pub distance_to_waypoint_m: f64,
    /// Inputs the planner discarded this cycle (non-finite tracks).
    pub rejected_inputs: u32,
    /// The planner's extension layers that changed this cycle's commands (bits of
    /// [`layer_bits`]: 1 guard, 2 guard found no safe direction, 4 vertical line of sight, 8
    /// horizontal line of sight, 16 re-approach).
    pub layers: u32,
    /// How often the target waypoint has been missed so far.
    pub misses: u32,
    pub _reserved: u32,
}

/// The autopilot's fin demand for cycle `k`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[repr(C)]
#[cfg_attr(feature = "shm", derive(ZeroCopySend), type_name("auv.FinCommand.v1"))]
pub struct FinCommand {
    pub header: Header,
    /// Commanded rudder angle, rad (within the fin limit).
    pub rudder_cmd_rad: f64,
    /// Commanded stern-plane angle, rad.
    pub stern_cmd_rad: f64,
    /// Heading error the command acts on, rad.
    pub heading_error_rad: f64,
    /// Pitch error the command acts on, rad.
    pub pitch_error_rad: f64,
    /// The mission status of the guidance it answers, one of [`mission_status`].
    pub status: u32,
    pub _reserved: u32,
}

/// Why the plant ended the run, in [`StageTiming::end_reason`].
pub mod end_reason {
    /// The run goes on.
    pub const NONE: u32 = 0;
    /// The planner reported the last waypoint reached.
    pub const MISSION_COMPLETE: u32 = 1;
    /// The mission's time limit ran out.
    pub const TIME_LIMIT: u32 = 2;
    /// The supervisor aborted the mission; the vehicle is in its safe state.
    pub const ABORTED: u32 = 3;
    /// The planner gave up on a waypoint it kept missing.
    pub const WAYPOINT_MISSED: u32 = 4;
}

/// What one process did in cycle `k`, published by every process.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[repr(C)]
#[cfg_attr(feature = "shm", derive(ZeroCopySend), type_name("auv.StageTiming.v1"))]
pub struct StageTiming {
    pub header: Header,
    /// The [`ProcessKind`] discriminant of the emitting process.
    pub process: u32,
    /// One of [`end_reason`]; set by the plant on the last cycle.
    pub end_reason: u32,
    /// When the last input of the cycle was received, ns of CLOCK_MONOTONIC (logged as a
    /// decimal string, as every stamp).
    #[serde(with = "stamp_as_text")]
    #[schemars(with = "StampText")]
    pub input_received_ns: u64,
    /// When the output was sent, ns of CLOCK_MONOTONIC.
    #[serde(with = "stamp_as_text")]
    #[schemars(with = "StampText")]
    pub output_sent_ns: u64,
    /// Time spent computing (input received to output ready), ns.
    pub exec_ns: u64,
    /// When the first input of the cycle was published, ns of CLOCK_MONOTONIC (for transport
    /// latency: `input_received_ns - input_published_ns`).
    #[serde(with = "stamp_as_text")]
    #[schemars(with = "StampText")]
    pub input_published_ns: u64,
    /// Bits of [`timing_flags`].
    pub flags: u32,
    /// Cycles the process went past without computing them, just before this one: a late
    /// real-time stage goes on with the newest input; the logger, the navigation cycles it never
    /// received. 0 in lockstep. (Logs written before it was a field hold `_reserved`, always 0.)
    #[serde(default)]
    pub skipped: u32,
}

/// The plant's actuators at the start of cycle `k`: where the fins stand and the demand they
/// move toward (the fin command applied, saturated at the fin limit), the propeller shaft's
/// speed and the surge speed its loop holds. Published by the plant beside [`NavState`] for
/// whoever looks at the actuators (the log); no stage reads it.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[repr(C)]
#[cfg_attr(feature = "shm", derive(ZeroCopySend), type_name("auv.Actuators.v1"))]
pub struct Actuators {
    pub header: Header,
    /// Rudder angle, rad.
    pub rudder_rad: f64,
    /// Stern-plane angle, rad.
    pub stern_rad: f64,
    /// The rudder angle the fin moves toward, rad: the last fin command applied, saturated at
    /// the fin limit (0 before the first one).
    pub rudder_demand_rad: f64,
    /// The stern-plane angle the fin moves toward, rad, as `rudder_demand_rad`.
    pub stern_demand_rad: f64,
    /// Propeller shaft speed, rad/s.
    pub propeller_radps: f64,
    /// The surge speed the propeller's speed loop holds, m/s (0 in the safe state).
    pub speed_reference_mps: f64,
    /// Bits of [`actuator_flags`].
    pub flags: u32,
    pub _reserved: u32,
}

/// Bits of [`Actuators::flags`].
pub mod actuator_flags {
    /// The rudder demand is at the fin limit: the command asked for at least that much.
    pub const RUDDER_SATURATED: u32 = 1;
    /// The stern-plane demand is at the fin limit.
    pub const STERN_SATURATED: u32 = 2;
}

/// Bits of [`StageTiming::flags`].
pub mod timing_flags {
    /// The plant's fin command of this cycle missed its deadline; the plant applied the last
    /// good command.
    pub const FIN_MISSED: u32 = 1;
    /// No good fin command for longer than the hold timeout: the plant centred the fins.
    pub const FINS_CENTRED: u32 = 2;
    /// A stage's second input of this cycle was missing or invalid; it used the last good one.
    pub const INPUT_HELD: u32 = 4;
    /// The plant applied its safe state (the mission was aborted).
    pub const SAFE_STATE: u32 = 8;
    /// An injected fault dropped this process's output of the cycle.
    pub const OUTPUT_DROPPED: u32 = 16;
    /// An injected fault corrupted this process's output of the cycle.
    pub const OUTPUT_CORRUPTED: u32 = 32;
    /// An injected fault slowed this process down in this cycle.
    pub const SLOWED: u32 = 64;
}

/// Supervisor event kinds of [`SupervisorEvent::kind`].
pub mod event_kind {
    pub const RUN_STARTED: u32 = 0;
    pub const MISSION_COMPLETE: u32 = 1;
    pub const TIME_LIMIT: u32 = 2;
    pub const PROCESS_EXITED: u32 = 3;
    pub const RUN_ABORTED: u32 = 4;
    /// A stage's budget or the end-to-end deadline was missed; `value` is the time taken, s.
    pub const DEADLINE_MISS: u32 = 5;
    /// A process was started again after it died; `value` is its restart count.
    pub const PROCESS_RESTARTED: u32 = 6;
    /// A process reported no timing for too long.
    pub const PROCESS_HUNG: u32 = 7;
    /// A process published a sample that failed validation.
    pub const INVALID_OUTPUT: u32 = 8;
    /// A fault from the launch file's fault plan was injected.
    pub const FAULT_INJECTED: u32 = 9;
    /// A process reported that it did not publish its output.
    pub const OUTPUT_DROPPED: u32 = 10;
    /// The file of a killed logger was recovered into a finished one.
    pub const LOG_RECOVERED: u32 = 11;
    /// The planner gave up on a waypoint it kept missing; the run ends.
    pub const WAYPOINT_MISSED: u32 = 12;
    /// SIGINT or SIGTERM stopped the run; the log, summary and timing are finished as at any
    /// other end.
    pub const RUN_INTERRUPTED: u32 = 13;

    /// How serious an event of `kind` is.
    pub fn severity(kind: u32) -> super::Severity {
        use super::Severity::*;
        match kind {
            RUN_STARTED | MISSION_COMPLETE | PROCESS_RESTARTED | LOG_RECOVERED => Info,
            TIME_LIMIT | DEADLINE_MISS | FAULT_INJECTED | WAYPOINT_MISSED | RUN_INTERRUPTED => {
                Warning
            }
            PROCESS_EXITED | PROCESS_HUNG | INVALID_OUTPUT | OUTPUT_DROPPED => Error,
            RUN_ABORTED => Fatal,
            _ => Warning,
        }
    }
}

/// The severity of a [`SupervisorEvent`], for people reading a log.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Severity {
    Info,
    Warning,
    Error,
    Fatal,
}

/// Length of [`SupervisorEvent::text`].
pub const EVENT_TEXT_LEN: usize = 96;

/// Something the supervisor saw or did.
#[derive(Debug, Clone, Copy, PartialEq, JsonSchema)]
#[repr(C)]
#[cfg_attr(
    feature = "shm",
    derive(ZeroCopySend),
    type_name("auv.SupervisorEvent.v1")
)]
pub struct SupervisorEvent {
    pub header: Header,
    /// One of [`event_kind`].
    pub kind: u32,
    /// The [`ProcessKind`] it concerns.
    pub process: u32,
    /// A number that goes with the event (an exit code, a latency in s...).
    pub value: f64,
    /// Human-readable description, UTF-8, zero-padded.
    #[schemars(with = "String")]
    pub text: [u8; EVENT_TEXT_LEN],
}

impl Default for SupervisorEvent {
    fn default() -> Self {
        SupervisorEvent {
            header: Header::default(),
            kind: 0,
            process: 0,
            value: 0.0,
            text: [0; EVENT_TEXT_LEN],
        }
    }
}

impl SupervisorEvent {
    /// An event with `text` cut to fit at a character boundary.
    pub fn new(header: Header, kind: u32, process: ProcessKind, value: f64, text: &str) -> Self {
        let mut event = SupervisorEvent {
            header,
            kind,
            process: process as u32,
            value,
            ..SupervisorEvent::default()
        };
        let mut end = text.len().min(EVENT_TEXT_LEN);
        while !text.is_char_boundary(end) {
            end -= 1;
        }
        event.text[..end].copy_from_slice(&text.as_bytes()[..end]);
        event
    }

    /// The text up to its first zero byte, with invalid UTF-8 replaced.
    pub fn text(&self) -> String {
        let end = self
            .text
            .iter()
            .position(|b| *b == 0)
            .unwrap_or(EVENT_TEXT_LEN);
        String::from_utf8_lossy(&self.text[..end]).into_owned()
    }
}

/// The supervisor's orders to the children. Each sample carries the whole state, so a process
/// that joins late (a restart) learns everything from the newest one.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[repr(C)]
#[cfg_attr(feature = "shm", derive(ZeroCopySend), type_name("auv.RunControl.v2"))]
pub struct RunControl {
    pub header: Header,
    /// 1 once every process has joined: the plant may publish cycle 0.
    pub started: u32,
    /// 1 when the mission is aborted: the plant puts the vehicle in its safe state and ends.
    pub aborted: u32,
    /// The last cycle the plant may publish (lockstep fault injection parks the run at a
    /// cycle); `u64::MAX`: no limit, logged as `null` (JSON readers that hold numbers as
    /// doubles, JavaScript's, would round 2^64 - 1).
    #[serde(with = "no_limit_as_null")]
    #[schemars(with = "Option<u64>")]
    pub run_until_cycle: u64,
    /// Raised each time a process joined late: every publisher connects to the newcomer and
    /// hands it its newest sample.
    pub reconnect_epoch: u64,
}
