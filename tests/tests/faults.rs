//! Faults injected from the launch file, and the supervisor's responses: each fault is detected
//! in time, the configured response happens, the mission completes (or ends in the safe state)
//! and the log records it.

use auv_tests::{leftovers, run_auv, topic_samples, without_stamps, RunResult, Scratch};
use serde_json::Value;
use std::path::Path;

const AUV: &str = env!("CARGO_BIN_EXE_auv");

/// A straight 90 m leg at 30 m depth at 20 Hz with an obstacle beside it.
const MISSION: &str = r#"
[mission]
name = "faults"
control_rate_hz = 20.0
time_limit_s = 120.0

[vehicle]
position_m = [0.0, 0.0, 30.0]

[planner]
waypoints_m = [[0.0, 0.0, 30.0], [90.0, 0.0, 30.0]]
acceptance_radius_m = 10.0
vehicle_radius_m = 5.0
avoidance_radius_m = 40.0
max_pitch_cmd_deg = 30.0
algorithm = { kind = "vff", attract_magnitude = 1.0, track_magnitude = 0.5, repulse_magnitude = 2.0 }

[[obstacles]]
id = 1
position_m = [45.0, 30.0, 30.0]
radius_m = 10.0
"#;

/// Fault cycle of the kill tests: 10 s at 20 Hz.
const FAULT_AT_S: f64 = 10.0;
const FAULT_CYCLE: u64 = 200;

fn run_with(scratch: &Scratch, name: &str, extra: &str) -> RunResult {
    let launch = scratch.write(&format!("{name}.toml"), &format!("{MISSION}\n{extra}"));
    let result = run_auv(Path::new(AUV), &launch, &scratch.path);
    if let Some(id) = &result.run_id {
        assert_eq!(
            leftovers(id),
            Vec::<std::path::PathBuf>::new(),
            "{name}: files left"
        );
    }
    result
}

/// The supervisor events of a run's log: (cycle, kind, text).
fn events(log: &Path) -> Vec<(u64, u64, String)> {
    topic_samples(log)
        .get("auv/supervisor_event")
        .map(|events| {
            events
                .iter()
                .map(|e| {
                    (
                        e["header"]["cycle"].as_u64().expect("cycle"),
                        e["kind"].as_u64().expect("kind"),
                        e["text"].as_str().expect("text").to_string(),
                    )
                })
                .collect()
        })
        .unwrap_or_default()
}

const PROCESS_EXITED: u64 = 3;
const LOG_RECOVERED: u64 = 11;

fn cycles_of(samples: &std::collections::BTreeMap<String, Vec<Value>>, topic: &str) -> Vec<u64> {
    auv_tests::cycles(&samples[topic])
}
const PROCESS_RESTARTED: u64 = 6;
const RUN_ABORTED: u64 = 4;
const PROCESS_HUNG: u64 = 7;
const DEADLINE_MISS: u64 = 5;

/// The pipeline topics whose samples must not change when a process is killed and restarted
/// in lockstep.
const PIPELINE: [&str; 4] = [
    "auv/nav_state",
    "auv/obstacle_truth",
    "auv/guidance",
    "auv/fin_command",
];

