//! `auv`: the command of the AUV control stack.
//!
//! `auv run [LAUNCH_FILE]` runs a launch file (default `launch/default.toml`) through the
//! supervisor and prints the run's summary; `auv recover FILE` finishes a log whose logger was
//! killed; `cargo run --release` with no arguments does that
//! for the default scenario. The same executable also plays every process of a run
//! (`auv child plant --run-id ...`), so one build gives a complete stack: the modules below are
//! the processes' own `main.rs` files, compiled into this command as well as into their
//! separate executables.

use auv_supervisor::{run_and_report, Programs, RunOptions, EXIT_FAILED, EXIT_USAGE};
use clap::{Parser, Subcommand};
use ipc_types::ProcessKind;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[path = "../processes/autopilot/src/main.rs"]
mod autopilot;
#[path = "../processes/logger/src/main.rs"]
mod logger;
#[path = "../processes/planner/src/main.rs"]
mod planner;
#[path = "../processes/plant/src/main.rs"]
mod plant;
#[path = "../processes/sonar/src/main.rs"]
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

#[derive(Subcommand)]
enum Command {
    /// Run a launch file to the end of its mission and print the summary.
    Run {
        /// The launch file (TOML); default: launch/default.toml.
        launch: Option<PathBuf>,
    },
    /// Turn a log whose logger was killed into a finished, indexed file (in place, or into
    /// --output).
    Recover {
        file: PathBuf,
        /// Where to write the recovered log; default: replace FILE.
        #[arg(long, short)]
        output: Option<PathBuf>,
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
}

fn bench(exe: PathBuf, scenario: Option<PathBuf>, json: &Path, quick: bool) -> ExitCode {
    let scenario = scenario.unwrap_or_else(|| source_file("launch/fig17.toml"));
    let scratch = std::env::temp_dir().join(format!("auv-bench-{}", std::process::id()));
    let options = if quick {
        auv_bench::SuiteOptions::quick(exe, scenario, scratch.clone())
    } else {
        auv_bench::SuiteOptions::full(exe, scenario, scratch.clone())
    };
    let result = auv_bench::run_suite(&options, |what| eprintln!("auv bench: {what}"));
    let _ = std::fs::remove_dir_all(&scratch);
    match result {
        Ok(report) => {
            print!("{report}");
            if let Err(e) = auv_bench::write_json(&report, json) {
                eprintln!("auv: {}: {e}", json.display());
                return ExitCode::from(EXIT_FAILED);
            }
            println!("results: {}", json.display());
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("auv bench: {e}");
            ExitCode::from(EXIT_FAILED)
        }
    }
}

fn recover(file: &Path, output: Option<&Path>) -> ExitCode {
    let options = auv_logger::SinkOptions::default();
    let result = match output {
        Some(out) => auv_logger::recover(file, out, &options),
        None => auv_logger::recover_in_place(file, &options),
    };
    match result {
        Ok(r) => {
            let state = if r.was_finished {
                "finished already"
            } else {
                "unfinished"
            };
            println!(
                "auv: {} ({state}): {} messages on {} channels up to {:.3} s, {} metadata records -> {}",
                file.display(),
                r.messages,
                r.channels,
                r.last_log_time_ns as f64 / 1e9,
                r.metadata,
                output.unwrap_or(file).display()
            );
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("auv: {}: {e}", file.display());
            ExitCode::from(EXIT_FAILED)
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
            eprintln!("auv: unknown process `{name}`");
            ExitCode::from(EXIT_USAGE)
        }
    }
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().collect();
    if args.get(1).map(String::as_str) == Some(auv_runtime::MULTI_CALL_COMMAND) {
        return child(args.get(2).map(String::as_str).unwrap_or(""));
    }
    let cli = Cli::parse();
    auv_runtime::init_tracing();
    let exe = || match std::env::current_exe() {
        Ok(exe) => Ok(exe),
        Err(e) => {
            eprintln!("auv: cannot find its own executable: {e}");
            Err(ExitCode::from(EXIT_FAILED))
        }
    };
    let launch = match cli.command {
        None | Some(Command::Run { launch: None }) => source_file(DEFAULT_LAUNCH),
        Some(Command::Run { launch: Some(path) }) => path,
        Some(Command::Recover { file, output }) => return recover(&file, output.as_deref()),
        Some(Command::BenchPeer { transport, at, cpu }) => {
            return match auv_bench::floor::peer(&transport, &at, &cpu) {
                Ok(()) => ExitCode::SUCCESS,
                Err(e) => {
                    eprintln!("auv bench-peer: {e}");
                    ExitCode::from(EXIT_FAILED)
                }
            }
        }
        Some(Command::Bench {
            scenario,
            json,
            quick,
        }) => {
            return match exe() {
                Ok(exe) => bench(exe, scenario, &json, quick),
                Err(code) => code,
            }
        }
    };
    let exe = match exe() {
        Ok(exe) => exe,
        Err(code) => return code,
    };
    ExitCode::from(run_and_report(
        &launch,
        &RunOptions::new(Programs::MultiCall(exe)),
    ))
}
