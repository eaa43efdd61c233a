//! Logs people and tools can use: the 3D scene topics of a Fig. 17 log, replaying its planner
//! and autopilot against it, a killed logger that loses at most a second of the run (and
//! messages that match their channels' schemas), and a run stopped by SIGINT or SIGTERM that
//! finishes its log, summary and timing.

use auv_logger::scene::{
    SceneConfig, NED_FRAME, POSE_TOPIC, SCENE_TOPIC, TRANSFORM_TOPIC, VEHICLE_FRAME, WORLD_FRAME,
};
use auv_logger::{LogFile, LoggerProcessConfig};
use auv_tests::{
    check_log_times, cycles, leftovers, python_check, python_check_schemas, replay_auv, run_auv,
    topic_samples, ExpectedClock, Scratch, SHORT_MISSION,
};
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

const AUV: &str = env!("CARGO_BIN_EXE_auv");

fn launch(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("launch")
        .join(name)
}

/// The scene topics with the exact names Foxglove gives their schemas.
const SCENE_TOPICS: [(&str, &str); 4] = [
    (SCENE_TOPIC, "foxglove.SceneUpdate"),
    (TRANSFORM_TOPIC, "foxglove.FrameTransform"),
    (POSE_TOPIC, "foxglove.PoseInFrame"),
    ("auv/log", "foxglove.Log"),
];

fn sim_ns(sample: &Value) -> u64 {
    let t = &sample["timestamp"];
    t["sec"].as_u64().expect("sec") * 1_000_000_000 + t["nsec"].as_u64().expect("nsec")
}

fn header_ns(sample: &Value) -> u64 {
    (sample["header"]["sim_time_s"].as_f64().expect("time") * 1e9).round() as u64
}

fn xyz(v: &Value) -> [f64; 3] {
    ["x", "y", "z"].map(|k| v[k].as_f64().expect("component"))
}

fn array3(v: &Value) -> [f64; 3] {
    [0, 1, 2].map(|i| v[i].as_f64().expect("component"))
}