#[test]
fn a_killed_child_is_restarted_and_the_mission_completes_unchanged() {
    let scratch = Scratch::new("kill");
    let baseline = run_with(&scratch, "baseline", "");
    assert_eq!(
        baseline.code,
        Some(0),
        "{}\n{}",
        baseline.stdout,
        baseline.stderr
    );
    let reference = topic_samples(&baseline.log.expect("log"));
    for process in ["plant", "sonar", "planner", "autopilot", "logger"] {
        let fault =
            format!("[[faults]]\nat_s = {FAULT_AT_S}\nprocess = \"{process}\"\nkind = \"kill\"\n");
        let result = run_with(&scratch, process, &fault);
        assert_eq!(
            result.code,
            Some(0),
            "{process}: {}\n{}",
            result.stdout,
            result.stderr
        );
        assert!(
            !result.stdout.contains("COLLISION"),
            "{process}: {}",
            result.stdout
        );
        // The log the supervisor names last holds the end of the run (a restarted logger writes
        // a new file).
        let logs: Vec<&str> = result
            .stdout
            .lines()
            .filter_map(|l| l.trim().strip_prefix("log "))
            .collect();
        let last_log = scratch.path.join(logs.last().expect("a log").trim());
        let events = events(&last_log);
        let died = events
            .iter()
            .find(|e| e.1 == PROCESS_EXITED)
            .unwrap_or_else(|| panic!("{process}: no death in {events:?}"));
        assert!(
            died.2.starts_with(process) && died.2.contains("signal 9"),
            "{process}: {died:?}"
        );
        assert!(
            died.0 + 2 >= FAULT_CYCLE && died.0 <= FAULT_CYCLE + 2,
            "{process}: detected at cycle {}",
            died.0
        );
        assert!(
            events
                .iter()
                .any(|e| e.1 == PROCESS_RESTARTED && e.2.starts_with(process)),
            "{process}: {events:?}"
        );
        let samples = topic_samples(&last_log);
        match process {
            // A restarted logger writes a new file; the dead one's is recovered into a finished
            // file that a strict reader opens, holding nothing after the kill.
            "logger" => {
                let first_log = scratch.path.join(logs[0].trim());
                assert!(events.iter().any(|e| e.1 == LOG_RECOVERED), "{events:?}");
                auv_tests::python_check(&first_log, &[]);
                let before = topic_samples(&first_log);
                let written = cycles_of(&before, "auv/nav_state");
                let last = written.last().copied().unwrap_or(0);
                assert!(
                    last <= FAULT_CYCLE,
                    "logger: the first file goes on after the kill, to {last}"
                );
                // The run is held while the logger is restarted: the new file goes on from the
                // cycle the kill came at, so all that is lost is what the dead logger had not
                // flushed (at most a second: 20 cycles at 20 Hz), and every cycle after it is
                // in the new file, once.
                let after = cycles_of(&samples, "auv/nav_state");
                let first_after = after.first().copied().expect("the new file holds cycles");
                assert!(
                    first_after <= FAULT_CYCLE + 1 && first_after <= last + 21,
                    "logger: the new file starts at {first_after}, the old one ends at {last}"
                );
                assert_eq!(
                    after,
                    (first_after..first_after + after.len() as u64).collect::<Vec<_>>(),
                    "logger: the new file's cycles"
                );
                assert!(
                    after.last()
                        == Some(
                            &cycles_of(&reference, "auv/nav_state")
                                [reference["auv/nav_state"].len() - 1]
                        )
                );
            }
            // A restarted plant publishes the cycle it resumes at once more, from the state the
            // supervisor last saw (the log keeps it once); its speed loop's integral starts
            // again from zero. A restarted planner or autopilot loses its filters' and loops'
            // state (the autopilot starts from the fins' angles). So the path may differ by a
            // little.
            "plant" | "planner" | "autopilot" => {
                let navs = &samples["auv/nav_state"];
                for topic in PIPELINE {
                    let cycles = cycles_of(&samples, topic);
                    let mut unique = cycles.clone();
                    unique.dedup();
                    assert_eq!(cycles, unique, "{process}: {topic} has a cycle twice");
                }
                let cycles: Vec<u64> = navs
                    .iter()
                    .map(|n| n["header"]["cycle"].as_u64().expect("cycle"))
                    .collect();
                assert_eq!(
                    cycles,
                    (0..cycles.len() as u64).collect::<Vec<_>>(),
                    "{process}: cycles"
                );
                for (a, b) in navs.iter().zip(&reference["auv/nav_state"]) {
                    for i in 0..3 {
                        let d = a["position_m"][i].as_f64().expect("x")
                            - b["position_m"][i].as_f64().expect("x");
                        assert!(
                            d.abs() < 0.5,
                            "{process}: {d} m off at cycle {}",
                            a["header"]["cycle"]
                        );
                    }
                }
            }
            // Lockstep holds the run while the fault is dealt with: the vehicle never notices.
            _ => {
                for topic in PIPELINE {
                    assert!(
                        without_stamps(&samples[topic]) == without_stamps(&reference[topic]),
                        "{process}: {topic} changed"
                    );
                }
            }
        }
    }
}

