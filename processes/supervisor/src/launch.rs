//! Launch files: the TOML that describes one run, read and validated once.
//!
//! Every error names the file, the line and the key. Unknown keys are errors, so a misspelt
//! tunable never silently falls back to its default.

use auv_autopilot::AutopilotConfig;
use auv_planner::PlannerConfig;
use auv_plant::PlantConfig;
use auv_sonar::SonarConfig;
use ipc_types::MAX_OBSTACLES;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// A whole launch file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LaunchFile {
    pub mission: Mission,
    /// Where and how the vehicle starts.
    pub vehicle: VehicleStart,
    /// Vehicle model settings; defaults are the NPS AUV II with the paper's fin limits.
    #[serde(default)]
    pub plant: PlantConfig,
    /// Fin autopilot; defaults are the paper's gains.
    #[serde(default)]
    pub autopilot: AutopilotConfig,
    /// Waypoints and the guidance algorithm.
    pub planner: PlannerConfig,
    /// Obstacle sensing; defaults to the ideal sensor.
    #[serde(default)]
    pub sonar: SonarConfig,
    /// The world's obstacles.
    #[serde(default)]
    pub obstacles: Vec<ObstacleSpec>,
    #[serde(default)]
    pub logger: LogSettings,
    #[serde(default)]
    pub deadlines: DeadlineSettings,
    #[serde(default)]
    pub realtime: RealtimeSettings,
    /// What the supervisor does when a process dies or hangs.
    #[serde(default)]
    pub responses: Responses,
    /// Faults to inject, for fault-isolated testing.
    #[serde(default)]
    pub faults: Vec<FaultSpec>,
}

/// A child process, as launch files name it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Child {
    Plant,
    Sonar,
    Planner,
    Autopilot,
    Logger,
}

impl Child {
    pub fn kind(self) -> ipc_types::ProcessKind {
        use ipc_types::ProcessKind as P;
        match self {
            Child::Plant => P::Plant,
            Child::Sonar => P::Sonar,
            Child::Planner => P::Planner,
            Child::Autopilot => P::Autopilot,
            Child::Logger => P::Logger,
        }
    }
}

/// What to do about a process that died or hung.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Action {
    /// Start it again (at most `max_restarts` times, `backoff_s` after it died); it rejoins at
    /// the cycle in progress. Past the limit the mission is aborted.
    Restart,
    /// Go on without it: the plant holds the last good fin command (then centres the fins),
    /// a stage holds its last good input. A dead plant cannot be done without: it aborts.
    Degrade,
    /// Abort the mission: the plant puts the vehicle in its safe state (rudder amidships, stern
    /// plane to rise, propeller stopped) and the run ends.
    Abort,
}

/// One `[responses.<process>]` table.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Response {
    pub action: Action,
    /// Restarts allowed over the run.
    pub max_restarts: u32,
    /// Wait between the death and the restart, s.
    pub backoff_s: f64,
    /// What `restart` does once the restarts are used up: `abort` (the mission ends in the
    /// safe state) or `degrade` (the run goes on without the process). Left out: `degrade`
    /// for the logger (the vehicle needs no log to fly: the run goes on without one, and its
    /// exit code says the log is incomplete), `abort` for the others.
    pub after_restarts: Option<Action>,
}

impl Response {
    /// What follows the last restart of `process`.
    pub fn after_restarts_of(&self, process: ipc_types::ProcessKind) -> Action {
        self.after_restarts.unwrap_or(match process {
            ipc_types::ProcessKind::Logger => Action::Degrade,
            _ => Action::Abort,
        })
    }
}

/// Default restarts per process and run.
const DEFAULT_MAX_RESTARTS: u32 = 3;
/// Default back-off before a restart, s: enough for the kernel to release the dead process's
/// resources, short against a control period's worth of held commands.
const DEFAULT_BACKOFF_S: f64 = 0.01;

impl Default for Response {
    fn default() -> Self {
        Response {
            action: Action::Restart,
            max_restarts: DEFAULT_MAX_RESTARTS,
            backoff_s: DEFAULT_BACKOFF_S,
            after_restarts: None,
        }
    }
}

/// The `[responses]` section, one table per process; every process restarts by default.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Responses {
    pub plant: Response,
    pub sonar: Response,
    pub planner: Response,
    pub autopilot: Response,
    pub logger: Response,
}

impl Responses {
    pub fn of(&self, process: ipc_types::ProcessKind) -> Response {
        use ipc_types::ProcessKind as P;
        match process {
            P::Plant => self.plant,
            P::Sonar => self.sonar,
            P::Planner => self.planner,
            P::Autopilot => self.autopilot,
            P::Logger | P::Supervisor => self.logger,
        }
    }
}

/// A fault to inject.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FaultKind {
    /// SIGKILL.
    Kill,
    /// SIGSTOP, then SIGCONT after `duration_s` of wall time.
    Hang,
    /// `latency_s` more per cycle for `duration_s` of simulation time.
    Slow,
    /// The process's output (the plant's: its obstacle truth) spoilt as `value` says for
    /// `duration_s`.
    Corrupt,
    /// The process's output not published for `duration_s`.
    Drop,
}

