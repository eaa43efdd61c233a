//! `auv-autopilot`: the fin autopilot process, as an executable of its own. Its code is
//! `src/child/autopilot.rs`, which `auv` also plays as `auv child autopilot`; this
//! executable adds the build identity by which a supervisor of the same build knows it.

#[path = "../child/autopilot.rs"]
mod autopilot;

fn main() -> std::process::ExitCode {
    auv_runtime::build_id!();
    autopilot::main()
}
