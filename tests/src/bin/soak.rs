//! `auv-soak`: the soak of `scripts/soak`. Runs `auv run` in real time on the Fig. 17 mission
//! made as long as the soak ([`auv_tests::soak`]), prints the report (memory of every process
//! at start-up and at the end, deadline misses, log size, what the machine itself did), writes
//! it as JSON beside the log (`<log>.soak.json`) and exits 0 when the run passes the soak's
//! checks ([`auv_tests::soak::SoakReport::problems`]), 1 when it does not, 2 when the soak could
//! not be run.

use auv_tests::soak::{run_soak, SoakOptions};
use clap::Parser;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

#[derive(Parser)]
#[command(about = "A long real-time run of the Fig. 17 mission, watched for misses and growth")]
struct Args {
    /// Real time the run lasts, s.
    #[arg(default_value_t = 3600)]
    duration_s: u64,
    /// Memory this long after the start is the start-up figure, s.
    #[arg(long, default_value_t = 10)]
    warm_up_s: u64,
    /// Working folder: the launch file and the run's log go to DIR/logs/.
    #[arg(long, default_value = ".")]
    dir: PathBuf,
    /// The `auv` executable (default: the one beside this executable).
    #[arg(long)]
    auv: Option<PathBuf>,
    /// The launch file to derive the soak's from (default: launch/fig17.toml).
    #[arg(long)]
    launch: Option<PathBuf>,
}

fn main() -> ExitCode {
    let args = Args::parse();
    let auv = match args.auv {
        Some(auv) => auv,
        None => match std::env::current_exe() {
            Ok(me) => me.with_file_name("auv"),
            Err(e) => {
                eprintln!("auv-soak: cannot find its own executable: {e}");
                return ExitCode::from(2);
            }
        },
    };
    let mut options = SoakOptions::new(&auv, Duration::from_secs(args.duration_s), &args.dir);
    options.warm_up = Duration::from_secs(args.warm_up_s);
    if let Some(launch) = args.launch {
        options.launch = launch;
    }
    eprintln!(
        "auv-soak: {} s of real time with {}",
        args.duration_s,
        auv.display()
    );
    let report = match run_soak(&options) {
        Ok(report) => report,
        Err(e) => {
            eprintln!("auv-soak: {e}");
            return ExitCode::from(2);
        }
    };
    print!("{report}");
    if let Some(log) = report.log_files.first() {
        let json = log.with_extension("soak.json");
        match serde_json::to_string_pretty(&report) {
            Ok(text) => match std::fs::write(&json, text) {
                Ok(()) => println!("  soak report   {}", json.display()),
                Err(e) => eprintln!("auv-soak: writing {}: {e}", json.display()),
            },
            Err(e) => eprintln!("auv-soak: {e}"),
        }
    }
    let problems = report.problems();
    if problems.is_empty() {
        println!(
            "soak passed: every cycle, no deadline miss, no incident, no memory growth after \
             the warm-up beyond what the supervisor and logger keep by design, nothing left"
        );
        ExitCode::SUCCESS
    } else {
        println!("soak FAILED:");
        for p in &problems {
            println!("  {p}");
        }
        ExitCode::from(1)
    }
}
