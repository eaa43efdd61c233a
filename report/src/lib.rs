//! `auv_report` turns a run's MCAP log into what people look at: the run's metrics and timing
//! summary, recomputed from the logged samples by the supervisor's own
//! [`Metrics`](auv_analysis::Metrics) and [`TimingReport`](auv_analysis::TimingReport),
//! and plots as PNG and SVG.
//!
//! [`RunLog`] reads a first file and its continuations (`<name>-<n>.mcap`, written by a
//! restarted logger) as one run, each sample once; [`analyse`] yields its [`Analysis`]
//! (summary, timing, per-cycle [`Series`], each obstacle's [`ClosestApproach`]);
//! [`RunLog::missing`] says which cycles each per-cycle topic lacks and why ([`TopicGap`]);
//! [`plot`] draws every [`Figure`]; [`report`] does all of it for [`ReportOptions`] and returns
//! the [`Report`]: its text and the files written. Every failure is a [`ReportError`].

mod error;
pub mod missing;
pub mod plot;
pub mod read;
pub mod series;

pub use error::ReportError;
pub use missing::{CycleTopic, Evidence, GapReason, Lifecycle, MissingRange, TopicGap};
pub use plot::{Figure, Trace};
pub use read::{Cycle, RunLog};
pub use series::{analyse, Analysis, ClosestApproach, Series};

use auv_analysis::Summary;
use auv_console::progress::Progress;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// What to report.
#[derive(Debug, Clone, Default)]
pub struct ReportOptions {
    /// The run's first log file, or all of its files.
    pub files: Vec<PathBuf>,
    /// Another run to overlay and set beside it.
    pub compare: Option<PathBuf>,
    /// Where the plots go; default: beside the first file.
    pub out: Option<PathBuf>,
}

/// What a report said and wrote.
#[derive(Debug, Clone)]
pub struct Report {
    /// Metrics, timing and the list of files, to print.
    pub text: String,
    /// Every plot written, SVG and PNG.
    pub plots: Vec<PathBuf>,
    /// The run's recomputed summary.
    pub summary: Summary,
    /// The cycles each per-cycle topic of the run lacks, with their reasons
    /// ([`RunLog::missing`]); the run compared with is left out.
    pub missing: Vec<TopicGap>,
}

/// One run read and analysed, with the name it is shown under.
struct Loaded {
    log: RunLog,
    analysis: Analysis,
    label: String,
    missing: Vec<TopicGap>,
}

fn load(files: &[PathBuf], progress: &mut Progress) -> Result<Loaded, ReportError> {
    let log = RunLog::read(files, &mut |done, total| {
        progress.set(done * 100 / total.max(1) / 2);
    })?;
    if log.cycles.values().all(|c| c.nav.is_none()) {
        return Err(ReportError::Empty(files[0].clone()));
    }
    let analysis = analyse(&log);
    let missing = log.missing();
    let label = match log.run_id() {
        Some(id) => format!("{} {id}", log.mission()),
        None => log.mission().to_string(),
    };
    Ok(Loaded {
        log,
        analysis,
        label,
        missing,
    })
}

