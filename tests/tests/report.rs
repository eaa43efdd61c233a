//! `auv report` on real logs: it says what the run said, reads a restarted logger's files as one
//! run, sets two runs side by side, and every plot it writes is a valid PNG and SVG.

use auv_tests::{cycles, run_auv, topic_samples, RunResult, Scratch, SHORT_MISSION};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Command;

const AUV: &str = env!("CARGO_BIN_EXE_auv");

/// The plots a report draws, each as `<log stem>.<name>.png` and `.svg`.
const PLOTS: [&str; 7] = [
    "top",
    "side",
    "perspective",
    "fins",
    "errors",
    "forces",
    "latency",
];

/// What one `auv report` did.
struct Reported {
    code: Option<i32>,
    stdout: String,
    stderr: String,
}

fn report(args: &[&Path], extra: &[&str]) -> Reported {
    let output = Command::new(AUV)
        .arg("report")
        .args(args)
        .args(extra)
        .output()
        .expect("auv runs");
    Reported {
        code: output.status.code(),
        stdout: String::from_utf8_lossy(&output.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&output.stderr).into_owned(),
    }
}

fn run(scratch: &Scratch, name: &str, text: &str) -> (RunResult, PathBuf) {
    let launch = scratch.write(&format!("{name}.toml"), text);
    let result = run_auv(Path::new(AUV), &launch, &scratch.path);
    assert_eq!(result.code, Some(0), "{}\n{}", result.stdout, result.stderr);
    let log = result.log.clone().expect("a log");
    (result, log)
}

/// The lines of `text` from the summary's first line (`cycles`) to the end-to-end timing line,
/// without the logger's timing row (the logger's last samples may reach the log after the
/// supervisor stopped reading them).
fn numbers(text: &str) -> Vec<&str> {
    text.lines()
        .filter(|l| !l.contains("cycles in the log"))
        .skip_while(|l| !l.trim_start().starts_with("cycles "))
        .take_while(|l| !l.trim_start().starts_with("end to end"))
        .chain(
            text.lines()
                .filter(|l| l.trim_start().starts_with("end to end")),
        )
        .filter(|l| !l.trim_start().starts_with("logger "))
        .collect()
}

/// Every plot of `stem` in `dir` is a PNG that decodes to a picture and an SVG that parses.
fn check_plots(dir: &Path, stem: &str) {
    for name in PLOTS {
        let png = dir.join(format!("{stem}.{name}.png"));
        let bytes = std::fs::read(&png).unwrap_or_else(|e| panic!("{}: {e}", png.display()));
        assert!(
            bytes.starts_with(b"\x89PNG\r\n\x1a\n"),
            "{}: no PNG signature",
            png.display()
        );
        let mut reader = png::Decoder::new(bytes.as_slice())
            .read_info()
            .unwrap_or_else(|e| panic!("{}: {e}", png.display()));
        let mut pixels = vec![0; reader.output_buffer_size()];
        let frame = reader
            .next_frame(&mut pixels)
            .unwrap_or_else(|e| panic!("{}: {e}", png.display()));
        assert!(frame.width > 0 && frame.height > 0, "{}", png.display());
        // Something is drawn: not every pixel is the background's.
        let first = &pixels[..frame.line_size.min(3)];
        assert!(
            pixels.chunks(first.len().max(1)).any(|p| p != first),
            "{}: blank",
            png.display()
        );
        let svg = dir.join(format!("{stem}.{name}.svg"));
        let text =
            std::fs::read_to_string(&svg).unwrap_or_else(|e| panic!("{}: {e}", svg.display()));
        let doc = roxmltree::Document::parse(&text)
            .unwrap_or_else(|e| panic!("{}: not XML: {e}", svg.display()));
        assert_eq!(
            doc.root_element().tag_name().name(),
            "svg",
            "{}",
            svg.display()
        );
        assert!(
            doc.descendants().count() > 10,
            "{}: nearly empty",
            svg.display()
        );
    }
}

fn stem(log: &Path) -> String {
    log.file_stem()
        .expect("stem")
        .to_string_lossy()
        .into_owned()
}

#[test]
fn a_report_says_what_the_run_said_and_draws_every_plot() {
    let scratch = Scratch::new("report");
    let (result, log) = run(&scratch, "short", SHORT_MISSION);
    let reported = report(&[&log], &[]);
    assert_eq!(reported.code, Some(0), "{}", reported.stderr);
    let (said, recomputed) = (numbers(&result.stdout), numbers(&reported.stdout));
    assert!(said.len() > 10, "{}", result.stdout);
    assert_eq!(said, recomputed, "{}", reported.stdout);
    // The same numbers as the summary file, at the precision printed.
    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(log.with_extension("summary.json")).expect("summary"),
    )
    .expect("summary JSON");
    let clearances = summary["clearances"].as_array().expect("clearances");
    assert!(!clearances.is_empty());
    for c in clearances {
        let text = format!(
            "{:.1} m clearance",
            c["min_clearance_m"].as_f64().expect("clearance")
        );
        assert!(
            reported.stdout.contains(&text),
            "{text}: {}",
            reported.stdout
        );
    }
    for (key, precision) in [("cross_track", 2), ("cross_track_outside_avoidance", 2)] {
        let text = format!(
            "{:.precision$} m RMS",
            summary[key]["rms_m"].as_f64().expect("rms")
        );
        assert!(
            reported.stdout.contains(&text),
            "{text}: {}",
            reported.stdout
        );
    }
    let length = format!(
        "{:.1} m",
        summary["path_length_m"].as_f64().expect("length")
    );
    assert!(reported.stdout.contains(&length), "{}", reported.stdout);
    // Beside the log by default.
    check_plots(log.parent().expect("folder"), &stem(&log));
}