/// One `[[faults]]` entry.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FaultSpec {
    /// Simulation time of the fault, s. In lockstep the run is held at the start of that cycle
    /// while the fault is injected, so the same fault gives the same log.
    pub at_s: f64,
    pub process: Child,
    pub kind: FaultKind,
    /// How long the fault lasts: s of wall time for a hang, of simulation time for the others.
    #[serde(default)]
    pub duration_s: f64,
    /// Extra time per cycle of a slow fault, s.
    #[serde(default)]
    pub latency_s: f64,
    /// How a corrupt fault spoils the output.
    #[serde(default = "default_corruption")]
    pub value: ipc_types::Corruption,
}

fn default_corruption() -> ipc_types::Corruption {
    ipc_types::Corruption::Nan
}

/// The `[realtime]` section: operating-system settings for onboard deployment, per process
/// (`[realtime.plant]`, `[realtime.sonar]`, ...). Each has `cpus` (affinity), `priority`
/// (SCHED_FIFO, 1 to 99; refused without the privilege, with a warning) and `lock_memory`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RealtimeSettings {
    /// Place the processes on the machine's CPUs unless their own table says otherwise: the
    /// control loop (plant, sonar, planner, autopilot) shares one CPU, where a hand-over from
    /// one stage to the next wakes a process on the same core (microseconds, against tens of
    /// microseconds across cores), and the observers (logger and supervisor) take another. In
    /// real time the loop has the first CPU the run may use and the observers the last, the
    /// logger runs nicer so compressing a chunk never delays a cycle, and the loop runs
    /// SCHED_FIFO where permitted. In lockstep the loop has a CPU that no other lockstep run
    /// holds (none free: nothing is pinned) and the observers the others. Needs two CPUs.
    pub auto_placement: bool,
    /// While a real-time run lasts, the machine's idle CPUs poll instead of sleeping, so the
    /// first process of a cycle does not wait for its CPU to leave a sleep state (in a virtual
    /// machine, an exit to the hypervisor) and finds its caches as it left them. The
    /// supervisor holds the request (`/dev/cpu_dma_latency` at 0) for the run; the kernel drops
    /// it when the supervisor exits, however it ends. Costs the idle CPUs' power; refused
    /// without the privilege, with a warning. No effect in lockstep, where no CPU of the loop
    /// idles.
    pub idle_poll: bool,
    pub plant: auv_runtime::OsOptions,
    pub sonar: auv_runtime::OsOptions,
    pub planner: auv_runtime::OsOptions,
    pub autopilot: auv_runtime::OsOptions,
    pub logger: auv_runtime::OsOptions,
}

impl Default for RealtimeSettings {
    fn default() -> Self {
        RealtimeSettings {
            auto_placement: true,
            idle_poll: true,
            plant: Default::default(),
            sonar: Default::default(),
            planner: Default::default(),
            autopilot: Default::default(),
            logger: Default::default(),
        }
    }
}

/// The SCHED_FIFO priority of the control loop's processes under automatic placement: one
/// priority for all four, as they hand over to each other and never run at once; in the
/// middle of the range, below the kernel's own real-time threads.
pub const AUTO_FIFO_PRIORITY: i32 = 50;

/// How much nicer than the control loop the logger runs under automatic placement.
const LOGGER_NICE: i32 = 10;

impl RealtimeSettings {
    /// The settings of `process` as the launch file gives them.
    pub fn of(&self, process: ipc_types::ProcessKind) -> &auv_runtime::OsOptions {
        use ipc_types::ProcessKind as P;
        match process {
            P::Plant => &self.plant,
            P::Sonar => &self.sonar,
            P::Planner => &self.planner,
            P::Autopilot => &self.autopilot,
            P::Logger | P::Supervisor => &self.logger,
        }
    }

    /// Whether a run on `machine` with this clock claims a CPU for its loop
    /// ([`crate::cpu_claim::CpuClaim`]): a lockstep run under automatic placement with two CPUs
    /// or more.
    pub fn claims_loop_cpu(&self, machine: &Machine, clock: ClockMode) -> bool {
        clock == ClockMode::Lockstep && self.auto_placement && machine.cpus.len() >= 2
    }

    /// Whether a run with this clock keeps the idle CPUs polling while it lasts.
    pub fn holds_idle_poll(&self, clock: ClockMode) -> bool {
        self.idle_poll && clock == ClockMode::Realtime
    }

