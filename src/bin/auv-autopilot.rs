//! `auv-autopilot`: the fin autopilot process on its own (see `processes/autopilot/src/main.rs`, which the `auv`
//! command also plays as `auv child autopilot`), with the build identity that lets a supervisor of
//! the same build start it.

#[path = "../../processes/autopilot/src/main.rs"]
mod autopilot;

fn main() -> std::process::ExitCode {
    auv_runtime::build_id!();
    autopilot::main()
}
