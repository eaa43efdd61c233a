//! The encounter set (`launch/encounters/`) and the paper's scenarios, flown end to end on the
//! real processes: none ends in a collision, and the paper's results hold.

use auv_tests::{run_auv, topic_samples, Scratch};
use serde_json::Value;
use std::path::{Path, PathBuf};

const AUV: &str = env!("CARGO_BIN_EXE_auv");

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// Runs `launch` (text) and returns the run's summary and log.
fn fly(scratch: &Scratch, name: &str, launch: &str) -> (Value, PathBuf) {
    let path = scratch.write(&format!("{name}.toml"), launch);
    let result = run_auv(Path::new(AUV), &path, &scratch.path);
    assert_eq!(
        result.code,
        Some(0),
        "{name}: {}\n{}",
        result.stdout,
        result.stderr
    );
    let log = result.log.unwrap_or_else(|| panic!("{name}: no log"));
    let summary = std::fs::read_to_string(log.with_extension("summary.json")).expect("summary");
    (serde_json::from_str(&summary).expect("json"), log)
}

/// The forward-looking sonar of the realistic model in place of the ideal sensor.
fn with_realistic_sonar(text: &str) -> String {
    let ideal = "[sonar]\nmodel = \"ideal\"\nrange_m = 300.0\n";
    assert!(text.contains(ideal), "the encounter has the ideal sensor");
    text.replace(ideal, "[sonar]\nmodel = \"realistic\"\n")
}

/// An obstacle that comes from dead astern is outside a forward-looking sonar's field of view
/// until it is past: with the realistic sonar this encounter is flown only with the ideal one.
const UNSEEN_BY_A_FORWARD_SONAR: &[&str] = &["being_overtaken"];

#[test]
fn no_encounter_ends_in_a_collision() {
    let scratch = Scratch::new("encounters");
    let mut files: Vec<PathBuf> = std::fs::read_dir(root().join("launch/encounters"))
        .expect("encounters")
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    assert!(files.len() >= 12, "only {} encounters", files.len());
    let mut runs: Vec<(String, String)> = Vec::new();
    for file in &files {
        let name = file
            .file_stem()
            .expect("stem")
            .to_string_lossy()
            .into_owned();
        let text = std::fs::read_to_string(file).expect("read");
        if !UNSEEN_BY_A_FORWARD_SONAR.contains(&name.as_str()) {
            runs.push((format!("{name}-sonar"), with_realistic_sonar(&text)));
        }
        runs.push((name, text));
    }
    // Two at a time: one per core.
    let results: Vec<(String, Value)> = std::thread::scope(|s| {
        let (left, right) = runs.split_at(runs.len() / 2);
        let a = s.spawn(|| {
            left.iter()
                .map(|(n, t)| (n.clone(), fly(&scratch, n, t).0))
                .collect::<Vec<_>>()
        });
        let b = s.spawn(|| {
            right
                .iter()
                .map(|(n, t)| (n.clone(), fly(&scratch, n, t).0))
                .collect::<Vec<_>>()
        });
        let mut all = a.join().expect("thread");
        all.extend(b.join().expect("thread"));
        all
    });
    for (name, summary) in &results {
        assert_eq!(summary["collision"], false, "{name}: {summary}");
        assert!(
            summary["time_to_last_waypoint_s"].is_number(),
            "{name} did not arrive"
        );
    }
}

/// The cross-track error of every guidance sample after the last cycle with an obstacle in the
/// avoidance sphere, and the time that cycle ended.
fn after_avoidance(log: &Path) -> Vec<(f64, f64)> {
    let topics = topic_samples(log);
    let guidance = &topics["auv/guidance"];
    let last = guidance
        .iter()
        .rposition(|g| g["obstacle_count"].as_u64() != Some(0))
        .expect("an avoidance");
    guidance[last + 1..]
        .iter()
        .map(|g| {
            (
                g["header"]["sim_time_s"].as_f64().expect("t"),
                g["cross_track_m"].as_f64().expect("e"),
            )
        })
        .collect()
}

#[test]
fn the_papers_results_hold() {
    let scratch = Scratch::new("paper");
    let read = |f: &str| std::fs::read_to_string(root().join("launch").join(f)).expect("launch");
    let (mvff, _) = fly(&scratch, "fig16_mvff", &read("fig16_mvff.toml"));
    let (vff, _) = fly(&scratch, "fig16_vff", &read("fig16_vff.toml"));
    // Fig. 16: both stay out of the obstacle's sphere; MVFF keeps the track at least twice as
    // well outside avoidance.
    for (name, s) in [("mvff", &mvff), ("vff", &vff)] {
        assert_eq!(s["collision"], false, "fig16 {name}: {s}");
    }
    let rms = |s: &Value| {
        s["cross_track_outside_avoidance"]["rms_m"]
            .as_f64()
            .expect("rms")
    };
    assert!(
        rms(&mvff) <= 0.5 * rms(&vff),
        "MVFF {} m against VFF {} m",
        rms(&mvff),
        rms(&vff)
    );

    // Fig. 17: out of both spheres, and back within 5 m of the track after avoiding, for good.
    let (fig17, log) = fly(&scratch, "fig17", &read("fig17.toml"));
    assert_eq!(fig17["collision"], false, "{fig17}");
    assert_eq!(fig17["clearances"].as_array().expect("clearances").len(), 2);
    // The default planner on both figures: the vehicle circle stays outside every sphere, the
    // vehicle is back within 5 m of the track (a distance in 3D: horizontally and vertically)
    // within 60 s of passing the last obstacle, and the mission ends within the acceptance
    // radius; Fig. 17 without a loop, its cross-track error at most the obstacle radius plus
    // the vehicle circle.
    for (name, s) in [("fig16", &mvff), ("fig17", &fig17)] {
        assert_eq!(s["circles_met"], false, "{name}: {s}");
        assert_eq!(s["goal_reached"], true, "{name}: {s}");
        let regained = s["track_regained_s"].as_f64();
        assert!(
            regained.is_some_and(|t| t <= 60.0),
            "{name}: track regained {regained:?} s after the last obstacle"
        );
    }
    let swing = fig17["course_swing_deg"].as_f64().expect("swing");
    assert!(swing < 360.0, "Fig. 17 looped: {swing} deg");
    let worst = fig17["cross_track"]["max_m"].as_f64().expect("max");
    assert!(worst <= 80.0, "Fig. 17 cross-track max {worst} m");
    let after = after_avoidance(&log);
    let back = after
        .iter()
        .position(|(_, e)| *e <= 5.0)
        .expect("back within 5 m");
    assert!(
        after[back..].iter().all(|(_, e)| *e <= 5.0),
        "left the 5 m band again"
    );

    // Fig. 17 through the realistic sonar: still clear of both, confirmed tracks within 3 m RMS.
    let (sonar, _) = fly(&scratch, "fig17_sonar", &read("fig17_sonar.toml"));
    assert_eq!(sonar["collision"], false, "{sonar}");
    for e in sonar["estimation"].as_array().expect("estimation") {
        assert!(e["position"]["rms_m"].as_f64().expect("rms") < 3.0, "{e}");
    }
}