    /// The settings `process` runs with on `machine`: [`RealtimeSettings::of`] with the
    /// automatic placement filled in; where this user may use SCHED_FIFO the control loop of a
    /// real-time run also runs at [`AUTO_FIFO_PRIORITY`], so no ordinary process on its CPU can
    /// delay a cycle. A lockstep run's loop goes on the CPU the run claimed, if any, and its
    /// observers on the other CPUs.
    pub fn placed(
        &self,
        process: ipc_types::ProcessKind,
        machine: &Machine,
        clock: ClockMode,
    ) -> auv_runtime::OsOptions {
        use ipc_types::ProcessKind as P;
        let mut options = match process {
            // The supervisor has no table of its own.
            P::Supervisor => auv_runtime::OsOptions::default(),
            _ => self.of(process).clone(),
        };
        let cpus = &machine.cpus;
        let (Some(&first), Some(&last)) = (cpus.first(), cpus.last()) else {
            return options;
        };
        if !self.auto_placement || cpus.len() < 2 || !options.cpus.is_empty() {
            return options;
        }
        // A lockstep loop goes on the CPU its run claimed (see `cpu_claim`), its observers on
        // the others; without a claim (every CPU is another run's) nothing is pinned.
        if clock != ClockMode::Realtime {
            if let Some(cpu) = machine.lockstep_loop_cpu.filter(|c| cpus.contains(c)) {
                options.cpus = match process {
                    P::Logger | P::Supervisor => {
                        cpus.iter().copied().filter(|c| *c != cpu).collect()
                    }
                    _ => vec![cpu],
                };
            }
            return options;
        }
        match process {
            P::Logger | P::Supervisor => {
                options.cpus = vec![last];
                if process == P::Logger {
                    options.nice = options.nice.or(Some(LOGGER_NICE));
                }
            }
            _ => {
                options.cpus = vec![first];
                if machine.fifo_permitted {
                    options.priority = options.priority.or(Some(AUTO_FIFO_PRIORITY));
                }
            }
        }
        options
    }
}

/// What the automatic placement needs to know of the machine a run goes on.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Machine {
    /// The CPUs a run may use (the supervisor's affinity mask), ascending.
    pub cpus: Vec<usize>,
    /// Whether this user may use SCHED_FIFO.
    pub fifo_permitted: bool,
    /// The CPU this run's lockstep loop claimed ([`crate::cpu_claim::CpuClaim`]), if any.
    pub lockstep_loop_cpu: Option<usize>,
}

impl Machine {
    /// This machine.
    pub fn this() -> Machine {
        Machine {
            cpus: auv_runtime::allowed_cpus(),
            fifo_permitted: auv_runtime::fifo_permitted(),
            lockstep_loop_cpu: None,
        }
    }
}

/// The `[deadlines]` section: what a cycle may cost. Every value is optional; the defaults are
/// fractions of the control period.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DeadlineSettings {
    /// From the navigation state published to the fin command received by the plant, s.
    /// Default: half the control period.
    pub end_to_end_s: Option<f64>,
    /// Execution budget of the plant per cycle, s. Default: a quarter of the period.
    pub plant_s: Option<f64>,
    /// Execution budget of the sonar, s. Default: a tenth of the period.
    pub sonar_s: Option<f64>,
    /// Execution budget of the planner, s. Default: a tenth of the period.
    pub planner_s: Option<f64>,
    /// Execution budget of the autopilot, s. Default: a tenth of the period.
    pub autopilot_s: Option<f64>,
    /// Execution budget of the logger per batch, s. Default: the whole period.
    pub logger_s: Option<f64>,
    /// A process that reports no timing sample for this many control periods while the run
    /// waits for it is hung (in real time; at least `min_hang_s`).
    pub hang_periods: u32,
    /// The shortest real-time hang limit, s of wall time, whatever the rate: at 10 kHz ten
    /// periods are a millisecond, less than the machine may take a CPU away (a shared host
    /// takes one for up to 70 ms). Default 0.25 s.
    pub min_hang_s: f64,
    /// In lockstep, where a cycle takes microseconds but a starved machine can pause a process
    /// for long, a process is hung when it answers nothing for this long, s of wall time.
    pub lockstep_hang_s: f64,
    /// Real time: after this long without a good fin command the plant centres the fins, s.
    pub fin_hold_timeout_s: f64,
}

/// Default share of the control period for the end-to-end deadline and each stage budget.
const DEFAULT_END_TO_END_SHARE: f64 = 0.5;
const DEFAULT_PLANT_SHARE: f64 = 0.25;
const DEFAULT_STAGE_SHARE: f64 = 0.1;
const DEFAULT_LOGGER_SHARE: f64 = 1.0;
const DEFAULT_HANG_PERIODS: u32 = 10;
const DEFAULT_MIN_HANG_S: f64 = 0.25;
const DEFAULT_LOCKSTEP_HANG_S: f64 = 5.0;
/// How long the plant holds the last good fin command before it centres the fins, s: long
/// enough to ride out a restart of the autopilot, short enough that a stale turn ends soon.
const DEFAULT_FIN_HOLD_TIMEOUT_S: f64 = 2.0;

