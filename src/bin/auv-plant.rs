//! `auv-plant`: the plant process, the clock of a run on its own (see `processes/plant/src/main.rs`, which the `auv`
//! command also plays as `auv child plant`), with the build identity that lets a supervisor of
//! the same build start it.

#[path = "../../processes/plant/src/main.rs"]
mod plant;

fn main() -> std::process::ExitCode {
    auv_runtime::build_id!();
    plant::main()
}
