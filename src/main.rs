//! `auv`: the command of the AUV control stack.
//!
//! `auv run [LAUNCH_FILE]` runs a launch file (default `launch/default.toml`) through the
//! supervisor and prints the run's summary; `auv recover FILE` finishes a log whose logger was
//! killed; `auv report LOG [--compare OTHER] [--out DIR]` prints a logged run's metrics and
//! draws its plots; `auv campaign FILE` flies many variants of a launch file as real runs, side
//! by side and resumably, and reports them per variant and encounter class
//! ([`auv_campaign`]); `auv replay FILE --process NAME` replays one process against a recorded log
//! ([`auv_replay::replay`]) and says where it diverges; `auv bench` measures the transport
//! floor beside the stack (BENCHMARKS.md); `cargo run --release` with no arguments runs the
//! default scenario. The same executable also plays every process of a run
//! (`auv child plant --run-id ...`), so one build gives a complete stack: the modules below are
//! the processes' own `main.rs` files, compiled into this command as well as into their
//! separate executables (`src/bin`). When those executables sit beside this one and are of its
//! build (the identity `build.rs` gives them all), `auv run` hands the run to
//! `auv-supervisor`, so each process maps only its own code; `--one-executable` keeps every
//! role in this executable.

use auv_supervisor::{
    per_process_supervisor, run_and_report, Programs, RunOptions, EXIT_FAILED, EXIT_USAGE,
};
use clap::{Parser, Subcommand};
use ipc_types::ProcessKind;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

mod campaign;

#[path = "child/autopilot.rs"]
mod autopilot;
#[path = "child/logger.rs"]
mod logger;
#[path = "child/planner.rs"]
mod planner;
#[path = "child/plant.rs"]
mod plant;
#[path = "child/sonar.rs"]
mod sonar;

/// The launch file `cargo run` uses when given none.
const DEFAULT_LAUNCH: &str = "launch/default.toml";

#[derive(Parser)]
#[command(
    name = "auv",
    version,
    about = "Multi-process AUV control stack with fuzzy obstacle avoidance (MVFF)"
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

/// What `auv campaign` does besides flying a campaign.
#[derive(Subcommand)]
enum CampaignAction {
    /// Join the folders of a campaign's shards into the campaign's report, as one folder of
    /// every run would give it; refuses folders of other campaigns and names the runs missing.
    Merge {
        /// The shards' output folders.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// The folder of the merged report (its results, failed runs' launch files, the report
        /// and its plots).
        #[arg(long)]
        out: PathBuf,
    },
}