/// Reads the run (and the one to compare with), prints nothing, writes every plot and returns
/// the text to print.
pub fn report(options: &ReportOptions) -> Result<Report, ReportError> {
    let first = options.files.first().ok_or(ReportError::NoFile)?;
    // Percent: reading takes the first half, drawing the second.
    let mut progress = Progress::new(100, "reading", "%");
    let main = load(&options.files, &mut progress)?;
    let other = match &options.compare {
        Some(path) => Some(load(std::slice::from_ref(path), &mut progress)?),
        None => None,
    };
    let dir = match &options.out {
        Some(dir) => dir.clone(),
        None => first
            .parent()
            .map_or_else(|| PathBuf::from("."), Path::to_path_buf),
    };
    std::fs::create_dir_all(&dir).map_err(|source| ReportError::OutDir {
        path: dir.clone(),
        source,
    })?;
    let stem = first
        .file_stem()
        .map_or_else(|| "run".to_string(), |s| s.to_string_lossy().into_owned());
    let mut traces = vec![Trace {
        label: main.label.clone(),
        analysis: &main.analysis,
    }];
    if let Some(o) = &other {
        traces.push(Trace {
            label: o.label.clone(),
            analysis: &o.analysis,
        });
    }
    progress.set_message("drawing");
    let mut plots = Vec::new();
    for (i, figure) in Figure::ALL.iter().enumerate() {
        plots.extend(plot::write_figure(*figure, &traces, &dir, &stem)?);
        progress.set(50 + (i as u64 + 1) * 50 / Figure::ALL.len() as u64);
    }
    let mut text = String::new();
    describe(&mut text, &main);
    match &other {
        None => {
            text.push_str(&main.analysis.summary.to_string());
            text.push_str(&main.analysis.timing.to_string());
        }
        Some(o) => {
            describe(&mut text, o);
            text.push_str(&side_by_side(
                (&main.label, &main.analysis.summary),
                (&o.label, &o.analysis.summary),
            ));
            let _ = writeln!(text, "  timing of {}", main.label);
            text.push_str(&main.analysis.timing.to_string());
            let _ = writeln!(text, "  timing of {}", o.label);
            text.push_str(&o.analysis.timing.to_string());
        }
    }
    for p in &plots {
        let _ = writeln!(text, "  plot                 {}", p.display());
    }
    Ok(Report {
        text,
        plots,
        summary: main.analysis.summary,
        missing: main.missing,
    })
}

/// Which files a run was read from, which navigation cycles it lacks, and, per topic, which
/// cycles it lacks and why.
fn describe(text: &mut String, run: &Loaded) {
    let _ = writeln!(text, "auv: report of {}", run.label);
    for f in &run.log.files {
        let _ = writeln!(text, "  log                  {}", f.display());
    }
    let navs = run.log.cycles.values().filter(|c| c.nav.is_some()).count();
    let gaps = run.log.gaps();
    let missing: u64 = gaps.iter().map(|(a, b)| b - a + 1).sum();
    let list: Vec<String> = gaps
        .iter()
        .map(|(a, b)| {
            if a == b {
                a.to_string()
            } else {
                format!("{a}-{b}")
            }
        })
        .collect();
    let _ = write!(
        text,
        "  cycles in the log    {navs:>10}  ({} files, {} duplicates left out)",
        run.log.files.len(),
        run.log.duplicates
    );
    if missing > 0 {
        let _ = write!(text, "; missing {missing}: {}", list.join(", "));
    }
    text.push('\n');
    for gap in &run.missing {
        let _ = writeln!(
            text,
            "  missing cycles       {:>10}  on {}: {gap}",
            gap.cycles(),
            gap.topic.name(),
        );
    }
    for (topic, n) in &run.log.refused {
        let _ = writeln!(text, "  refused samples      {n:>10}  on {topic}");
    }
}