#[test]
fn restarts_used_up_or_an_abort_response_end_in_the_safe_state() {
    let scratch = Scratch::new("abort");
    for (name, extra) in [
        ("abort", "[responses.sonar]\naction = \"abort\"\n"),
        ("used-up", "[responses.sonar]\nmax_restarts = 0\n"),
    ] {
        let fault = format!(
            "{extra}\n[[faults]]\nat_s = {FAULT_AT_S}\nprocess = \"sonar\"\nkind = \"kill\"\n"
        );
        let result = run_with(&scratch, name, &fault);
        assert_eq!(
            result.code,
            Some(4),
            "{name}: {}\n{}",
            result.stdout,
            result.stderr
        );
        assert!(
            result.stdout.contains("aborted"),
            "{name}: {}",
            result.stdout
        );
        let log = result.log.expect("log");
        let events = events(&log);
        assert!(
            events.iter().any(|e| e.1 == RUN_ABORTED),
            "{name}: {events:?}"
        );
        // The plant's last timing sample reports the safe state, and its fins went to it.
        let samples = topic_samples(&log);
        let plant = &samples["auv/stage_timing/plant"];
        let last: &Value = plant.last().expect("plant timing");
        assert_eq!(last["end_reason"], 3, "{name}");
        assert_ne!(
            last["flags"].as_u64().expect("flags") & 8,
            0,
            "{name}: safe state flag"
        );
        let stern = samples["auv/nav_state"].last().expect("nav")["stern_rad"]
            .as_f64()
            .expect("stern");
        assert!(
            stern < 0.0,
            "{name}: the stern plane moves to rise, got {stern}"
        );
    }
}

#[test]
fn a_hung_autopilot_in_real_time_is_seen_the_plant_holds_and_the_run_goes_on() {
    let scratch = Scratch::new("hang");
    // 15 periods (0.75 s) to call a process hung: within the 1 s hang, and well above what a
    // loaded test machine pauses a process for.
    let extra = "[deadlines]\nhang_periods = 15\n\n[responses.autopilot]\naction = \"degrade\"\n\n[[faults]]\nat_s = 0.5\nprocess = \"autopilot\"\nkind = \"hang\"\nduration_s = 1.0\n";
    let text = MISSION.replace(
        "time_limit_s = 120.0",
        "time_limit_s = 2.5\nclock = \"realtime\"",
    );
    let launch = scratch.write("hang.toml", &format!("{text}\n{extra}"));
    let result = run_auv(Path::new(AUV), &launch, &scratch.path);
    assert_eq!(result.code, Some(3), "{}\n{}", result.stdout, result.stderr);
    let log = result.log.expect("log");
    let events = events(&log);
    let hung = events
        .iter()
        .find(|e| e.1 == PROCESS_HUNG)
        .unwrap_or_else(|| panic!("no hang event in {events:?}"));
    assert!(hung.2.starts_with("autopilot"), "{hung:?}");
    let samples = topic_samples(&log);
    // Misses are recorded from the first late cycle: the plant flags every cycle it held.
    let held: Vec<u64> = samples["auv/stage_timing/plant"]
        .iter()
        .filter(|t| t["flags"].as_u64().expect("flags") & 1 != 0)
        .map(|t| t["header"]["cycle"].as_u64().expect("cycle"))
        .collect();
    // The hang starts at cycle 10 and lasts 20 cycles: from the first cycle the autopilot
    // cannot answer, every cycle of the hang is held and has its miss event. (A loaded machine
    // may add misses elsewhere; the hang's own are what this checks.)
    let first_late = (10..=12)
        .find(|k| held.contains(k))
        .unwrap_or_else(|| panic!("no held cycle at the hang's start: {held:?}"));
    let hang: Vec<u64> = (first_late..first_late + 15).collect();
    assert!(hang.iter().all(|k| held.contains(k)), "held {held:?}");
    let missed: Vec<u64> = events
        .iter()
        .filter(|e| e.1 == DEADLINE_MISS)
        .map(|e| e.0)
        .collect();
    assert!(
        hang.iter().all(|k| missed.contains(k)),
        "miss events at {missed:?}"
    );
    // The autopilot came back: it answered cycles after the hang.
    let autopilot = &samples["auv/stage_timing/autopilot"];
    let last = autopilot.last().expect("autopilot timing")["header"]["cycle"]
        .as_u64()
        .expect("cycle");
    assert!(last >= 45, "the autopilot answered last at cycle {last}");
    assert_eq!(
        leftovers(result.run_id.as_deref().expect("id")),
        Vec::<std::path::PathBuf>::new()
    );
}

