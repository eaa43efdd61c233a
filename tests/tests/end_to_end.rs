//! The whole stack as real processes: `auv run` on short scenarios, checked from the outside
//! (exit code, summary, the MCAP read back, what is left on the machine).

use auv_tests::{
    check_log_times, cycles, leftovers, python_check, run_auv, topic_samples, unix_now_ns,
    without_stamps, ExpectedClock, Scratch, SHORT_MISSION as SHORT,
};
use std::path::Path;

const AUV: &str = env!("CARGO_BIN_EXE_auv");

/// Every topic of a run, and who publishes the per-process ones.
const PIPELINE_TOPICS: [&str; 5] = [
    "auv/nav_state",
    "auv/obstacle_truth",
    "auv/obstacle_tracks",
    "auv/guidance",
    "auv/fin_command",
];
const TIMING_TOPICS: [&str; 4] = [
    "auv/stage_timing/plant",
    "auv/stage_timing/sonar",
    "auv/stage_timing/planner",
    "auv/stage_timing/autopilot",
];

#[test]
fn a_run_is_complete_consistent_and_deterministic() {
    let scratch = Scratch::new("e2e");
    let launch = scratch.write("short.toml", SHORT);
    let first = run_auv(Path::new(AUV), &launch, &scratch.path);
    assert_eq!(first.code, Some(0), "{}\n{}", first.stdout, first.stderr);
    assert!(
        first.stdout.contains("mission complete"),
        "{}",
        first.stdout
    );
    let run_id = first.run_id.clone().expect("run id in the summary");
    assert_eq!(leftovers(&run_id), Vec::<std::path::PathBuf>::new());
    let log = first.log.clone().expect("log path in the summary");
    let topics = topic_samples(&log);

    // One sample per cycle on every pipeline topic, cycles 0..n consecutive.
    let n = topics["auv/nav_state"].len();
    assert!(n > 100, "only {n} cycles");
    let expected: Vec<u64> = (0..n as u64).collect();
    for topic in PIPELINE_TOPICS.iter().chain(&TIMING_TOPICS) {
        assert_eq!(cycles(&topics[*topic]), expected, "{topic}");
    }
    // The vehicle reached the last waypoint (within the acceptance radius).
    let last = topics["auv/nav_state"].last().expect("samples");
    let p: Vec<f64> = last["position_m"]
        .as_array()
        .expect("array")
        .iter()
        .map(|v| v.as_f64().expect("number"))
        .collect();
    let d = ((p[0] - 120.0).powi(2) + p[1].powi(2) + (p[2] - 30.0).powi(2)).sqrt();
    assert!(d <= 10.0 + 0.5, "ended {d:.2} m from the waypoint");
    assert_eq!(
        topics["auv/guidance"].last().expect("guidance")["status"],
        1
    );
    // The supervisor's events bracket the run (deadline misses, which depend on the machine's
    // load, may come between).
    const DEADLINE_MISS: u64 = 5;
    let events: Vec<&str> = topics["auv/supervisor_event"]
        .iter()
        .filter(|e| e["kind"].as_u64() != Some(DEADLINE_MISS))
        .map(|e| e["text"].as_str().expect("text"))
        .collect();
    assert_eq!(events.len(), 2, "{events:?}");
    assert!(events[0].starts_with("run "), "{events:?}");
    assert!(events[1] == "mission complete", "{events:?}");
    // The same events as log lines for people (Foxglove's `foxglove.Log`).
    let lines = &topics["auv/log"];
    let last_line = lines.last().expect("log lines");
    assert!(
        last_line["message"]
            .as_str()
            .expect("message")
            .ends_with("mission complete"),
        "{last_line}"
    );
    assert_eq!(last_line["level"], 2, "INFO");
    assert_eq!(lines.len(), topics["auv/supervisor_event"].len());

    let mut expect: Vec<&str> = PIPELINE_TOPICS.to_vec();
    expect.extend(TIMING_TOPICS);
    if let Some(report) = python_check(&log, &expect) {
        assert!(report.contains("messages on"), "{report}");
    }

    // Lockstep is deterministic: a second run gives the same samples, stamps aside.
    let second = run_auv(Path::new(AUV), &launch, &scratch.path);
    assert_eq!(second.code, Some(0), "{}\n{}", second.stdout, second.stderr);
    let again = topic_samples(&second.log.expect("log"));
    for topic in PIPELINE_TOPICS {
        assert!(
            without_stamps(&topics[topic]) == without_stamps(&again[topic]),
            "{topic} differs between two runs"
        );
    }
    assert_ne!(second.run_id, first.run_id);
}

/// `auv run` on a bad launch: (file content or None for a missing file, expected text in the
/// one-line message).
fn check_refused(content: Option<&str>, message: &str) {
    let scratch = Scratch::new("refused");
    let launch = match content {
        Some(text) => scratch.write("bad.toml", text),
        None => scratch.path.join("missing.toml"),
    };
    let result = run_auv(Path::new(AUV), &launch, &scratch.path);
    assert_eq!(result.code, Some(2), "{}\n{}", result.stdout, result.stderr);
    let lines: Vec<&str> = result.stderr.lines().collect();
    assert_eq!(lines.len(), 1, "{}", result.stderr);
    assert!(lines[0].contains(message), "{}", lines[0]);
    assert!(
        lines[0].contains(&launch.display().to_string()),
        "{}",
        lines[0]
    );
    assert!(!scratch.path.join("logs").exists(), "no run started");
}