/// The scene of a Fig. 17 log: Foxglove's schema names, every entity with Foxglove's fields,
/// one update per scene period of simulation time, each drawn from the samples of its cycle.
fn check_scene(log: &Path, samples: &BTreeMap<String, Vec<Value>>) {
    let launch = auv_launch::LaunchFile::load(&launch("fig17.toml")).expect("launch");
    let channels = LogFile::open(log)
        .expect("log")
        .channels()
        .expect("channels");
    let schema = |topic: &str| {
        let c = channels
            .iter()
            .find(|c| c.topic == topic)
            .unwrap_or_else(|| panic!("no channel {topic}"));
        assert_eq!(c.message_encoding, "json", "{topic}");
        assert_eq!(c.schema_encoding.as_deref(), Some("jsonschema"), "{topic}");
        (c.schema_name.clone(), c.schema.clone().expect("schema"))
    };
    for (topic, name) in SCENE_TOPICS {
        assert_eq!(schema(topic).0.as_deref(), Some(name), "{topic}");
    }
    let (_, update_schema) = schema(SCENE_TOPIC);
    let mut entity_fields: Vec<&str> = update_schema["properties"]["entities"]["items"]["required"]
        .as_array()
        .expect("required")
        .iter()
        .map(|v| v.as_str().expect("name"))
        .collect();
    entity_fields.sort_unstable();

    let navs = &samples["auv/nav_state"];
    let at = |topic: &str| -> BTreeMap<u64, &Value> {
        samples[topic].iter().map(|s| (header_ns(s), s)).collect()
    };
    let (nav_at, truth_at) = (at("auv/nav_state"), at("auv/obstacle_truth"));
    let updates = &samples[SCENE_TOPIC];
    let every = (SceneConfig::DEFAULT_UPDATE_PERIOD_S * launch.mission.control_rate_hz).round();
    let last = *cycles(navs).last().expect("navs");
    assert_eq!(
        updates.len() as u64,
        last / every as u64 + 1,
        "one update per period"
    );
    let planner = &launch.planner;
    let mut arrows = 0;
    for update in updates {
        let t = update["entities"][0]["timestamp"].clone();
        let time = sim_ns(&serde_json::json!({ "timestamp": t }));
        let entity = |id: &str| {
            update["entities"]
                .as_array()
                .expect("entities")
                .iter()
                .find(|e| e["id"] == id)
                .cloned()
        };
        for e in update["entities"].as_array().expect("entities") {
            let mut fields: Vec<&str> = e
                .as_object()
                .expect("entity")
                .keys()
                .map(String::as_str)
                .collect();
            fields.sort_unstable();
            assert_eq!(fields, entity_fields, "entity {}", e["id"]);
            assert_eq!(e["frame_id"], NED_FRAME);
        }
        // The vehicle's circle and avoidance sphere, where the vehicle is.
        let vehicle = entity("vehicle").expect("vehicle");
        let nav = nav_at[&time];
        let sizes: Vec<f64> = vehicle["spheres"]
            .as_array()
            .expect("spheres")
            .iter()
            .map(|s| s["size"]["x"].as_f64().expect("size"))
            .collect();
        assert_eq!(
            sizes,
            [
                2.0 * planner.vehicle_radius_m,
                2.0 * planner.avoidance_radius_m
            ]
        );
        assert_eq!(
            xyz(&vehicle["spheres"][0]["pose"]["position"]),
            array3(&nav["position_m"])
        );
        // Each obstacle as a sphere of its radius where the truth of that cycle has it.
        let obstacles = entity("obstacles").expect("obstacles");
        let truth = &truth_at[&time]["obstacles"];
        let spheres = obstacles["spheres"].as_array().expect("spheres");
        assert_eq!(spheres.len(), launch.obstacles.len());
        for (sphere, o) in spheres.iter().zip(truth.as_array().expect("truth")) {
            assert_eq!(
                sphere["size"]["x"].as_f64(),
                Some(2.0 * o["radius_m"].as_f64().expect("r"))
            );
            assert_eq!(xyz(&sphere["pose"]["position"]), array3(&o["position_m"]));
        }
        assert!(entity("tracks").is_some() && entity("forces").is_some());
        arrows = arrows.max(
            entity("forces").expect("forces")["arrows"]
                .as_array()
                .expect("arrows")
                .len(),
        );
    }
    // Attraction, track keeping, repulsion and the resultant all drawn at some point.
    assert_eq!(arrows, 4);
    // The trail and the track line with its waypoints.
    let trail = updates
        .iter()
        .rev()
        .find_map(|u| {
            u["entities"]
                .as_array()
                .expect("e")
                .iter()
                .find(|e| e["id"] == "trail")
                .cloned()
        })
        .expect("trail");
    assert!(
        trail["lines"][0]["points"]
            .as_array()
            .expect("points")
            .len()
            > 2
    );
    let track = updates[0]["entities"]
        .as_array()
        .expect("e")
        .iter()
        .find(|e| e["id"] == "track")
        .expect("track")
        .clone();
    assert_eq!(
        track["lines"][0]["points"]
            .as_array()
            .expect("points")
            .len(),
        planner.waypoints_m.len()
    );
    // world -> ned, then ned -> vehicle at the vehicle's position.
    let transforms = &samples[TRANSFORM_TOPIC];
    assert_eq!(transforms.len(), 2 * updates.len());
    for pair in transforms.chunks(2) {
        assert_eq!(
            (
                pair[0]["parent_frame_id"].as_str(),
                pair[0]["child_frame_id"].as_str()
            ),
            (Some(WORLD_FRAME), Some(NED_FRAME))
        );
        assert_eq!(
            (
                pair[1]["parent_frame_id"].as_str(),
                pair[1]["child_frame_id"].as_str()
            ),
            (Some(NED_FRAME), Some(VEHICLE_FRAME))
        );
        assert_eq!(
            xyz(&pair[1]["translation"]),
            array3(&nav_at[&sim_ns(&pair[1])]["position_m"])
        );
    }
    assert_eq!(samples[POSE_TOPIC].len(), updates.len());
}

/// `auv replay` ends with `code`, says `says` and leaves no file of its run behind.
fn check_replay(process: &str, log: &Path, extra: &[&str], code: i32, says: &str) {
    let r = replay_auv(Path::new(AUV), log, process, extra);
    assert_eq!(
        r.code,
        Some(code),
        "{process} {extra:?}: {}\n{}",
        r.stdout,
        r.stderr
    );
    assert!(
        r.stdout.contains(says),
        "{process} {extra:?}: {} (expected `{says}`)",
        r.stdout
    );
    let run = r
        .run_id
        .unwrap_or_else(|| panic!("no run id in {}", r.stdout));
    assert_eq!(
        leftovers(&run),
        Vec::<PathBuf>::new(),
        "{process}: files left"
    );
}