#[test]
fn a_restarted_loggers_files_are_read_as_one_run() {
    let scratch = Scratch::new("report-restart");
    let fault = "[[faults]]\nat_s = 10.0\nprocess = \"logger\"\nkind = \"kill\"\n";
    let (result, log) = run(&scratch, "restart", &format!("{SHORT_MISSION}\n{fault}"));
    let logs: Vec<PathBuf> = result
        .stdout
        .lines()
        .filter_map(|l| l.trim().strip_prefix("log "))
        .map(|p| scratch.path.join(p.trim()))
        .collect();
    assert_eq!(logs.len(), 2, "{}", result.stdout);
    let out = scratch.path.join("plots");
    // The first file alone: its continuation is found and read with it.
    let reported = report(&[&log], &["--out", out.to_str().expect("path")]);
    assert_eq!(reported.code, Some(0), "{}", reported.stderr);
    for l in &logs {
        assert!(
            reported
                .stdout
                .contains(&format!("log                  {}", l.display())),
            "{}: {}",
            l.display(),
            reported.stdout
        );
    }
    // Every navigation cycle in either file is in the report, and only the gap is missing
    // (a logger killed before it flushed leaves a first file with no samples at all).
    let logged: BTreeSet<u64> = logs
        .iter()
        .flat_map(|l| {
            topic_samples(l)
                .get("auv/nav_state")
                .map(|navs| cycles(navs))
                .unwrap_or_default()
        })
        .collect();
    let last = *logged.last().expect("cycles");
    let gap: Vec<u64> = (0..=last).filter(|k| !logged.contains(k)).collect();
    let line = reported
        .stdout
        .lines()
        .find(|l| l.trim_start().starts_with("cycles in the log"))
        .expect("cycles line");
    let count: usize = line
        .split_whitespace()
        .nth(4)
        .and_then(|n| n.parse().ok())
        .expect("count");
    assert_eq!(count, logged.len(), "{line}");
    assert!(line.contains("(2 files"), "{line}");
    if gap.is_empty() {
        assert!(!line.contains("missing"), "{line}");
    } else {
        assert!(
            line.contains(&format!("missing {}:", gap.len())),
            "{line}: {gap:?}"
        );
    }
    // Each topic's missing cycles come with their reason: the logger's death, as the
    // supervisor's events say; never unexplained.
    let missing: Vec<&str> = reported
        .stdout
        .lines()
        .filter(|l| l.trim_start().starts_with("missing cycles"))
        .collect();
    for l in &missing {
        assert!(
            l.contains("(logger exited") && !l.contains("unexplained"),
            "{l}"
        );
    }
    let nav_missing = missing
        .iter()
        .find(|l| l.contains(" on auv/nav_state: "))
        .and_then(|l| l.split_whitespace().nth(2))
        .and_then(|n| n.parse::<usize>().ok());
    assert_eq!(
        nav_missing,
        (!gap.is_empty()).then_some(gap.len()),
        "{}",
        reported.stdout
    );
    // The run's cycle count and the report's agree: the report reads up to the run's end.
    let run_cycles = result
        .stdout
        .lines()
        .find_map(|l| l.trim_start().strip_prefix("cycles "))
        .and_then(|l| l.split_whitespace().next())
        .expect("run cycles");
    assert!(
        reported.stdout.lines().any(|l| l
            .trim_start()
            .strip_prefix("cycles ")
            .and_then(|l| l.split_whitespace().next())
            == Some(run_cycles)),
        "{}",
        reported.stdout
    );
    check_plots(&out, &stem(&log));
}

#[test]
fn compare_sets_two_runs_side_by_side() {
    let scratch = Scratch::new("report-compare");
    let (_, a) = run(&scratch, "a", SHORT_MISSION);
    let other = SHORT_MISSION
        .replace("name = \"short\"", "name = \"closer\"")
        .replace("[60.0, 45.0, 30.0]", "[60.0, 25.0, 30.0]");
    let (_, b) = run(&scratch, "b", &other);
    let out = scratch.path.join("compared");
    let reported = report(
        &[&a],
        &[
            "--compare",
            b.to_str().expect("path"),
            "--out",
            out.to_str().expect("path"),
        ],
    );
    assert_eq!(reported.code, Some(0), "{}", reported.stderr);
    // A header row naming both runs, then one row per metric with both values.
    let header = reported
        .stdout
        .lines()
        .find(|l| l.contains("short ") && l.contains("closer "))
        .unwrap_or_else(|| panic!("no header: {}", reported.stdout));
    assert!(header.trim_start().starts_with("short"), "{header}");
    let row = reported
        .stdout
        .lines()
        .find(|l| l.trim_start().starts_with("path length (m)"))
        .expect("path length row");
    let values: Vec<f64> = row
        .split_whitespace()
        .filter_map(|w| w.parse().ok())
        .collect();
    assert_eq!(values.len(), 2, "{row}");
    for (log, value) in [(&a, values[0]), (&b, values[1])] {
        let summary: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(log.with_extension("summary.json")).expect("summary"),
        )
        .expect("JSON");
        let length = summary["path_length_m"].as_f64().expect("length");
        assert!((length - value).abs() <= 0.05, "{row}: {length}");
    }
    check_plots(&out, &stem(&a));
}

#[test]
fn a_missing_file_fails_and_no_file_is_a_usage_error() {
    let scratch = Scratch::new("report-usage");
    let missing = scratch.path.join("missing.mcap");
    let reported = report(&[&missing], &[]);
    assert_eq!(reported.code, Some(1), "{}", reported.stderr);
    assert!(
        reported.stderr.contains("missing.mcap"),
        "{}",
        reported.stderr
    );
    assert_eq!(report(&[], &[]).code, Some(2));
}