impl Default for DeadlineSettings {
    fn default() -> Self {
        DeadlineSettings {
            end_to_end_s: None,
            plant_s: None,
            sonar_s: None,
            planner_s: None,
            autopilot_s: None,
            logger_s: None,
            hang_periods: DEFAULT_HANG_PERIODS,
            min_hang_s: DEFAULT_MIN_HANG_S,
            lockstep_hang_s: DEFAULT_LOCKSTEP_HANG_S,
            fin_hold_timeout_s: DEFAULT_FIN_HOLD_TIMEOUT_S,
        }
    }
}

impl DeadlineSettings {
    /// The budgets for a run with control period `period_s`.
    pub fn budgets(&self, period_s: f64) -> auv_analysis::Budgets {
        let ns = |v: Option<f64>, share: f64| (v.unwrap_or(share * period_s) * 1e9).round() as u64;
        let mut stage_ns = std::collections::BTreeMap::new();
        stage_ns.insert("plant", ns(self.plant_s, DEFAULT_PLANT_SHARE));
        stage_ns.insert("sonar", ns(self.sonar_s, DEFAULT_STAGE_SHARE));
        stage_ns.insert("planner", ns(self.planner_s, DEFAULT_STAGE_SHARE));
        stage_ns.insert("autopilot", ns(self.autopilot_s, DEFAULT_STAGE_SHARE));
        stage_ns.insert("logger", ns(self.logger_s, DEFAULT_LOGGER_SHARE));
        auv_analysis::Budgets {
            end_to_end_ns: ns(self.end_to_end_s, DEFAULT_END_TO_END_SHARE),
            stage_ns,
            period_ns: (period_s * 1e9).round() as u64,
        }
    }

    fn validate(&self) -> Result<(), (String, String)> {
        for (key, value) in [
            ("deadlines.end_to_end_s", self.end_to_end_s),
            ("deadlines.plant_s", self.plant_s),
            ("deadlines.sonar_s", self.sonar_s),
            ("deadlines.planner_s", self.planner_s),
            ("deadlines.autopilot_s", self.autopilot_s),
            ("deadlines.logger_s", self.logger_s),
        ] {
            if let Some(v) = value {
                positive_at_most(key, v, MAX_DEADLINE_S)?;
            }
        }
        positive_at_most(
            "deadlines.fin_hold_timeout_s",
            self.fin_hold_timeout_s,
            MAX_DEADLINE_S,
        )?;
        non_negative_at_most("deadlines.min_hang_s", self.min_hang_s, MAX_DEADLINE_S)?;
        positive_at_most(
            "deadlines.lockstep_hang_s",
            self.lockstep_hang_s,
            MAX_DEADLINE_S,
        )?;
        if self.hang_periods == 0 {
            return Err(("deadlines.hang_periods".into(), "must be at least 1".into()));
        }
        Ok(())
    }
}

/// Longest deadline or budget a launch file may set, s.
const MAX_DEADLINE_S: f64 = 60.0;

pub use auv_plant::ClockMode;

/// The `[mission]` section.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Mission {
    /// Name of the run, used in the log file's name.
    pub name: String,
    /// Control rate, Hz: every process runs once per period.
    pub control_rate_hz: f64,
    /// The run ends unsuccessfully when the last waypoint is not reached by then, s of
    /// simulation time.
    pub time_limit_s: f64,
    #[serde(default = "default_clock")]
    pub clock: ClockMode,
}

fn default_clock() -> ClockMode {
    ClockMode::Lockstep
}

/// The `[vehicle]` section.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleStart {
    /// Start position, NED, m.
    pub position_m: [f64; 3],
    /// Start heading, deg from north toward east.
    #[serde(default)]
    pub heading_deg: f64,
    /// Start pitch, deg, positive nose up.
    #[serde(default)]
    pub pitch_deg: f64,
}

/// One `[[obstacles]]` entry: a sphere moving at constant velocity.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleSpec {
    pub id: u32,
    /// Centre at time 0, NED, m.
    pub position_m: [f64; 3],
    /// Constant velocity, NED, m/s.
    #[serde(default)]
    pub velocity_mps: [f64; 3],
    /// Radius of the obstacle's sphere, m (the paper's obstacle circle: 60 m).
    pub radius_m: f64,
}

/// The `[logger]` section.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LogSettings {
    /// Folder of the run's MCAP file, relative to the working directory.
    #[serde(default = "default_log_dir")]
    pub dir: PathBuf,
}

fn default_log_dir() -> PathBuf {
    PathBuf::from("logs")
}

impl Default for LogSettings {
    fn default() -> Self {
        LogSettings {
            dir: default_log_dir(),
        }
    }
}

