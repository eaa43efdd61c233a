//! `auv`: the command of the AUV control stack.
//!
//! `auv run [LAUNCH_FILE]` runs a launch file (default `launch/default.toml`) through the
//! supervisor and prints the run's summary; `auv recover FILE` finishes a log whose logger was
//! killed; `auv report LOG [--compare OTHER] [--out DIR]` prints a logged run's metrics and
//! draws its plots; `cargo run --release` with no arguments runs the default scenario. The same executable also plays every process of a run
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

fn report(options: &auv_report::ReportOptions) -> ExitCode {
    match auv_report::report(options) {
        Ok(report) => {
            print!("{}", report.text);
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("auv: {e}");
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

/// The default launch file: in the working directory, else in the source tree this was built
/// from.
fn default_launch() -> PathBuf {
    let here = PathBuf::from(DEFAULT_LAUNCH);
    if here.exists() {
        return here;
    }
    Path::new(env!("CARGO_MANIFEST_DIR")).join(DEFAULT_LAUNCH)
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
    let launch = match cli.command {
        None | Some(Command::Run { launch: None }) => default_launch(),
        Some(Command::Run { launch: Some(path) }) => path,
        Some(Command::Recover { file, output }) => return recover(&file, output.as_deref()),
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
    };
    let exe = match std::env::current_exe() {
        Ok(exe) => exe,
        Err(e) => {
            eprintln!("auv: cannot find its own executable: {e}");
            return ExitCode::from(EXIT_FAILED);
        }
    };
    ExitCode::from(run_and_report(
        &launch,
        &RunOptions::new(Programs::MultiCall(exe)),
    ))
}