#[test]
fn a_fig17_log_shows_its_scene_and_replays_exactly() {
    let scratch = Scratch::new("fig17-log");
    let run = run_auv(Path::new(AUV), &launch("fig17.toml"), &scratch.path);
    assert_eq!(run.code, Some(0), "{}\n{}", run.stdout, run.stderr);
    assert_eq!(
        leftovers(run.run_id.as_deref().expect("id")),
        Vec::<PathBuf>::new()
    );
    let log = run.log.expect("log");
    let topics: Vec<&str> = SCENE_TOPICS.iter().map(|(t, _)| *t).collect();
    python_check(&log, &topics);
    check_log_times(&log, ExpectedClock::Simulation);
    let samples = topic_samples(&log);
    check_scene(&log, &samples);

    for (process, topic) in [
        ("planner", "auv/guidance"),
        ("autopilot", "auv/fin_command"),
    ] {
        let says = format!("exact match: {} samples compared", samples[topic].len());
        check_replay(process, &log, &[], 0, &says);
    }
    // A weaker horizontal repulsion changes nothing until an obstacle first repels.
    let first_repulsion = samples["auv/guidance"]
        .iter()
        .find(|g| (0..2).any(|i| g["force_repulse"][i].as_f64() != Some(0.0)))
        .map(|g| g["header"]["cycle"].as_u64().expect("cycle"))
        .expect("an obstacle repels");
    let gain = "planner.algorithm.horizontal.gamma_gain=3.0";
    let says = format!("diverges at cycle {first_repulsion} on auv/guidance");
    check_replay("planner", &log, &["--set", gain], 1, &says);
}

#[test]
fn a_killed_logger_loses_at_most_a_second_of_the_run_and_its_successor_goes_on() {
    const RATE_HZ: f64 = 20.0; // SHORT_MISSION's control rate
    const KILL_S: f64 = 30.0;
    let fault_cycle = (KILL_S * RATE_HZ) as u64;
    let scratch = Scratch::new("logger-kill");
    let text = format!(
        "{SHORT_MISSION}\n[[faults]]\nat_s = {KILL_S}\nprocess = \"logger\"\nkind = \"kill\"\n"
    );
    assert!(text.contains(&format!("control_rate_hz = {RATE_HZ:.1}")));
    let path = scratch.write("kill.toml", &text);
    let run = run_auv(Path::new(AUV), &path, &scratch.path);
    assert_eq!(run.code, Some(0), "{}\n{}", run.stdout, run.stderr);
    assert_eq!(
        leftovers(run.run_id.as_deref().expect("id")),
        Vec::<PathBuf>::new()
    );
    let logs: Vec<PathBuf> = run
        .stdout
        .lines()
        .filter_map(|l| l.trim().strip_prefix("log "))
        .map(|p| scratch.path.join(p.trim()))
        .collect();
    assert_eq!(logs.len(), 2, "{}", run.stdout);
    // Both files, every message against its channel's embedded schema (the obstacle topics,
    // the run control with its held and unlimited cycles, the events, the scene).
    for log in &logs {
        python_check_schemas(
            log,
            &[
                "auv/nav_state",
                "auv/obstacle_truth",
                "auv/obstacle_tracks",
                "auv/run_control",
                "auv/supervisor_event",
                SCENE_TOPIC,
            ],
        );
    }
    // The killed logger's file, recovered: every cycle from the start up to what it had flushed,
    // which is at most a flush interval of simulation time before the cycle the run was held at.
    let before = cycles(&topic_samples(&logs[0])["auv/nav_state"]);
    let flushed = *before.last().expect("navs before the kill");
    assert_eq!(before, (0..=flushed).collect::<Vec<_>>());
    let held = fault_cycle - 1;
    let lost = held - flushed;
    let allowed = (LoggerProcessConfig::DEFAULT_FLUSH_INTERVAL_SIM_S * RATE_HZ) as u64;
    eprintln!("killed logger: flushed up to cycle {flushed}, held at {held}: {lost} cycles lost");
    assert!(
        lost <= allowed,
        "{lost} cycles lost, at most {allowed} allowed"
    );
    // Its successor goes on from the cycle the run was held at to the end.
    let after = cycles(&topic_samples(&logs[1])["auv/nav_state"]);
    let first = after[0];
    assert_eq!(first, held, "the new log starts where the run stood");
    assert_eq!(
        after,
        (first..first + after.len() as u64).collect::<Vec<_>>()
    );
}