/// Longest mission a launch file may ask for, s of simulation time (a day).
const MAX_TIME_LIMIT_S: f64 = 86_400.0;
/// The farthest a launch file may place anything from the origin (the vehicle, a waypoint, an
/// obstacle), and the largest obstacle radius, m. With [`MAX_OBSTACLE_SPEED_MPS`] and a day's
/// time limit an obstacle ends within 1e6 + 50 * 86,400 = 5.3e6 m, inside what a sample may
/// hold ([`ipc_types::MAX_COORDINATE_M`], 1e7 m): nothing the launch file accepts is
/// refused at run time.
const MAX_LAUNCH_COORDINATE_M: f64 = 1.0e6;
/// The fastest obstacle, m/s: a torpedo goes about 25 m/s; 50 m/s leaves room and stays far
/// below the samples' bound.
const MAX_OBSTACLE_SPEED_MPS: f64 = 50.0;
/// The longest mission name: it begins every file name of the run
/// (`<mission>-<run id>-<n>.summary.json`, about 40 characters more), which stays far below
/// the 255 bytes a file name may have.
const MAX_MISSION_NAME_LEN: usize = 64;
/// Highest control rate, Hz.
const MAX_CONTROL_RATE_HZ: f64 = 10_000.0;
/// Lowest control rate, Hz: below it a cycle of the 3 m/s vehicle is metres of travel, and the
/// periods, budgets and hang limits derived from it stop meaning anything.
const MIN_CONTROL_RATE_HZ: f64 = 1.0;

/// Why a launch file was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LaunchError {
    #[error("{}: cannot read: {reason}", file.display())]
    Unreadable { file: PathBuf, reason: String },
    #[error("{}:{line}: {}{message}", file.display(), if key.is_empty() { String::new() } else { format!("{key}: ") })]
    Invalid {
        file: PathBuf,
        line: usize,
        key: String,
        message: String,
    },
}

/// The largest launch file read, bytes: a launch file is a page or two of settings (with every
/// term set of the paper spelt out, a few kilobytes), and its text goes into every log.
pub const MAX_LAUNCH_BYTES: u64 = 1 << 20;

/// The text of the launch file `path`: a regular file (a symlink to one is followed) of at
/// most [`MAX_LAUNCH_BYTES`], in UTF-8. A device, a FIFO or a folder is refused before it is
/// opened, so neither `/dev/zero` nor a pipe nobody writes to can hold the reader.
pub fn read_launch_text(path: &Path) -> std::io::Result<String> {
    use std::io::{Error, ErrorKind, Read};
    let meta = std::fs::metadata(path)?;
    if !meta.is_file() {
        return Err(Error::new(
            ErrorKind::InvalidInput,
            "not a regular file (a launch file is one)",
        ));
    }
    let too_big = || {
        Error::new(
            ErrorKind::InvalidData,
            format!("larger than {MAX_LAUNCH_BYTES} bytes (a launch file is a few kilobytes)"),
        )
    };
    if meta.len() > MAX_LAUNCH_BYTES {
        return Err(too_big());
    }
    let mut bytes = Vec::new();
    std::fs::File::open(path)?
        .take(MAX_LAUNCH_BYTES + 1)
        .read_to_end(&mut bytes)?;
    if bytes.len() as u64 > MAX_LAUNCH_BYTES {
        return Err(too_big());
    }
    String::from_utf8(bytes)
        .map_err(|e| Error::new(ErrorKind::InvalidData, format!("not UTF-8 text: {e}")))
}

impl LaunchFile {
    /// What the run's metrics need of it, as the supervisor and the report both make it.
    pub fn metrics_setup(&self) -> auv_analysis::MetricsSetup {
        auv_analysis::MetricsSetup {
            waypoints_m: self.planner.waypoints_m.clone(),
            fin_limit_rad: self.plant.fin_limit_deg.to_radians(),
            vehicle_radius_m: self.planner.vehicle_radius_m,
            period_s: self.control_period_s(),
            acceptance_radius_m: self.planner.acceptance_radius_m,
            avoidance_radius_m: self.planner.avoidance_radius_m,
        }
    }

    /// Reads and validates `path`.
    pub fn load(path: &Path) -> Result<LaunchFile, LaunchError> {
        let text = read_launch_text(path).map_err(|e| LaunchError::Unreadable {
            file: path.to_path_buf(),
            reason: e.to_string(),
        })?;
        LaunchFile::parse(path, &text)
    }

    /// Parses and validates the text of launch file `path`.
    pub fn parse(path: &Path, text: &str) -> Result<LaunchFile, LaunchError> {
        let invalid = |key: String, message: String| {
            let line = locate(text, &key);
            LaunchError::Invalid {
                file: path.to_path_buf(),
                line,
                key,
                message,
            }
        };
        let launch: LaunchFile = toml::from_str(text).map_err(|e| {
            let (line, mut key) = match e.span() {
                Some(span) => (line_of(text, span.start), key_at(text, span.start)),
                None => (1, String::new()),
            };
            // A missing key is reported at its table; name the key itself.
            if let Some(missing) = e
                .message()
                .strip_prefix("missing field `")
                .and_then(|rest| rest.split('`').next())
            {
                key = if key.is_empty() {
                    missing.to_string()
                } else {
                    format!("{key}.{missing}")
                };
            }
            LaunchError::Invalid {
                file: path.to_path_buf(),
                line,
                key,
                message: one_line(e.message()),
            }
        })?;
        launch
            .validate()
            .map_err(|(key, message)| invalid(key, message))?;
        Ok(launch)
    }

