//! `auv campaign` end to end on the real processes: a campaign of generated encounters, stopped
//! with SIGINT part way and resumed by the same command, whose report must agree with every
//! run's own summary, whose failing runs fly again from the launch file written for them, and
//! which leaves no process or shared-memory file behind; flown in-process, the same campaign
//! gives every run's result.

use auv_tests::campaign::{BASE, CAMPAIGN};
use auv_tests::{all_run_files, dir_events, interrupt, run_auv, wait_in_dir, Scratch};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, SystemTime};

const AUV: &str = env!("CARGO_BIN_EXE_auv");

/// Runs `auv campaign` on `campaign` into `out`; returns the child.
fn start(scratch: &Scratch, campaign: &Path, out: &Path) -> std::process::Child {
    Command::new(AUV)
        .arg("campaign")
        .arg(campaign)
        .arg("--out")
        .arg(out)
        .arg("--jobs")
        .arg("2")
        .current_dir(&scratch.path)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("auv campaign starts")
}

fn finish(child: std::process::Child) -> (Option<i32>, String) {
    let output = child.wait_with_output().expect("auv campaign ends");
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    );
    (output.status.code(), text)
}

fn results(out: &Path) -> Vec<PathBuf> {
    std::fs::read_dir(out.join("results"))
        .map(|d| {
            d.flatten()
                .map(|e| e.path())
                .filter(|p| p.extension().is_some_and(|e| e == "json"))
                .collect()
        })
        .unwrap_or_default()
}

fn json(path: &Path) -> Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The summary `auv run` wrote for run `name`.
fn run_summary(out: &Path, name: &str) -> Value {
    let logs = out.join("runs").join(name).join("logs");
    let file = std::fs::read_dir(&logs)
        .unwrap_or_else(|e| panic!("{}: {e}", logs.display()))
        .flatten()
        .map(|e| e.path())
        .find(|p| p.to_string_lossy().ends_with(".summary.json"))
        .unwrap_or_else(|| panic!("{name}: no summary"));
    json(&file)
}

fn close(a: &Value, b: &Value) -> bool {
    match (a.as_f64(), b.as_f64()) {
        (Some(x), Some(y)) => x == y,
        _ => a == b,
    }
}