/// Two runs' metrics in two columns.
pub fn side_by_side(a: (&str, &Summary), b: (&str, &Summary)) -> String {
    let mut rows: Vec<(String, String, String)> = Vec::new();
    let mut row = |name: &str, f: &dyn Fn(&Summary) -> String| {
        rows.push((name.to_string(), f(a.1), f(b.1)));
    };
    row("cycles", &|s| s.cycles.to_string());
    row("simulated (s)", &|s| format!("{:.1}", s.sim_time_s));
    row("last waypoint (s)", &|s| {
        s.time_to_last_waypoint_s
            .map_or_else(|| "not reached".to_string(), |t| format!("{t:.1}"))
    });
    row("path length (m)", &|s| format!("{:.1}", s.path_length_m));
    row("cross-track RMS (m)", &|s| {
        format!("{:.2}", s.cross_track.rms_m)
    });
    row("cross-track max (m)", &|s| {
        format!("{:.2}", s.cross_track.max_m)
    });
    row("  outside avoidance RMS", &|s| {
        format!("{:.2}", s.cross_track_outside_avoidance.rms_m)
    });
    row("  outside avoidance max", &|s| {
        format!("{:.2}", s.cross_track_outside_avoidance.max_m)
    });
    let mut ids: Vec<u32> =
        a.1.clearances
            .iter()
            .chain(&b.1.clearances)
            .map(|c| c.obstacle_id)
            .collect();
    ids.sort_unstable();
    ids.dedup();
    for id in ids {
        let clearance = move |s: &Summary| {
            s.clearances
                .iter()
                .find(|c| c.obstacle_id == id)
                .map_or_else(
                    || "-".to_string(),
                    |c| format!("{:.1} at {:.1} s", c.min_clearance_m, c.at_time_s),
                )
        };
        row(&format!("obstacle {id} clearance (m)"), &clearance);
    }
    row("collision", &|s| s.collision.to_string());
    row("circles met", &|s| s.circles_met.to_string());
    row("rudder mean |deg|", &|s| {
        format!("{:.2}", s.rudder.mean_abs_deg)
    });
    row("rudder saturated (s)", &|s| {
        format!("{:.1}", s.rudder.saturated_s)
    });
    row("stern mean |deg|", &|s| {
        format!("{:.2}", s.stern.mean_abs_deg)
    });
    row("stern saturated (s)", &|s| {
        format!("{:.1}", s.stern.saturated_s)
    });
    let width = rows
        .iter()
        .map(|r| r.1.len())
        .chain([a.0.len()])
        .max()
        .unwrap_or(0);
    let mut out = format!("  {:<26} {:<width$}   {}\n", "", a.0, b.0);
    for (name, x, y) in rows {
        let _ = writeln!(out, "  {name:<26} {x:<width$}   {y}");
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeMap;

    /// The launch file of the unit tests: a 120 m leg at 30 m depth at 2 Hz.
    pub const LAUNCH: &str = r#"
[mission]
name = "unit"
control_rate_hz = 2.0
time_limit_s = 60.0

[vehicle]
position_m = [0.0, 0.0, 30.0]

[planner]
waypoints_m = [[0.0, 0.0, 30.0], [120.0, 0.0, 30.0]]
acceptance_radius_m = 10.0
vehicle_radius_m = 5.0
avoidance_radius_m = 60.0
max_pitch_cmd_deg = 30.0
algorithm = { kind = "vff", attract_magnitude = 1.0, track_magnitude = 0.5, repulse_magnitude = 2.0 }
"#;

    #[test]
    fn the_description_says_what_each_topic_lacks_and_why() {
        use ipc_types::{event_kind, Header, ProcessKind, StageTiming, SupervisorEvent};
        let full = || Cycle {
            nav: Some(Default::default()),
            truth: Some(Default::default()),
            tracks: Some(Default::default()),
            guidance: Some(Default::default()),
            fin: Some(Default::default()),
        };
        let mut cycles: Vec<Cycle> = (0..=20).map(|_| full()).collect();
        for k in [5, 12, 13] {
            cycles[k].guidance = None;
        }
        let mut log = run_of(cycles);
        log.timings.push(StageTiming {
            header: Header::new(6, 3.0),
            process: ProcessKind::Planner as u32,
            skipped: 1,
            ..StageTiming::default()
        });
        log.events.push(SupervisorEvent::new(
            Header::new(5, 2.5),
            event_kind::DEADLINE_MISS,
            ProcessKind::Planner,
            0.0,
            &auv_analysis::timing::Miss {
                cycle: 5,
                process: ProcessKind::Planner,
                end_to_end: false,
                took_ns: None,
                budget_ns: 1_000_000,
                skipped: 1,
            }
            .to_string(),
        ));
        let run = Loaded {
            analysis: analyse(&log),
            missing: log.missing(),
            label: "unit".to_string(),
            log,
        };
        let mut text = String::new();
        describe(&mut text, &run);
        let lines: Vec<&str> = text.lines().filter(|l| l.contains("missing")).collect();
        assert_eq!(
            lines,
            [
                "  missing cycles                3  on auv/guidance: 5 (planner skipped it; \
                 its timing, deadline events), 12-13 (unexplained)"
            ],
            "{text}"
        );
    }

    /// A run of `cycles` (numbered from 0) under [`LAUNCH`].
    pub fn run_of(cycles: Vec<Cycle>) -> RunLog {
        let launch = auv_launch::LaunchFile::parse(Path::new("unit.toml"), LAUNCH).expect("launch");
        RunLog {
            files: vec![PathBuf::from("unit.mcap")],
            metadata: BTreeMap::new(),
            setup: launch.run_setup(),
            cycles: cycles
                .into_iter()
                .enumerate()
                .map(|(k, c)| (k as u64, c))
                .collect(),
            timings: Vec::new(),
            events: Vec::new(),
            duplicates: 0,
            refused: BTreeMap::new(),
            refused_cycles: BTreeMap::new(),
        }
    }
}
