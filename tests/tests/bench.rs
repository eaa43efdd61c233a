//! `auv bench --quick` on a short scenario: the suite runs to its end, every row of the table
//! and every target of the project is in its JSON with finite, ordered numbers, and nothing of
//! its runs is left behind. It proves the benchmark works; the numbers of a quick run on a test
//! machine measure nothing and are not checked against the targets (BENCHMARKS.md holds those).
//! And the benchmark's loop without IPC computes what the six processes compute: the same
//! samples, cycle by cycle, as a lockstep run of the same launch file.

use auv_tests::{
    all_run_files, files_of_supervisor, run_auv, topic_samples, Scratch, SHORT_MISSION,
};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

const AUV: &str = env!("CARGO_BIN_EXE_auv");

/// The rows a suite must measure: (group, the start of the row's name).
const ROWS: &[(&str, &str)] = &[
    ("floor", "iceoryx2 busy-poll one-way, same core"),
    ("floor", "iceoryx2 busy-poll one-way, across cores"),
    ("floor", "iceoryx2 event one-way, same core"),
    ("floor", "iceoryx2 event one-way, across cores"),
    ("floor", "unix socket one-way, same core"),
    ("floor", "unix socket one-way, across cores"),
    ("stack", "50 Hz: end to end"),
    ("stack", "50 Hz: hop into plant"),
    ("stack", "50 Hz: hop into sonar"),
    ("stack", "50 Hz: hop into planner"),
    ("stack", "50 Hz: hop into autopilot"),
    ("stack", "1 kHz: end to end"),
    ("stack", "lockstep speed, six processes"),
    ("in process", "lockstep speed, one process without IPC"),
    ("stack", "lockstep wall time / without IPC"),
    ("stack", "start-up"),
    ("memory", "auv run: auv-plant"),
    ("memory", "auv run: auv-sonar"),
    ("memory", "auv run: auv-planner"),
    ("memory", "auv run: auv-autopilot"),
    ("memory", "auv run: auv-logger"),
    ("memory", "auv run: auv-supervisor"),
    ("memory", "one executable: auv-logger"),
    ("memory", "one executable: auv-supervisor"),
    ("switches", "lockstep: auv-plant"),
    ("in process", "planner step, 1 obstacles"),
    ("in process", "planner step, 4 obstacles"),
    ("in process", "planner step, 16 obstacles"),
    ("in process", "logger into compressed MCAP"),
];

/// The targets of the project, by the start of their names.
const TARGETS: &[&str] = &[
    "50 Hz end-to-end p99",
    "1 kHz deadline misses",
    "lockstep speed",
    "lockstep wall time against no IPC",
    "start-up",
    "largest resident set",
    "planner step, 16 obstacles",
    "logger throughput",
];

/// Every file of a run in `/dev/shm` and the iceoryx2 root whose supervisor is gone.
fn stale_files() -> Vec<PathBuf> {
    all_run_files()
        .into_iter()
        .filter(|(pid, _)| !Path::new(&format!("/proc/{pid}")).exists())
        .map(|(_, path)| path)
        .collect()
}

fn check_row(row: &Value, group: &str, name: &str) {
    let what = format!("{group} / {name}: {row}");
    if let Some(d) = row["latency"].as_object() {
        let q: Vec<f64> = ["p50_us", "p99_us", "p999_us", "max_us"]
            .iter()
            .map(|k| d[*k].as_f64().unwrap_or(f64::NAN))
            .collect();
        assert!(q.iter().all(|v| v.is_finite() && *v > 0.0), "{what}");
        assert!(
            q.windows(2).all(|w| w[0] <= w[1]),
            "quantiles out of order: {what}"
        );
    } else {
        let v = row["value"].as_f64().unwrap_or(f64::NAN);
        // Counts of wake-ups may be zero; everything else is a positive measurement.
        let least = if group == "switches" {
            0.0
        } else {
            f64::MIN_POSITIVE
        };
        assert!(v.is_finite() && v >= least, "{what}");
    }
}

