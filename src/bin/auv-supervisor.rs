//! `auv-supervisor LAUNCH_FILE`: runs a launch file with the process executables that sit next
//! to this one (`auv-plant`, `auv-sonar`, ...), each of which must be of this build (the same
//! sources, by the identity the package's build script gives every executable). `auv run`
//! hands its run to this executable when they are all there; otherwise it plays every role
//! itself.

use auv_supervisor::{run_and_report, Programs, RunOptions, EXIT_USAGE};
use std::process::ExitCode;

fn main() -> ExitCode {
    let build_id = *auv_runtime::build_id!();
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
    let options = RunOptions {
        build_id: Some(build_id),
        ..RunOptions::new(Programs::Directory(dir))
    };
    ExitCode::from(run_and_report(std::path::Path::new(path), &options))
}