#[derive(Subcommand)]
enum Command {
    /// Run a launch file to the end of its mission and print the summary.
    Run {
        /// The launch file (TOML); default: launch/default.toml.
        launch: Option<PathBuf>,
        /// Play every process with this executable (`auv child NAME`), even when the
        /// executables of the processes (`auv-supervisor`, `auv-plant`, ...) of this build sit
        /// beside it; by default the run is handed to those, whose smaller code takes less
        /// memory.
        #[arg(long)]
        one_executable: bool,
    },
    /// Turn a log whose logger was killed into a finished, indexed file, written beside it
    /// (FILE's name with `.recovered.mcap`), into --output, or over FILE with --replace.
    Recover {
        file: PathBuf,
        /// Where to write the recovered log (refused when it exists).
        #[arg(long, short, conflicts_with = "replace")]
        output: Option<PathBuf>,
        /// Replace FILE: the recovered log is written beside it, then renamed over it.
        #[arg(long)]
        replace: bool,
    },
    /// Measure the transport floor beside the stack and print the table of BENCHMARKS.md
    /// (build with --release: a debug build measures the compiler, not the stack).
    Bench {
        /// The scenario of the stack measurements; default: launch/fig17.toml.
        #[arg(long)]
        scenario: Option<PathBuf>,
        /// Where to write the results as JSON.
        #[arg(long, default_value = "bench.json")]
        json: PathBuf,
        /// A few seconds of each measurement instead of the durations the targets name.
        #[arg(long)]
        quick: bool,
    },
    /// The far end of a floor measurement of `auv bench`.
    #[command(hide = true)]
    BenchPeer {
        transport: String,
        at: String,
        cpu: String,
    },
    /// Replay one process against a recorded log: feed a fresh instance the recorded inputs of
    /// every cycle and compare its outputs with the recorded ones (publish stamps aside).
    /// Exits 0 on an exact match, 1 at the first divergence, 2 when it cannot replay.
    Replay {
        /// The recorded log (MCAP).
        file: PathBuf,
        /// The process to replay.
        #[arg(long, value_parser = ["sonar", "planner", "autopilot"])]
        process: String,
        /// Configure the process from this launch file instead of the log's.
        #[arg(long)]
        launch: Option<PathBuf>,
        /// Change one launch-file setting, e.g. `planner.algorithm.horizontal.gamma_gain=3.0`
        /// (repeatable).
        #[arg(long, value_name = "KEY.PATH=VALUE")]
        set: Vec<String>,
    },
    /// Fly every run of a campaign file (generated encounters, variants and grids over launch
    /// keys of a base launch file) as real runs, several at once, and report their outcomes.
    /// Resumes: runs with a result in the output folder are not flown again. `auv campaign
    /// merge DIR... --out REPORT` joins the folders of a campaign's shards into its report.
    #[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
    Campaign {
        #[command(subcommand)]
        action: Option<CampaignAction>,
        /// The campaign file (TOML).
        #[arg(required = true)]
        file: Option<PathBuf>,
        /// The output folder; default: logs/campaign-NAME.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Runs at once; default: one per CPU this process may use.
        #[arg(long)]
        jobs: Option<usize>,
        /// Which runs keep their MCAP logs (failures, all or none); default: the campaign
        /// file's `keep_logs` (failures).
        #[arg(long, value_parser = ["failures", "all", "none"])]
        keep_logs: Option<String>,
        /// Fly each run inside this process with the same libraries, lockstep, no log:
        /// for tuning (several times faster; the results are the real runs' own). Not for
        /// launch files with faults or a real-time clock.
        #[arg(long, conflicts_with = "keep_logs")]
        in_process: bool,
        /// Fly only shard I of N: the runs whose number k gives k mod N = I. Default: the
        /// shard a Slurm job array (SLURM_ARRAY_TASK_ID, SLURM_ARRAY_TASK_COUNT) or a
        /// Kubernetes Indexed Job (JOB_COMPLETION_INDEX, JOB_COMPLETIONS) names, else every run.
        #[arg(long, value_name = "I/N")]
        shard: Option<String>,
    },
    /// Print a logged run's metrics and timing and draw its plots (PNG and SVG).
    Report {
        /// The run's log; its continuations (`NAME-1.mcap`, ...) are read with it. Several
        /// files: read together as one run.
        #[arg(required = true)]
        files: Vec<PathBuf>,
        /// Another run's log to overlay on the path and error plots and set beside it.
        #[arg(long)]
        compare: Option<PathBuf>,
        /// Where the plots go; default: beside the log.
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

fn bench(exe: PathBuf, scenario: Option<PathBuf>, json: &Path, quick: bool) -> ExitCode {
    let scenario = scenario.unwrap_or_else(|| source_file("launch/fig17.toml"));
    let scratch = std::env::temp_dir().join(format!("auv-bench-{}", std::process::id()));
    let options = if quick {
        auv_bench::SuiteOptions::quick(exe, scenario, scratch.clone())
    } else {
        auv_bench::SuiteOptions::full(exe, scenario, scratch.clone())
    };
    let result = auv_bench::run_suite(&options, |what| auv_console::errln!("auv bench: {what}"));
    let _ = std::fs::remove_dir_all(&scratch);
    match result {
        Ok(report) => {
            auv_console::out!("{report}");
            if let Err(e) = auv_bench::write_json(&report, json) {
                auv_console::errln!("auv: {}: {e}", json.display());
                return ExitCode::from(EXIT_FAILED);
            }
            auv_console::outln!("results: {}", json.display());
            ExitCode::SUCCESS
        }
        Err(e) => {
            auv_console::errln!("auv bench: {e}");
            ExitCode::from(EXIT_FAILED)
        }
    }
}

fn replay(
    file: PathBuf,
    process: &str,
    launch: Option<PathBuf>,
    set: Vec<String>,
    exe: PathBuf,
) -> ExitCode {
    let Some(kind) = ProcessKind::CHILDREN
        .into_iter()
        .find(|p| p.name() == process)
    else {
        auv_console::errln!("auv: unknown process `{process}`");
        return ExitCode::from(EXIT_USAGE);
    };
    let mut options = auv_replay::ReplayOptions::new(file.clone(), kind, Programs::MultiCall(exe));
    options.launch = launch;
    options.set = set;
    match auv_replay::replay(&options) {
        Ok(report) => {
            auv_console::outln!(
                "auv: replay of {} (run {}): {report}",
                file.display(),
                report.run_id
            );
            ExitCode::from(if report.matched() { 0 } else { EXIT_FAILED })
        }
        Err(e) => {
            auv_console::errln!("auv: replay of {}: {e}", file.display());
            hint_recover(std::slice::from_ref(&file));
            ExitCode::from(EXIT_USAGE)
        }
    }
}

fn report(options: &auv_report::ReportOptions) -> ExitCode {
    match auv_report::report(options) {
        Ok(report) => {
            auv_console::out!("{}", report.text);
            ExitCode::SUCCESS
        }
        Err(e) => {
            auv_console::errln!("auv: {e}");
            let mut files = options.files.clone();
            files.extend(options.compare.clone());
            hint_recover(&files);
            ExitCode::from(EXIT_FAILED)
        }
    }
}

/// Points at `auv recover` for every file of `files` that is an unfinished MCAP log.
fn hint_recover(files: &[PathBuf]) {
    for f in files.iter().filter(|f| auv_logger::is_unfinished(f)) {
        auv_console::errln!(
            "auv: {} was never finished (its run was stopped or killed): `auv recover {}` saves what it holds",
            f.display(),
            f.display()
        );
    }
}

fn recover(file: &Path, output: Option<&Path>, replace: bool) -> ExitCode {
    let options = auv_logger::SinkOptions::default();
    let beside = || {
        let mut name = file.file_stem().unwrap_or(file.as_os_str()).to_owned();
        name.push(".recovered.mcap");
        file.with_file_name(name)
    };
    let (result, written) = if replace {
        (
            auv_logger::recover_in_place(file, &options),
            file.to_path_buf(),
        )
    } else {
        let out = output.map_or_else(beside, Path::to_path_buf);
        (auv_logger::recover(file, &out, &options), out)
    };
    match result {
        Ok(r) => {
            let state = if r.was_finished {
                "finished already"
            } else {
                "unfinished"
            };
            auv_console::outln!(
                "auv: {} ({state}): {} messages on {} channels spanning {:.3} s, {} metadata records -> {}",
                file.display(),
                r.messages,
                r.channels,
                r.span_s(),
                r.metadata,
                written.display()
            );
            ExitCode::SUCCESS
        }
        Err(e) => {
            auv_console::errln!("auv: {}: {e}", file.display());
            // Refused before anything was written: not an MCAP file, not a readable file, or
            // an output that exists.
            let refused = match &e {
                auv_logger::LogError::NotMcap { .. } | auv_logger::LogError::Read { .. } => true,
                auv_logger::LogError::Create { source, .. } => {
                    source.kind() == std::io::ErrorKind::AlreadyExists
                }
                _ => false,
            };
            ExitCode::from(if refused { EXIT_USAGE } else { EXIT_FAILED })
        }
    }
}

/// A file of the project: in the working directory, else in the source tree this was built
/// from.
fn source_file(relative: &str) -> PathBuf {
    let here = PathBuf::from(relative);
    if here.exists() {
        return here;
    }
    Path::new(env!("CARGO_MANIFEST_DIR")).join(relative)
}

fn child(name: &str) -> ExitCode {
    match ProcessKind::CHILDREN.iter().find(|p| p.name() == name) {
        Some(ProcessKind::Plant) => plant::main(),
        Some(ProcessKind::Sonar) => sonar::main(),
        Some(ProcessKind::Planner) => planner::main(),
        Some(ProcessKind::Autopilot) => autopilot::main(),
        Some(ProcessKind::Logger) => logger::main(),
        _ => {
            auv_console::errln!("auv: unknown process `{name}`");
            ExitCode::from(EXIT_USAGE)
        }
    }
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().collect();
    if args.get(1).map(String::as_str) == Some(auv_runtime::MULTI_CALL_COMMAND) {
        return child(args.get(2).map(String::as_str).unwrap_or(""));
    }
    let build_id = auv_runtime::build_id!();
    let cli = Cli::parse();
    auv_runtime::init_tracing();
    let exe = match std::env::current_exe() {
        Ok(exe) => exe,
        Err(e) => {
            auv_console::errln!("auv: cannot find its own executable: {e}");
            return ExitCode::from(EXIT_FAILED);
        }
    };
    let (launch, one_executable) = match cli.command {
        None => (source_file(DEFAULT_LAUNCH), false),
        Some(Command::Run {
            launch,
            one_executable,
        }) => (
            launch.unwrap_or_else(|| source_file(DEFAULT_LAUNCH)),
            one_executable,
        ),
        Some(Command::Recover {
            file,
            output,
            replace,
        }) => return recover(&file, output.as_deref(), replace),
        Some(Command::Campaign {
            action: Some(CampaignAction::Merge { dirs, out }),
            ..
        }) => return campaign::merge(&dirs, &out),
        Some(Command::Campaign {
            action: None,
            file,
            out,
            jobs,
            keep_logs,
            in_process,
            shard,
        }) => {
            let how = campaign::CampaignRuns {
                jobs,
                keep_logs: keep_logs.as_deref(),
                in_process,
                shard: shard.as_deref(),
            };
            let Some(file) = file else {
                auv_console::errln!("auv: campaign: give a campaign file, or `merge DIR...`");
                return ExitCode::from(EXIT_USAGE);
            };
            return campaign::campaign(&file, out, &how, exe);
        }
        Some(Command::Report {
            files,
            compare,
            out,
        }) => {
            return report(&auv_report::ReportOptions {
                files,
                compare,
                out,
            })
        }
        Some(Command::Replay {
            file,
            process,
            launch,
            set,
        }) => return replay(file, &process, launch, set, exe),
        Some(Command::BenchPeer { transport, at, cpu }) => {
            return match auv_bench::floor::peer(&transport, &at, &cpu) {
                Ok(()) => ExitCode::SUCCESS,
                Err(e) => {
                    auv_console::errln!("auv bench-peer: {e}");
                    ExitCode::from(EXIT_FAILED)
                }
            }
        }
        Some(Command::Bench {
            scenario,
            json,
            quick,
        }) => return bench(exe, scenario, &json, quick),
    };
    if !one_executable {
        if let Some(supervisor) = per_process_supervisor(&exe, build_id) {
            use std::os::unix::process::CommandExt;
            // Only returns when the executable could not be started.
            let error = std::process::Command::new(&supervisor).arg(&launch).exec();
            tracing::warn!(
                "starting {}: {error}; playing every role",
                supervisor.display()
            );
        }
    }
    ExitCode::from(run_and_report(
        &launch,
        &RunOptions::new(Programs::MultiCall(exe)),
    ))
}