#[test]
fn bad_launch_files_are_refused_before_anything_starts() {
    check_refused(None, "cannot read");
    check_refused(Some("[mission\nname = 1"), "bad.toml:1");
    check_refused(
        Some(&SHORT.replace("time_limit_s = 120.0", "time_limit_s = -1.0")),
        "mission.time_limit_s",
    );
    check_refused(
        Some(&SHORT.replace("radius_m = 10.0", "radius_m = 10.0\ncolour = \"red\"")),
        "unknown field `colour`",
    );
}

#[test]
fn a_real_time_run_is_paced_by_the_wall_clock_and_reports_its_timing() {
    let scratch = Scratch::new("realtime");
    let text = SHORT
        .replace(
            "time_limit_s = 120.0",
            "time_limit_s = 1.5\nclock = \"realtime\"",
        )
        .replace("name = \"short\"", "name = \"rt\"")
        // A starved test machine must not look like a hung process here.
        .replace("[planner]", "[deadlines]\nhang_periods = 40\n\n[planner]");
    let launch = scratch.write("rt.toml", &text);
    let started = std::time::Instant::now();
    let from_ns = unix_now_ns();
    let result = run_auv(Path::new(AUV), &launch, &scratch.path);
    let to_ns = unix_now_ns();
    let wall = started.elapsed().as_secs_f64();
    // The time limit ends it (exit 3) after 1.5 s of simulated and of wall time.
    assert_eq!(result.code, Some(3), "{}\n{}", result.stdout, result.stderr);
    assert!(result.stdout.contains("real time"), "{}", result.stdout);
    assert!(wall >= 1.5, "a real-time run of 1.5 s took {wall:.2} s");
    let log = result.log.expect("log");
    // Its log is on the wall clock, so it lines up with the vehicle's other recordings.
    check_log_times(&log, ExpectedClock::Wall { from_ns, to_ns });
    python_check(&log, &["auv/nav_state", "auv/scene"]);
    let topics = topic_samples(&log);
    let n = topics["auv/nav_state"].len();
    assert_eq!(n, 30, "20 Hz for 1.5 s");
    assert_eq!(
        cycles(&topics["auv/nav_state"]),
        (0..n as u64).collect::<Vec<_>>()
    );
    let report: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(log.with_extension("timing.json")).expect("timing report"),
    )
    .expect("json");
    let stages: Vec<&str> = report["stages"]
        .as_array()
        .expect("stages")
        .iter()
        .map(|s| s["process"].as_str().expect("name"))
        .collect();
    assert_eq!(stages, ["plant", "sonar", "planner", "autopilot", "logger"]);
    let e2e = report["end_to_end"]["samples"].as_u64().expect("samples")
        + report["end_to_end_misses"].as_u64().expect("misses");
    assert!(
        e2e >= n as u64,
        "every cycle has an end-to-end figure or a miss: {e2e} of {n}"
    );
    assert_eq!(
        leftovers(result.run_id.as_deref().expect("run id")),
        Vec::<std::path::PathBuf>::new()
    );
}

/// Fig. 17 in lockstep at the slowest rates a launch file may ask for: each runs to its end,
/// the mission complete, with no process called hung or restarted (the hang limits are wall
/// time, not periods, in lockstep), and at 10 Hz clear of both obstacles. (Control at 1 Hz
/// is not the point; 50 Hz, 1 kHz and 10 kHz are measured in the closing figures, too long for
/// a test.)
#[test]
fn fig17_at_1_hz_and_10_hz_runs_to_its_end_without_a_stall() {
    let scratch = Scratch::new("slow-rates");
    let fig17 =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("launch/fig17.toml"))
            .expect("fig17");
    for rate in [1, 10] {
        let text = fig17
            .lines()
            .map(|l| {
                if l.starts_with("control_rate_hz") {
                    format!("control_rate_hz = {rate}.0")
                } else {
                    l.to_string()
                }
            })
            .collect::<Vec<_>>()
            .join("\n");
        let launch = scratch.write(&format!("fig17_{rate}hz.toml"), &text);
        let done = run_auv(Path::new(AUV), &launch, &scratch.path);
        let all = format!("{}\n{}", done.stdout, done.stderr);
        assert_eq!(done.code, Some(0), "{rate} Hz:\n{all}");
        assert!(all.contains("auv: mission complete"), "{rate} Hz:\n{all}");
        for bad in ["answered nothing", "restarted", "died"] {
            assert!(!all.contains(bad), "{rate} Hz: `{bad}` in\n{all}");
        }
        if rate == 10 {
            let clear = all
                .lines()
                .filter(|l| {
                    l.trim_start().starts_with("obstacle ")
                        && l.contains("beyond the vehicle circle")
                })
                .count();
            assert_eq!(clear, 2, "{rate} Hz: both obstacles cleared:\n{all}");
        }
    }
}
