//! `auv-autopilot`: the fin autopilot process, as an executable of its own. Its code is
//! `processes/autopilot/src/main.rs`, which `auv` also plays as `auv child autopilot`; this
//! executable adds the build identity by which a supervisor of the same build knows it.

#[path = "../../processes/autopilot/src/main.rs"]
mod autopilot;

fn main() -> std::process::ExitCode {
    auv_runtime::build_id!();
    autopilot::main()
}
