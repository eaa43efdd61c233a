//! The short soak: a few minutes of the Fig. 17 mission in real time with the same six
//! processes, watched as `scripts/soak` watches its hour ([`auv_tests::soak`]): every cycle
//! ran, nothing for the supervisor to report, nothing left behind, no process grew its memory
//! after the warm-up beyond what it keeps by design, and no deadline miss that the machine
//! does not account for on its own (the control loop's CPU taken away for longer than the
//! cycle could spare, measured by a probe on that CPU while the run flies).

use auv_tests::soak::{run_soak, SoakOptions};
use auv_tests::Scratch;
use std::path::Path;
use std::time::Duration;

const AUV: &str = env!("CARGO_BIN_EXE_auv");

/// Real time the short soak flies, s.
const SHORT_SOAK_S: u64 = 150;

#[test]
fn a_short_real_time_soak_grows_nothing_leaves_nothing_and_misses_only_in_machine_stalls() {
    let scratch = Scratch::new("short-soak");
    let options = SoakOptions::new(
        Path::new(AUV),
        Duration::from_secs(SHORT_SOAK_S),
        &scratch.path,
    );
    let report = run_soak(&options).expect("the soak runs");
    eprintln!("{report}");
    let problems = report.stack_problems();
    assert!(problems.is_empty(), "{problems:#?}\n{report}");
}