/// True when the log being written in `logs` already holds a navigation state: what a copy
/// of it, recovered into `probe`, reads back.
fn holds_a_cycle(logs: &Path, probe: &Path) -> bool {
    let Some(log) = std::fs::read_dir(logs).ok().and_then(|d| {
        d.flatten()
            .map(|e| e.path())
            .find(|p| p.extension().is_some_and(|e| e == "mcap"))
    }) else {
        return false;
    };
    let _ = std::fs::remove_file(probe);
    let held = auv_logger::recover(&log, probe, &auv_logger::SinkOptions::default()).is_ok()
        && auv_logger::read_messages(probe)
            .is_ok_and(|m| m.iter().any(|m| m.topic == "auv/nav_state"));
    let _ = std::fs::remove_file(probe);
    held
}

/// `auv run` on `launch` in `scratch`, stopped by `signal` once it has logged a cycle: its exit
/// code and everything it printed.
fn stopped_run(scratch: &Scratch, launch: &Path, signal: fn(u32)) -> (Option<i32>, String) {
    use std::io::{BufRead, BufReader};
    use std::process::{Command, Stdio};
    let mut child = Command::new(AUV)
        .arg("run")
        .arg(launch)
        .current_dir(&scratch.path)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("auv run starts");
    let stdout = child.stdout.take().expect("stdout");
    let (tx, rx) = std::sync::mpsc::channel::<String>();
    let reader = std::thread::spawn(move || {
        for line in BufReader::new(stdout).lines().map_while(Result::ok) {
            let _ = tx.send(line);
        }
    });
    let mut text = String::new();
    for line in rx.iter() {
        text.push_str(&line);
        text.push('\n');
        if line.contains(" started: ") {
            break;
        }
    }
    assert!(text.contains(" started: "), "no start line: {text}");
    // Stopped once the run has flown and logged a cycle: the start line comes before the
    // plant's first one, and on a busy machine a signal then stops a run with nothing in it.
    let logs = scratch.path.join("logs");
    assert!(
        auv_tests::wait_in_dir(
            &logs,
            auv_tests::dir_events::CREATED | auv_tests::dir_events::WRITTEN,
            std::time::Duration::from_secs(120),
            || holds_a_cycle(&logs, &scratch.path.join("probe.mcap")),
        ),
        "no cycle logged within 120 s: {text}"
    );
    signal(child.id());
    let output = child.wait_with_output().expect("auv run ends");
    reader.join().expect("reader");
    for line in rx.try_iter() {
        text.push_str(&line);
        text.push('\n');
    }
    text.push_str(&String::from_utf8_lossy(&output.stderr));
    (output.status.code(), text)
}

#[test]
fn a_run_stopped_by_a_signal_finishes_its_log_summary_and_timing() {
    // Far enough that neither run can end on its own before the signal.
    let default = std::fs::read_to_string(launch("default.toml")).expect("default launch file");
    let long = default
        .replace("time_limit_s = 300.0", "time_limit_s = 20000.0")
        .replace("[400.0, 0.0, 50.0]]", "[40000.0, 0.0, 50.0]]");
    // (name, clock, signal, exit code: 128 + the signal)
    for (name, clock, signal, expected) in [
        (
            "lockstep-sigint",
            "lockstep",
            auv_tests::interrupt as fn(u32),
            130,
        ),
        ("realtime-sigterm", "realtime", auv_tests::terminate, 143),
    ] {
        let scratch = Scratch::new(name);
        let text = long.replace("clock = \"lockstep\"", &format!("clock = \"{clock}\""));
        let file = scratch.write("long.toml", &text);
        let (code, said) = stopped_run(&scratch, &file, signal);
        assert_eq!(code, Some(expected), "{name}: exit code\n{said}");
        assert!(
            said.contains("stopped by a signal"),
            "{name}: says why\n{said}"
        );
        let log = said
            .lines()
            .find_map(|l| l.trim().strip_prefix("log "))
            .map(|p| scratch.path.join(p.trim()))
            .unwrap_or_else(|| panic!("{name}: no log line\n{said}"));
        assert!(!auv_logger::is_unfinished(&log), "{name}: log finished");
        let samples = topic_samples(&log);
        assert!(
            samples.get("auv/nav_state").is_some_and(|s| !s.is_empty()),
            "{name}: the log holds the run"
        );
        python_check(&log, &["auv/nav_state"]);
        let run_id = said
            .split_whitespace()
            .skip_while(|w| *w != "run")
            .nth(1)
            .unwrap_or_else(|| panic!("{name}: no run id\n{said}"));
        assert_eq!(
            leftovers(run_id),
            Vec::<PathBuf>::new(),
            "{name}: nothing left in /dev/shm"
        );
        for (what, ext) in [("summary", "summary.json"), ("timing", "timing.json")] {
            let path = log.with_extension(ext);
            let body = std::fs::read_to_string(&path)
                .unwrap_or_else(|e| panic!("{name}: {what} {}: {e}", path.display()));
            serde_json::from_str::<Value>(&body)
                .unwrap_or_else(|e| panic!("{name}: {what} is not JSON: {e}"));
        }
    }
}

