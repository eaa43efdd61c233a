//! `auv-planner`: the guidance process, as an executable of its own. Its code is
//! `processes/planner/src/main.rs`, which `auv` also plays as `auv child planner`; this executable
//! adds the build identity by which a supervisor of the same build knows it.

#[path = "../../processes/planner/src/main.rs"]
mod planner;

fn main() -> std::process::ExitCode {
    auv_runtime::build_id!();
    planner::main()
}