    /// The planner's configuration as its process gets it: the launch file's `[planner]`, with
    /// the guard's field of view taken from the sonar when the launch file leaves it out (a
    /// realistic sonar's half angles; the ideal sensor sees all round).
    pub fn planner_config(&self) -> PlannerConfig {
        let mut planner = self.planner.clone();
        let guard = &mut planner.extensions.guard;
        if guard.view_half_angles_deg.is_none() {
            if let auv_sonar::SonarModel::Realistic(c) = &self.sonar.model {
                guard.view_half_angles_deg =
                    Some([c.half_fov_horizontal_deg, c.half_fov_vertical_deg]);
            }
        }
        planner
    }

    /// Checks what the types alone cannot; the error is the key path and the reason.
    fn validate(&self) -> Result<(), (String, String)> {
        let m = &self.mission;
        finite("mission.control_rate_hz", m.control_rate_hz)?;
        if !(MIN_CONTROL_RATE_HZ..=MAX_CONTROL_RATE_HZ).contains(&m.control_rate_hz) {
            return Err((
                "mission.control_rate_hz".into(),
                format!(
                    "must be in [{MIN_CONTROL_RATE_HZ}, {MAX_CONTROL_RATE_HZ}] Hz, not {}",
                    m.control_rate_hz
                ),
            ));
        }
        positive_at_most("mission.time_limit_s", m.time_limit_s, MAX_TIME_LIMIT_S)?;
        if m.name.is_empty()
            || m.name.len() > MAX_MISSION_NAME_LEN
            || !m
                .name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
        {
            return Err((
                "mission.name".into(),
                format!(
                    "must be 1 to {MAX_MISSION_NAME_LEN} letters, digits, '-' or '_' (it names the log and the files beside it)"
                ),
            ));
        }
        for (i, v) in self.vehicle.position_m.iter().enumerate() {
            coordinate(&format!("vehicle.position_m[{i}]"), *v)?;
        }
        for (i, w) in self.planner.waypoints_m.iter().enumerate() {
            for v in w {
                coordinate(&format!("planner.waypoints_m[{i}]"), *v)?;
            }
        }
        finite("vehicle.heading_deg", self.vehicle.heading_deg)?;
        finite("vehicle.pitch_deg", self.vehicle.pitch_deg)?;
        if self.vehicle.pitch_deg.abs() >= 90.0 {
            return Err((
                "vehicle.pitch_deg".into(),
                "must be inside (-90, 90)".into(),
            ));
        }
        self.deadlines.validate()?;
        for process in ipc_types::ProcessKind::CHILDREN {
            let r = self.responses.of(process);
            non_negative_at_most(
                &format!("responses.{}.backoff_s", process.name()),
                r.backoff_s,
                MAX_DEADLINE_S,
            )?;
            let key = format!("responses.{}.after_restarts", process.name());
            match r.after_restarts {
                Some(Action::Restart) => {
                    return Err((key, "must be \"degrade\" or \"abort\"".into()));
                }
                Some(Action::Degrade) if process == ipc_types::ProcessKind::Plant => {
                    return Err((
                        key,
                        "must be \"abort\": the run cannot go on without the plant".into(),
                    ));
                }
                _ => {}
            }
        }
        for (i, f) in self.faults.iter().enumerate() {
            non_negative_at_most(
                &format!("faults[{i}].at_s"),
                f.at_s,
                self.mission.time_limit_s,
            )?;
            let duration = format!("faults[{i}].duration_s");
            match f.kind {
                // A hang is wall time the whole run waits through.
                FaultKind::Hang => positive_at_most(&duration, f.duration_s, MAX_DEADLINE_S)?,
                _ => non_negative_at_most(&duration, f.duration_s, self.mission.time_limit_s)?,
            }
            non_negative_at_most(
                &format!("faults[{i}].latency_s"),
                f.latency_s,
                MAX_DEADLINE_S,
            )?;
        }
        for process in ipc_types::ProcessKind::CHILDREN {
            self.realtime
                .of(process)
                .validate()
                .map_err(|e| (format!("realtime.{}", process.name()), e))?;
        }
        self.plant
            .validate()
            .map_err(|e| section_error("plant", e.to_string()))?;
        self.autopilot
            .validate()
            .map_err(|e| section_error("autopilot", e.to_string()))?;
        self.planner
            .validate()
            .map_err(|e| section_error("planner", e.to_string()))?;
        self.validate_legs()?;
        self.sonar
            .validate()
            .map_err(|e| section_error("sonar", e.to_string()))?;
        self.logger.validate()?;
        if self.obstacles.len() > MAX_OBSTACLES {
            return Err((
                "obstacles".into(),
                format!(
                    "{} obstacles; at most {MAX_OBSTACLES} are supported",
                    self.obstacles.len()
                ),
            ));
        }
        for (i, o) in self.obstacles.iter().enumerate() {
            for (j, v) in o.position_m.iter().enumerate() {
                coordinate(&format!("obstacles[{i}].position_m[{j}]"), *v)?;
            }
            for (j, v) in o.velocity_mps.iter().enumerate() {
                finite(&format!("obstacles[{i}].velocity_mps[{j}]"), *v)?;
            }
            let speed = o.velocity_mps.iter().map(|v| v * v).sum::<f64>().sqrt();
            if speed > MAX_OBSTACLE_SPEED_MPS {
                return Err((
                    format!("obstacles[{i}].velocity_mps"),
                    format!(
                        "{speed} m/s; at most {MAX_OBSTACLE_SPEED_MPS} m/s (nothing under water \
                         goes faster)"
                    ),
                ));
            }
            positive_at_most(
                &format!("obstacles[{i}].radius_m"),
                o.radius_m,
                MAX_LAUNCH_COORDINATE_M,
            )?;
            if self.obstacles[..i].iter().any(|p| p.id == o.id) {
                return Err((
                    format!("obstacles[{i}].id"),
                    format!("id {} is used twice", o.id),
                ));
            }
        }
        Ok(())
    }

