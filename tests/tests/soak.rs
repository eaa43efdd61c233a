//! The soak of `scripts/soak`, shortened for CI: two minutes of the Fig. 17 mission in real
//! time (made longer than the soak, so it runs into its time limit with the same processes
//! throughout), watched by the same driver ([`auv_tests::soak`]). Every cycle runs, no stage
//! misses its budget and no command the end-to-end deadline, no process grows its anonymous
//! memory after a 10 s warm-up beyond [`auv_tests::soak::anon_growth_allowed_kb`] (noise only
//! for the control loop; for the supervisor and the logger, what they keep per cycle and per
//! chunk by design), and nothing of the run is left afterwards. A failure prints the whole
//! report: each miss with what the machine itself did at that moment (a stall of the control
//! loop's CPU, the logger waiting for a CPU).

use auv_tests::soak::{run_soak, SoakOptions, SoakReport};
use auv_tests::Scratch;
use std::path::Path;
use std::time::Duration;

const AUV: &str = env!("CARGO_BIN_EXE_auv");
/// Long enough for 5,400 cycles after the warm-up at 50 Hz, short enough for CI.
const DURATION: Duration = Duration::from_secs(120);
/// The processes of a run, as the report names them.
const PROCESSES: [&str; 6] = [
    "supervisor",
    "logger",
    "plant",
    "sonar",
    "planner",
    "autopilot",
];

/// Asserts that `report` shows a sound run: [`SoakReport::problems`] (the soak's own checks)
/// finds nothing, and every process of the run was watched from start-up to the end.
fn check(report: &SoakReport) {
    let names: Vec<&str> = report.processes.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, PROCESSES, "{report}");
    let problems = report.problems();
    assert!(problems.is_empty(), "{}\n{report}", problems.join("\n"));
}

#[test]
fn two_minutes_in_real_time_without_a_miss_or_growth() {
    let scratch = Scratch::new("soak");
    let report = run_soak(&SoakOptions::new(Path::new(AUV), DURATION, &scratch.path))
        .expect("the soak runs");
    println!("{report}");
    check(&report);
}
