//! `auv-sonar`: the obstacle estimator process, as an executable of its own. Its code is
//! `processes/sonar/src/main.rs`, which `auv` also plays as `auv child sonar`; this executable adds
//! the build identity by which a supervisor of the same build knows it.

#[path = "../../processes/sonar/src/main.rs"]
mod sonar;

fn main() -> std::process::ExitCode {
    auv_runtime::build_id!();
    sonar::main()
}
