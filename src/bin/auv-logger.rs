//! `auv-logger`: the logger process on its own (see `processes/logger/src/main.rs`, which the `auv`
//! command also plays as `auv child logger`), with the build identity that lets a supervisor of
//! the same build start it.

#[path = "../../processes/logger/src/main.rs"]
mod logger;

fn main() -> std::process::ExitCode {
    auv_runtime::build_id!();
    logger::main()
}