    /// Every leg of the track at least as long as the vehicle's tightest turn
    /// ([`auv_plant::MIN_TURNING_RADIUS_M`]): a shorter one cannot be flown as a track.
    fn validate_legs(&self) -> Result<(), (String, String)> {
        let radius_m = auv_plant::MIN_TURNING_RADIUS_M;
        for (i, leg) in self.planner.waypoints_m.windows(2).enumerate() {
            let length_m = leg[0]
                .iter()
                .zip(&leg[1])
                .map(|(a, b)| (b - a) * (b - a))
                .sum::<f64>()
                .sqrt();
            if length_m < radius_m {
                return Err((
                    format!("planner.waypoints_m[{}]", i + 1),
                    format!(
                        "{length_m:.2} m from waypoint {i}, closer than the vehicle's minimum \
                         turning radius of {radius_m} m"
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The control period, s.
    pub fn control_period_s(&self) -> f64 {
        1.0 / self.mission.control_rate_hz
    }
}

impl LogSettings {
    /// The log folder is created when missing, but its parent must be a folder already: a
    /// folder that does not exist there is a typo, found before any process starts.
    fn validate(&self) -> Result<(), (String, String)> {
        let refuse = |message: String| Err(("logger.dir".to_string(), message));
        let dir = &self.dir;
        if dir.as_os_str().is_empty() {
            return refuse("must name a folder".into());
        }
        if dir.exists() {
            return if dir.is_dir() {
                Ok(())
            } else {
                refuse(format!("{} exists and is not a folder", dir.display()))
            };
        }
        let parent = match dir.parent() {
            Some(p) if !p.as_os_str().is_empty() => p,
            _ => Path::new("."),
        };
        if parent.is_dir() {
            Ok(())
        } else {
            refuse(format!(
                "{} cannot be created: {} is not an existing folder",
                dir.display(),
                parent.display()
            ))
        }
    }
}

/// The error of a section's own check, keyed by the first key path its message names in
/// backquotes, or by its leading word when it starts `KEY must`, within `section`.
fn section_error(section: &str, message: String) -> (String, String) {
    let quoted = message.split('`').nth(1);
    let leading = message
        .split_whitespace()
        .next()
        .filter(|w| message[w.len()..].starts_with(" must"));
    let is_key = |k: &&str| {
        !k.is_empty()
            && k.chars()
                .all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '.' | '[' | ']'))
    };
    let key = match quoted.filter(is_key).or(leading.filter(is_key)) {
        Some(k) => format!("{section}.{k}"),
        None => section.to_string(),
    };
    (key, message)
}

fn finite(key: &str, value: f64) -> Result<(), (String, String)> {
    if value.is_finite() {
        Ok(())
    } else {
        Err((
            key.to_string(),
            format!("must be a finite number, not {value}"),
        ))
    }
}

fn non_negative_at_most(key: &str, value: f64, max: f64) -> Result<(), (String, String)> {
    finite(key, value)?;
    if !(0.0..=max).contains(&value) {
        return Err((
            key.to_string(),
            format!("must be in [0, {max}], not {value}"),
        ));
    }
    Ok(())
}

/// A coordinate: finite and within [`MAX_LAUNCH_COORDINATE_M`] of the origin.
fn coordinate(key: &str, value: f64) -> Result<(), (String, String)> {
    finite(key, value)?;
    if value.abs() > MAX_LAUNCH_COORDINATE_M {
        return Err((
            key.to_string(),
            format!("must be within {MAX_LAUNCH_COORDINATE_M} m of the origin, not {value}"),
        ));
    }
    Ok(())
}

fn positive_at_most(key: &str, value: f64, max: f64) -> Result<(), (String, String)> {
    finite(key, value)?;
    if value <= 0.0 || value > max {
        return Err((
            key.to_string(),
            format!("must be in (0, {max}], not {value}"),
        ));
    }
    Ok(())
}

/// A message on one line: the parser's multi-line hints joined.
fn one_line(message: &str) -> String {
    message
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect::<Vec<_>>()
        .join("; ")
}

/// 1-based line of byte `offset`.
pub fn line_of(text: &str, offset: usize) -> usize {
    text[..offset.min(text.len())].matches('\n').count() + 1
}

/// The key path (`section.key`) of the line holding byte `offset`: the nearest table header
/// above it (with its index when it is an array of tables) and the key on the line.
pub fn key_at(text: &str, offset: usize) -> String {
    let offset = offset.min(text.len());
    let line_start = text[..offset].rfind('\n').map_or(0, |i| i + 1);
    let line = text[line_start..].lines().next().unwrap_or("").trim();
    if line.starts_with('[') {
        return header_key(&text[..line_start], line);
    }
    let mut start = 0;
    let mut section = None;
    for l in text[..line_start].split_inclusive('\n') {
        if l.trim().starts_with('[') {
            section = Some(header_key(&text[..start], l.trim()));
        }
        start += l.len();
    }
    let key = line
        .split_once('=')
        .map(|(k, _)| k.trim().to_string())
        .filter(|k| !k.starts_with('['));
    match (section, key) {
        (Some(s), Some(k)) => format!("{s}.{k}"),
        (None, Some(k)) => k,
        (Some(s), None) => s,
        (None, None) => String::new(),
    }
}

/// The key of table header `header` (a comment after it aside); `[[name]]` gets its index,
/// the count of the same header in `above`.
fn header_key(above: &str, header: &str) -> String {
    let header = header.split('#').next().unwrap_or("").trim();
    let name = header
        .trim_matches(|c| c == '[' || c == ']')
        .trim()
        .to_string();
    if !header.starts_with("[[") {
        return name;
    }
    let index = above
        .lines()
        .filter(|l| {
            let l = l.split('#').next().unwrap_or("").trim();
            l.starts_with("[[") && l.trim_matches(|c| c == '[' || c == ']').trim() == name
        })
        .count();
    format!("{name}[{index}]")
}

/// The line where key path `key` (`a.b[2].c`, indices and all) is written; the line of the
/// nearest enclosing key that is written when the key itself is not (a default); 1 when none is.
pub fn locate(text: &str, key: &str) -> usize {
    let Ok(doc) = text.parse::<toml_edit::ImDocument<String>>() else {
        return 1;
    };
    let mut best = 1;
    let mut item: Option<&toml_edit::Item> = Some(doc.as_item());
    for part in key.split('.') {
        let (name, indices) = match part.split_once('[') {
            Some((n, rest)) => (n, rest),
            None => (part, ""),
        };
        let Some(current) = item else { break };
        let mut next = current.get(name);
        if let Some(span) = next.and_then(item_span) {
            best = line_of(text, span);
        }
        for index in indices.split('[').filter(|s| !s.is_empty()) {
            let Ok(i) = index.trim_end_matches(']').parse::<usize>() else {
                break;
            };
            next = next.and_then(|n| n.get(i));
            if let Some(span) = next.and_then(item_span) {
                best = line_of(text, span);
            }
        }
        item = next;
    }
    best
}

fn item_span(item: &toml_edit::Item) -> Option<usize> {
    match item {
        toml_edit::Item::Value(v) => v.span().map(|s| s.start),
        toml_edit::Item::Table(t) => t.span().map(|s| s.start),
        toml_edit::Item::ArrayOfTables(a) => a.span().map(|s| s.start),
        toml_edit::Item::None => None,
    }
}

#[cfg(test)]
mod tests;

/// Whether [`set_key`] may create the tables a key path passes through.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MissingTables {
    /// A table on the path that the launch file lacks is created.
    Create,
    /// Every table on the path must exist already.
    Refuse,
}

/// Sets the key at `path` (dotted, `section.key`) of a launch file's TOML `table` to `value`.
/// The launch file's own validation judges the result. Errors say which part of the path is
/// wrong: an empty part, a part that is not a table, or (with [`MissingTables::Refuse`]) a
/// table that is not there.
pub fn set_key(
    table: &mut toml::Table,
    path: &str,
    value: toml::Value,
    missing: MissingTables,
) -> Result<(), String> {
    let keys: Vec<&str> = path.trim().split('.').map(str::trim).collect();
    if keys.iter().any(|k| k.is_empty()) {
        return Err(format!("`{path}` is not a key path"));
    }
    let Some((last, tables)) = keys.split_last() else {
        return Err("no key".to_string());
    };
    let mut at = table;
    for (i, key) in tables.iter().enumerate() {
        if !at.contains_key(*key) {
            if missing == MissingTables::Refuse {
                return Err(format!("the launch file has no `{}`", keys[..=i].join(".")));
            }
            at.insert(key.to_string(), toml::Value::Table(toml::Table::new()));
        }
        at = match at.get_mut(*key) {
            Some(toml::Value::Table(t)) => t,
            _ => return Err(format!("`{}` is not a table", keys[..=i].join("."))),
        };
    }
    at.insert(last.to_string(), value);
    Ok(())
}