/// The file's bytes and, for a directory, its listing: what "untouched" compares.
fn contents(path: &Path) -> Vec<u8> {
    if path.is_dir() {
        let mut names: Vec<String> = std::fs::read_dir(path)
            .expect("listing")
            .flatten()
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names.join("\n").into_bytes()
    } else {
        std::fs::read(path).expect("readable")
    }
}

#[test]
fn recover_refuses_what_is_not_an_mcap_log_and_saves_a_truncated_one() {
    let scratch = Scratch::new("recover");
    let path = scratch.write("short.toml", SHORT_MISSION);
    let run = run_auv(Path::new(AUV), &path, &scratch.path);
    assert_eq!(run.code, Some(0), "{}\n{}", run.stdout, run.stderr);
    let log = run.log.expect("a log");
    let bytes = std::fs::read(&log).expect("log");
    let truncated = scratch.write("truncated.mcap", "");
    std::fs::write(&truncated, &bytes[..bytes.len() * 3 / 5]).expect("truncated copy");
    let text = scratch.write("notes.txt", "# notes\nnot a log\n");
    let empty = scratch.write("empty.mcap", "");
    let dir = scratch.path.join("a-folder.mcap");
    std::fs::create_dir(&dir).expect("folder");
    let recover = |file: &Path, extra: &[&str]| {
        let output = std::process::Command::new(AUV)
            .arg("recover")
            .arg(file)
            .args(extra)
            .current_dir(&scratch.path)
            .output()
            .expect("auv recover runs");
        (
            output.status.code(),
            String::from_utf8_lossy(&output.stderr).into_owned(),
        )
    };
    // Refused, exit 2, the input as it was and nothing written beside it; with --replace too.
    for (file, says) in [
        (&text, "not an MCAP file"),
        (&empty, "not an MCAP file"),
        (&dir, "cannot read"),
    ] {
        for extra in [&[][..], &["--replace"]] {
            let before = contents(file);
            let (code, said) = recover(file, extra);
            assert_eq!(code, Some(2), "{} {extra:?}: {said}", file.display());
            assert!(said.contains(says), "{} {extra:?}: {said}", file.display());
            assert_eq!(
                contents(file),
                before,
                "{} {extra:?}: touched",
                file.display()
            );
            let stem = file.file_stem().expect("stem").to_string_lossy();
            for left in [
                format!("{stem}.recovered.mcap"),
                format!(
                    "{}.recovering",
                    file.file_name().expect("name").to_string_lossy()
                ),
            ] {
                assert!(!scratch.path.join(&left).exists(), "{left} written");
            }
        }
    }
    // The truncated log: recovered beside it (the input untouched), and refused a second time
    // as the output then exists.
    let before = contents(&truncated);
    let (code, said) = recover(&truncated, &[]);
    assert_eq!(code, Some(0), "{said}");
    assert_eq!(
        contents(&truncated),
        before,
        "the truncated input stays as it was"
    );
    let saved = scratch.path.join("truncated.recovered.mcap");
    python_check(&saved, &["auv/nav_state"]);
    let navs = cycles(&topic_samples(&saved)["auv/nav_state"]);
    assert!(
        !navs.is_empty() && navs == (0..navs.len() as u64).collect::<Vec<_>>(),
        "the saved log holds the first cycles: {} of them",
        navs.len()
    );
    let (code, said) = recover(&truncated, &[]);
    assert_eq!(code, Some(2), "an existing output is refused: {said}");
    // With --replace the file itself becomes the finished log.
    let (code, said) = recover(&truncated, &["--replace"]);
    assert_eq!(code, Some(0), "{said}");
    python_check(&truncated, &["auv/nav_state"]);
    assert_eq!(cycles(&topic_samples(&truncated)["auv/nav_state"]), navs);
}