#[test]
fn a_quick_bench_measures_every_row_and_target_and_leaves_nothing() {
    let before = stale_files();
    let scratch = Scratch::new("bench");
    let scenario = scratch.write("short.toml", SHORT_MISSION);
    let json = scratch.path.join("bench.json");
    let mut auv = Command::new(AUV)
        .args(["bench", "--quick", "--scenario"])
        .arg(&scenario)
        .arg("--json")
        .arg(&json)
        .current_dir(&scratch.path)
        .spawn()
        .expect("auv bench starts");
    let pid = auv.id();
    let status = auv.wait().expect("auv bench ends");
    assert!(status.success(), "auv bench: {status}");

    let text = std::fs::read_to_string(&json).expect("the JSON results");
    let report: Value = serde_json::from_str(&text).expect("JSON");
    assert_eq!(report["quick"], Value::Bool(true));
    assert!(report["machine"].as_str().is_some_and(|m| !m.is_empty()));
    let rows = report["rows"].as_array().expect("rows");
    for (group, name) in ROWS {
        let row = rows
            .iter()
            .find(|r| {
                r["group"] == *group && r["name"].as_str().is_some_and(|n| n.starts_with(name))
            })
            .unwrap_or_else(|| panic!("no row {group} / {name} in {text}"));
        check_row(row, group, name);
    }
    let targets = report["targets"].as_array().expect("targets");
    for name in TARGETS {
        let target = targets
            .iter()
            .find(|t| t["name"].as_str().is_some_and(|n| n.starts_with(name)))
            .unwrap_or_else(|| panic!("no target {name} in {text}"));
        let measured = target["measured"].as_f64().unwrap_or(f64::NAN);
        assert!(measured.is_finite() && measured >= 0.0, "{target}");
        assert!(target["met"].is_boolean(), "{target}");
    }

    assert_eq!(
        files_of_supervisor(pid),
        Vec::<PathBuf>::new(),
        "the floor's files"
    );
    let after = stale_files();
    let new: Vec<&PathBuf> = after.iter().filter(|f| !before.contains(f)).collect();
    assert!(new.is_empty(), "files of ended runs left: {new:?}");
}

/// A sample as JSON without its publish stamp, the one field that differs between two runs.
fn unstamped(mut sample: Value) -> Value {
    if let Some(header) = sample.get_mut("header").and_then(Value::as_object_mut) {
        header.remove("publish_ns");
    }
    sample
}

#[test]
fn the_loop_without_ipc_computes_what_the_six_processes_compute() {
    let scratch = Scratch::new("bench-same");
    let path = scratch.write("short.toml", SHORT_MISSION);
    let run = run_auv(Path::new(AUV), &path, &scratch.path);
    assert_eq!(run.code, Some(0), "{}\n{}", run.stdout, run.stderr);
    let logged = topic_samples(&run.log.expect("the run's log"));

    let launch = auv_launch::LaunchFile::parse(&path, SHORT_MISSION).expect("launch file");
    let file = std::fs::File::create(scratch.path.join("inprocess.mcap")).expect("file");
    let mut sink =
        auv_logger::McapSink::new(std::io::BufWriter::new(file), Default::default()).expect("sink");
    let mut computed: Vec<[Value; 4]> = Vec::new();
    let done = auv_bench::inprocess::run_in_process(&launch, &path, &mut sink, |n, t, g, f| {
        let json = |v: serde_json::Result<Value>| unstamped(v.expect("JSON"));
        computed.push([
            json(serde_json::to_value(n)),
            json(serde_json::to_value(t)),
            json(serde_json::to_value(g)),
            json(serde_json::to_value(f)),
        ]);
    })
    .expect("the loop runs");
    sink.finish().expect("the log closes");
    assert!(done.cycles > 100, "{done:?}");

    let topics = [
        "auv/nav_state",
        "auv/obstacle_tracks",
        "auv/guidance",
        "auv/fin_command",
    ];
    for (i, topic) in topics.iter().enumerate() {
        let recorded: Vec<Value> = logged
            .get(*topic)
            .unwrap_or_else(|| panic!("no {topic} in the log: {:?}", logged.keys()))
            .iter()
            .cloned()
            .map(unstamped)
            .collect();
        // The plant publishes one navigation state more than the loop computes from: the state
        // after the last cycle.
        assert!(
            recorded.len() >= computed.len(),
            "{topic}: {} against {}",
            recorded.len(),
            computed.len()
        );
        for (cycle, row) in computed.iter().enumerate() {
            assert_eq!(row[i], recorded[cycle], "{topic}, cycle {cycle}");
        }
    }
}
