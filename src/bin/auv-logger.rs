//! `auv-logger`: the logger process, as an executable of its own. Its code is
//! `src/child/logger.rs`, which `auv` also plays as `auv child logger`; this executable
//! adds the build identity by which a supervisor of the same build knows it.

#[path = "../child/logger.rs"]
mod logger;

fn main() -> std::process::ExitCode {
    auv_runtime::build_id!();
    logger::main()
}
