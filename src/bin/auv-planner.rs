//! `auv-planner`: the guidance process on its own (see `processes/planner/src/main.rs`, which the `auv`
//! command also plays as `auv child planner`), with the build identity that lets a supervisor of
//! the same build start it.

#[path = "../../processes/planner/src/main.rs"]
mod planner;

fn main() -> std::process::ExitCode {
    auv_runtime::build_id!();
    planner::main()
}
