//! `auv-plant`: the plant process, the clock of a run, as an executable of its own. Its code is
//! `src/child/plant.rs`, which `auv` also plays as `auv child plant`; this executable adds
//! the build identity by which a supervisor of the same build knows it.

#[path = "../child/plant.rs"]
mod plant;

fn main() -> std::process::ExitCode {
    auv_runtime::build_id!();
    plant::main()
}
