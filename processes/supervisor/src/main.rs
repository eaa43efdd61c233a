//! `auv-supervisor LAUNCH_FILE`: runs a launch file with the process executables that sit next
//! to this one (`auv-plant`, `auv-sonar`, ...). The `auv` command does the same with one
//! executable for every role.

use auv_supervisor::{run_and_report, Programs, RunOptions, EXIT_USAGE};
use std::process::ExitCode;

fn main() -> ExitCode {
    auv_runtime::init_tracing();
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [path] = args.as_slice() else {
        eprintln!("usage: auv-supervisor LAUNCH_FILE");
        return ExitCode::from(EXIT_USAGE);
    };
    let dir = match std::env::current_exe() {
        Ok(exe) => exe.parent().map(|p| p.to_path_buf()).unwrap_or_default(),
        Err(e) => {
            eprintln!("auv-supervisor: cannot find its own executable: {e}");
            return ExitCode::from(auv_supervisor::EXIT_FAILED);
        }
    };
    ExitCode::from(run_and_report(
        std::path::Path::new(path),
        &RunOptions::new(Programs::Directory(dir)),
    ))
}