#[test]
fn a_campaign_stops_resumes_and_reports_what_its_runs_said() {
    let scratch = Scratch::new("campaign");
    let started = SystemTime::now();
    scratch.write("base.toml", BASE);
    let campaign = scratch.write("campaign.toml", CAMPAIGN);
    let out = scratch.path.join("out");

    // Stopped once a few runs are done: exit 130, and only finished runs have results.
    let child = start(&scratch, &campaign, &out);
    let pid = child.id();
    assert!(
        wait_in_dir(
            &out.join("results"),
            dir_events::CREATED | dir_events::MOVED_IN,
            Duration::from_secs(600),
            || { results(&out).len() >= 4 }
        ),
        "no results after 10 minutes"
    );
    interrupt(pid);
    let (code, text) = finish(child);
    assert_eq!(code, Some(130), "{text}");
    assert!(text.contains("the same command resumes it"), "{text}");
    let first = results(&out);
    assert!(
        first.len() >= 4 && first.len() < 44,
        "{} results",
        first.len()
    );
    for entry in std::fs::read_dir(out.join("runs")).expect("runs").flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        assert!(
            out.join("results").join(format!("{name}.json")).exists(),
            "{name}: a folder without a result after the stop"
        );
    }

    // The same command goes on from there.
    let (code, text) = finish(start(&scratch, &campaign, &out));
    assert_eq!(code, Some(0), "{text}");
    assert!(
        text.contains(&format!("{} done already", first.len())),
        "{text}"
    );
    let report = json(&out.join("report.json"));
    let runs = report["results"].as_array().expect("results");
    assert_eq!(runs.len(), 44);
    assert_eq!(report["done"], 44);

    // Every run's result is what its own summary and exit say.
    for r in runs {
        let name = r["name"].as_str().expect("name");
        let s = run_summary(&out, name);
        let clearances = s["clearances"].as_array().expect("clearances");
        let least = clearances
            .iter()
            .filter_map(|c| c["min_clearance_m"].as_f64())
            .reduce(f64::min);
        assert_eq!(r["min_clearance_m"].as_f64(), least, "{name}");
        let m = &r["metrics"];
        for (result_key, summary) in [
            ("goal_reached", &s["goal_reached"]),
            ("final_distance_to_goal_m", &s["final_distance_to_goal_m"]),
            ("course_swing_deg", &s["course_swing_deg"]),
            ("path_length_m", &s["path_length_m"]),
            ("time_s", &s["sim_time_s"]),
            (
                "cross_track_rms_outside_m",
                &s["cross_track_outside_avoidance"]["rms_m"],
            ),
            (
                "cross_track_rms_inside_m",
                &s["cross_track_inside_avoidance"]["rms_m"],
            ),
            ("rudder_saturated_s", &s["rudder"]["saturated_s"]),
        ] {
            assert!(close(&m[result_key], summary), "{name}: {result_key}");
        }
        let outcome = match least {
            Some(c) if c < 0.0 => "collision",
            Some(c) if c < 20.0 => "near_miss",
            _ => "clear",
        };
        assert_eq!(r["outcome"], outcome, "{name}");
        let stdout = std::fs::read_to_string(out.join("runs").join(name).join("stdout.txt"))
            .expect("stdout");
        let code = r["exit_code"].as_i64().expect("exit code");
        match code {
            0 => assert!(stdout.contains("mission complete") && outcome != "collision"),
            5 => assert!(stdout.contains("COLLISION: the vehicle entered the sphere of obstacle")),
            _ => {}
        }
        assert_eq!(s["collision"] == true, code == 5, "{name}: exit {code}");
        let failed = !r["failures"].as_array().expect("failures").is_empty();
        let launch = out.join("failures").join(format!("{name}.toml"));
        assert_eq!(launch.exists(), failed, "{name}: failure launch file");
        let mcap = std::fs::read_dir(out.join("runs").join(name).join("logs"))
            .expect("logs")
            .flatten()
            .any(|e| e.file_name().to_string_lossy().ends_with(".mcap"));
        assert_eq!(mcap, failed, "{name}: logs are kept for failing runs only");
    }

    // The table counts the runs.
    for group in report["statistics"]["by_label"].as_array().expect("groups") {
        let label = group["label"].as_str().expect("label");
        let of: Vec<&Value> = runs.iter().filter(|r| r["label"] == label).collect();
        assert_eq!(group["runs"], of.len(), "{label}");
        for outcome in ["clear", "near_miss", "collision"] {
            let n = of.iter().filter(|r| r["outcome"] == outcome).count();
            assert_eq!(group[outcome]["count"], n, "{label} {outcome}");
        }
        let reached = of
            .iter()
            .filter(|r| r["metrics"]["goal_reached"] == true)
            .count();
        assert_eq!(group["goal_reached"]["count"], reached, "{label}");
    }
    assert_eq!(
        report["statistics"]["by_label"].as_array().map(Vec::len),
        Some(2)
    );
    for plot in ["clearance", "cross_track", "outcomes", "collision_rate"] {
        for ext in ["png", "svg"] {
            assert!(out.join(format!("{plot}.{ext}")).exists(), "{plot}.{ext}");
        }
    }

    // A failing run flies again, sample for sample, from its launch file.
    let failed = runs
        .iter()
        .find(|r| !r["failures"].as_array().expect("failures").is_empty())
        .expect("the paper's MVFF fails somewhere among 22 encounters");
    let name = failed["name"].as_str().expect("name");
    let again = scratch.path.join("again");
    std::fs::create_dir_all(&again).expect("folder");
    let rerun = run_auv(
        Path::new(AUV),
        &out.join("failures").join(format!("{name}.toml")),
        &again,
    );
    assert_eq!(
        rerun.code.map(i64::from),
        failed["exit_code"].as_i64(),
        "{}",
        rerun.stdout
    );
    let log = rerun.log.expect("log");
    let summary = json(&log.with_extension("summary.json"));
    assert_eq!(summary, run_summary(&out, name), "{name}: the same run");

    // Flown in-process, every run gives the real run's result (all but its wall time).
    let inner = scratch.path.join("inner");
    let output = Command::new(AUV)
        .arg("campaign")
        .arg(&campaign)
        .arg("--out")
        .arg(&inner)
        .arg("--in-process")
        .current_dir(&scratch.path)
        .output()
        .expect("auv campaign --in-process");
    assert_eq!(
        output.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    assert!(
        !inner
            .join("runs")
            .read_dir()
            .is_ok_and(|mut d| d.next().is_some()),
        "in-process runs have no run folders"
    );
    let without_wall = |mut v: Value| {
        v.as_object_mut().expect("a result").remove("wall_s");
        v
    };
    for run in runs.iter() {
        let name = run["name"].as_str().expect("name");
        let flown = json(&inner.join("results").join(format!("{name}.json")));
        assert_eq!(
            without_wall(flown),
            without_wall(run.clone()),
            "{name}: in-process and real"
        );
    }

    // Nothing left behind by the campaign's runs.
    let stale: Vec<PathBuf> = all_run_files()
        .into_iter()
        .filter(|(pid, path)| {
            !Path::new(&format!("/proc/{pid}")).exists()
                && std::fs::metadata(path)
                    .and_then(|m| m.modified())
                    .is_ok_and(|t| t >= started)
        })
        .map(|(_, p)| p)
        .collect();
    assert!(stale.is_empty(), "left behind: {stale:?}");
}