const INVALID_OUTPUT: u64 = 8;
const OUTPUT_DROPPED: u64 = 10;
const INPUT_HELD: u64 = 4;
const FIN_MISSED: u64 = 1;

/// The cycles of `topic`'s timing samples that carry `flag`.
fn flagged(
    samples: &std::collections::BTreeMap<String, Vec<Value>>,
    topic: &str,
    flag: u64,
) -> Vec<u64> {
    samples[topic]
        .iter()
        .filter(|t| t["flags"].as_u64().expect("flags") & flag != 0)
        .map(|t| t["header"]["cycle"].as_u64().expect("cycle"))
        .collect()
}

#[test]
fn slow_corrupt_and_dropped_outputs_are_seen_and_ridden_out() {
    let scratch = Scratch::new("inprocess");
    // A slow sonar: 8 ms more per cycle for 1 s against a 5 ms budget.
    let slow = run_with(&scratch, "slow", "[[faults]]\nat_s = 10.0\nprocess = \"sonar\"\nkind = \"slow\"\nduration_s = 1.0\nlatency_s = 0.008\n");
    assert_eq!(slow.code, Some(0), "{}\n{}", slow.stdout, slow.stderr);
    let log = slow.log.expect("log");
    let report: Value = serde_json::from_str(
        &std::fs::read_to_string(log.with_extension("timing.json")).expect("report"),
    )
    .expect("json");
    let sonar = report["stages"]
        .as_array()
        .expect("stages")
        .iter()
        .find(|s| s["process"] == "sonar")
        .expect("sonar")
        .clone();
    assert!(sonar["misses"].as_u64().expect("misses") >= 20, "{sonar}");
    let misses: Vec<u64> = events(&log)
        .iter()
        .filter(|e| e.1 == DEADLINE_MISS && e.2.contains("sonar"))
        .map(|e| e.0)
        .collect();
    assert!(misses.contains(&FAULT_CYCLE), "{misses:?}");

    // An autopilot whose fin commands are out of range for 1 s: refused, the plant holds.
    let corrupt = run_with(&scratch, "corrupt", "[[faults]]\nat_s = 10.0\nprocess = \"autopilot\"\nkind = \"corrupt\"\nvalue = \"out_of_range\"\nduration_s = 1.0\n");
    assert_eq!(
        corrupt.code,
        Some(0),
        "{}\n{}",
        corrupt.stdout,
        corrupt.stderr
    );
    let log = corrupt.log.expect("log");
    let samples = topic_samples(&log);
    assert!(events(&log)
        .iter()
        .any(|e| e.1 == INVALID_OUTPUT && e.2.starts_with("autopilot")));
    let held = flagged(&samples, "auv/stage_timing/plant", FIN_MISSED);
    assert_eq!(held, (FAULT_CYCLE..FAULT_CYCLE + 20).collect::<Vec<_>>());
    let limit = 23f64.to_radians() + 1e-9;
    assert!(samples["auv/nav_state"].iter().all(|n| n["rudder_rad"]
        .as_f64()
        .expect("rudder")
        .abs()
        <= limit));

    // A planner that publishes nothing for 1 s: the autopilot holds the last guidance, and the
    // same fault gives the same log twice.
    let drop =
        "[[faults]]\nat_s = 10.0\nprocess = \"planner\"\nkind = \"drop\"\nduration_s = 1.0\n";
    let first = run_with(&scratch, "drop", drop);
    assert_eq!(first.code, Some(0), "{}\n{}", first.stdout, first.stderr);
    let log = first.log.expect("log");
    let samples = topic_samples(&log);
    assert!(events(&log)
        .iter()
        .any(|e| e.1 == OUTPUT_DROPPED && e.2.starts_with("planner")));
    assert_eq!(
        flagged(&samples, "auv/stage_timing/autopilot", INPUT_HELD),
        (FAULT_CYCLE..FAULT_CYCLE + 20).collect::<Vec<_>>()
    );
    let second = run_with(&scratch, "drop-again", drop);
    let again = topic_samples(&second.log.expect("log"));
    for topic in PIPELINE {
        assert!(
            without_stamps(&samples[topic]) == without_stamps(&again[topic]),
            "{topic} differs"
        );
    }
}
