//! `auv-sonar`: the obstacle estimator process on its own (see `processes/sonar/src/main.rs`, which the `auv`
//! command also plays as `auv child sonar`), with the build identity that lets a supervisor of
//! the same build start it.

#[path = "../../processes/sonar/src/main.rs"]
mod sonar;

fn main() -> std::process::ExitCode {
    auv_runtime::build_id!();
    sonar::main()
}