/// `auv campaign ARGS` in the scratch folder (paths in `args` are relative to it) with the
/// environment `env` and no scheduler variable of the test's own; its exit code and output.
fn campaign_cli(scratch: &Scratch, args: &[&str], env: &[(&str, &str)]) -> (Option<i32>, String) {
    let mut command = Command::new(AUV);
    command
        .arg("campaign")
        .args(args)
        .current_dir(&scratch.path);
    for var in [
        "SLURM_ARRAY_TASK_ID",
        "SLURM_ARRAY_TASK_COUNT",
        "SLURM_ARRAY_TASK_MIN",
        "SLURM_ARRAY_TASK_STEP",
        "JOB_COMPLETION_INDEX",
        "JOB_COMPLETIONS",
    ] {
        command.env_remove(var);
    }
    command.envs(env.iter().copied());
    let output = command.output().expect("auv campaign");
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    );
    (output.status.code(), text)
}

/// A campaign report without what the wall clock decided.
fn without_wall(mut report: Value) -> Value {
    let object = report.as_object_mut().expect("a report");
    object.remove("run_wall_s");
    for result in object["results"].as_array_mut().expect("results") {
        result.as_object_mut().expect("a result").remove("wall_s");
    }
    report
}

#[test]
fn shards_of_a_campaign_merge_into_the_report_of_the_whole() {
    let scratch = Scratch::new("campaign-shards");
    scratch.write("base.toml", BASE);
    scratch.write("campaign.toml", CAMPAIGN);
    let cli = |args: &[&str], env: &[(&str, &str)]| campaign_cli(&scratch, args, env);
    let fly = |out: &str, extra: &[&str], env: &[(&str, &str)]| {
        let mut args = vec!["campaign.toml", "--out", out, "--in-process"];
        args.extend_from_slice(extra);
        cli(&args, env)
    };

    // The whole campaign in one folder.
    let (code, text) = fly("whole", &[], &[]);
    assert_eq!(code, Some(0), "{text}");
    let whole = json(&scratch.path.join("whole/report.json"));
    let total = whole["runs"].as_u64().expect("runs") as usize;

    // Three shards, named by the flag, by a Slurm array task (ids 1 to 3) and by a Kubernetes
    // Indexed Job's pod: each flies the runs k with k mod 3 its index, and writes no report.
    // Folder, flags, environment.
    type Shard<'a> = (&'a str, &'a [&'a str], &'a [(&'a str, &'a str)]);
    let shards: [Shard; 3] = [
        ("s0", &["--shard", "0/3"], &[]),
        (
            "s1",
            &[],
            &[
                ("SLURM_ARRAY_TASK_ID", "2"),
                ("SLURM_ARRAY_TASK_COUNT", "3"),
                ("SLURM_ARRAY_TASK_MIN", "1"),
            ],
        ),
        (
            "s2",
            &[],
            &[("JOB_COMPLETION_INDEX", "2"), ("JOB_COMPLETIONS", "3")],
        ),
    ];
    for (index, (dir, extra, env)) in shards.iter().enumerate() {
        let (code, text) = fly(dir, extra, env);
        assert_eq!(code, Some(0), "{dir}: {text}");
        assert!(text.contains(&format!("shard {index}/3")), "{dir}: {text}");
        let folder = scratch.path.join(dir);
        assert!(
            !folder.join("report.json").exists(),
            "{dir}: a shard's report"
        );
        let flown = results(&folder);
        assert_eq!(flown.len(), (total + 2 - index) / 3, "{dir}");
        for path in flown {
            let k = json(&path)["index"].as_u64().expect("index") as usize;
            assert_eq!(k % 3, index, "{}", path.display());
        }
    }
    // A shard flown again finds its runs done.
    let (code, text) = fly("s0", &["--shard", "0/3"], &[]);
    assert_eq!(code, Some(0), "{text}");
    let mine = total.div_ceil(3);
    assert!(
        text.contains(&format!("{mine} runs, {mine} done already")),
        "{text}"
    );

    // Two shards of three: the runs missing are named, and no report is written.
    let (code, text) = cli(&["merge", "s0", "s1", "--out", "part"], &[]);
    assert_eq!(code, Some(1), "{text}");
    assert!(
        text.contains(&format!("{} of {total} runs have no result", total / 3)),
        "{text}"
    );
    assert!(!scratch.path.join("part/report.json").exists());

    // All three: the whole campaign's report, field for field but for wall times, with the
    // launch files of its failed runs.
    let (code, text) = cli(&["merge", "s0", "s1", "s2", "--out", "merged"], &[]);
    assert_eq!(code, Some(0), "{text}");
    let merged = json(&scratch.path.join("merged/report.json"));
    assert_eq!(without_wall(merged), without_wall(whole.clone()));
    for failed in whole["failed"].as_array().expect("failed") {
        let file = failed["launch_file"].as_str().expect("launch file");
        assert!(scratch.path.join("merged").join(file).exists(), "{file}");
    }

    // Another campaign (another seed) is refused, as a folder to fly into and in a merge.
    scratch.write("other.toml", &CAMPAIGN.replace("seed = 3", "seed = 4"));
    let other = |out: &str, shard: &str| {
        cli(
            &["other.toml", "--out", out, "--in-process", "--shard", shard],
            &[],
        )
    };
    let (code, text) = other("s0", "0/3");
    assert_eq!(code, Some(2), "{text}");
    assert!(text.contains("holds the results of campaign"), "{text}");
    let (code, text) = other("o1", "1/3");
    assert_eq!(code, Some(0), "{text}");
    let (code, text) = cli(&["merge", "s0", "o1", "--out", "mixed"], &[]);
    assert_eq!(code, Some(2), "{text}");
    assert!(text.contains("holds the results of campaign"), "{text}");
}
