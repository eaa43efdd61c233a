//! `auv-sonar`: the obstacle estimator process, as an executable of its own. Its code is
//! `src/child/sonar.rs`, which `auv` also plays as `auv child sonar`; this executable adds
//! the build identity by which a supervisor of the same build knows it.

#[path = "../child/sonar.rs"]
mod sonar;

fn main() -> std::process::ExitCode {
    auv_runtime::build_id!();
    sonar::main()
}
