//! `auv-planner`: the guidance process, as an executable of its own. Its code is
//! `src/child/planner.rs`, which `auv` also plays as `auv child planner`; this executable
//! adds the build identity by which a supervisor of the same build knows it.

#[path = "../child/planner.rs"]
mod planner;

fn main() -> std::process::ExitCode {
    auv_runtime::build_id!();
    planner::main()
}
