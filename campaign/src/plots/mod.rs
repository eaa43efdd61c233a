//! A campaign report as files. [`write_report`] writes into one folder `report.txt` (the
//! report's text, [`CampaignReport`]'s `Display`), `report.json` (the whole report with every
//! run's result) and the plots of [`Plot`], each as `<plot>.png` and `<plot>.svg`:
//! `clearance` (every run's least clearance, a row per variant, with the collision and
//! vehicle-circle lines), `cross_track` (the cross-track RMS outside avoidance, a row per
//! variant, medians marked), `outcomes` (the clear / near miss / collision shares per encounter
//! class, a panel per variant) and `collision_rate` (the collision rate per class and variant
//! with its 95 % Wilson interval, over all runs and over avoidable encounters). Text is set in
//! the font [`auv_report::plot`] embeds, in its colours.
//!
//! JSON has no infinity: serde_json writes a non-finite `f64` as `null`, so `report.json` stays
//! valid JSON. A report can hold infinities: an encounter without obstacles has infinite
//! nominal and best clearances ([`Avoidability`](crate::Avoidability)), and a summary without a
//! navigation state an infinite final distance to the goal ([`RunMetrics`](crate::RunMetrics));
//! those fields read back as `null`.
//!
//! The report does not carry the vehicle's radius; the near-miss line is drawn at
//! [`VEHICLE_CIRCLE_M`], the paper's vehicle circle.

use std::path::{Path, PathBuf};

use auv_report::plot::fonts;
use plotters::prelude::*;

use crate::CampaignReport;

mod bars;
mod data;
mod figure;
mod header;
mod rows;
mod style;

use data::Data;
use figure::Figure;
pub use figure::{Plot, VEHICLE_CIRCLE_M};

/// Everything that can go wrong while writing a report; each names the file.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    #[error("cannot create {}: {source}", path.display())]
    OutDir {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("cannot write {}: {source}", path.display())]
    Write {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{}: the report does not serialise: {source}", path.display())]
    Json {
        path: PathBuf,
        source: serde_json::Error,
    },
    #[error("{}: the embedded font does not load", path.display())]
    Font { path: PathBuf },
    #[error("drawing {}: {message}", path.display())]
    Draw { path: PathBuf, message: String },
}

/// Writes `report.txt`, `report.json` and every [`Plot`] as PNG and SVG into `out` (created
/// if needed); returns every path written, in that order.
pub fn write_report(report: &CampaignReport, out: &Path) -> Result<Vec<PathBuf>, PlotError> {
    std::fs::create_dir_all(out).map_err(|source| PlotError::OutDir {
        path: out.to_path_buf(),
        source,
    })?;
    let write = |path: PathBuf, text: String| {
        std::fs::write(&path, text)
            .map(|()| path.clone())
            .map_err(|source| PlotError::Write { path, source })
    };
    let mut written = vec![write(out.join("report.txt"), report.to_string())?];
    let json_path = out.join("report.json");
    let json = serde_json::to_string_pretty(report).map_err(|source| PlotError::Json {
        path: json_path.clone(),
        source,
    })?;
    written.push(write(json_path, json + "\n")?);
    let data = Data::of(report);
    for plot in Plot::ALL {
        let png = out.join(format!("{}.png", plot.name()));
        let svg = out.join(format!("{}.svg", plot.name()));
        fonts().map_err(|_| PlotError::Font { path: png.clone() })?;
        let figure = Figure::of(plot, &data);
        let size = figure.size();
        let failed = |path: &Path, e: Box<dyn std::error::Error>| PlotError::Draw {
            path: path.to_path_buf(),
            message: e.to_string(),
        };
        {
            let root = BitMapBackend::new(&png, size).into_drawing_area();
            figure.draw(&root).map_err(|e| failed(&png, e))?;
            root.present().map_err(|e| failed(&png, e.into()))?;
        }
        {
            let root = SVGBackend::new(&svg, size).into_drawing_area();
            figure.draw(&root).map_err(|e| failed(&svg, e))?;
            root.present().map_err(|e| failed(&svg, e.into()))?;
        }
        written.extend([png, svg]);
    }
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::data::{class_lines, jitter};
    use super::rows::quantile;
    use super::style::{fit, label_colour, text_size, TICK, WIDTH};
    use super::*;
    use crate::result::{Avoidability, ObstacleResult, RunMetrics, RunResult};
    use crate::stats::summarize;
    use crate::Outcome;
    use auv_report::plot::RUN_COLOURS;

    const LABELS: [&str; 3] = [
        "default/ideal",
        "vff/realistic",
        "fuzzy/realistic-long-grid",
    ];
    const CLASSES: [&str; 3] = ["head_on", "crossing_port", "static_beside_track"];

    /// Run `index` of `label` in `class` with least clearance `clearance` (`None`: no
    /// obstacles) and cross-track RMS outside avoidance `cross` (`None`: no cycles outside).
    fn run(
        index: usize,
        label: &str,
        class: Option<&str>,
        clearance: Option<f64>,
        cross: Option<f64>,
        avoidable: bool,
    ) -> RunResult {
        let outcome = match clearance {
            Some(c) if c < 0.0 => Outcome::Collision,
            Some(c) if c < VEHICLE_CIRCLE_M => Outcome::NearMiss,
            _ => Outcome::Clear,
        };
        RunResult {
            index,
            name: format!("run-{index:04}"),
            encounter: class.map(|_| index),
            class: class.map(str::to_string),
            track: class.map(|_| "north".to_string()),
            label: label.to_string(),
            launch_hash: format!("{index:016x}"),
            exit_code: Some(0),
            outcome,
            obstacles: clearance
                .map(|c| ObstacleResult {
                    id: 1,
                    clearance_m: c,
                    cpa_distance_m: c + 30.0,
                    cpa_time_s: 100.0,
                })
                .into_iter()
                .collect(),
            min_clearance_m: clearance,
            metrics: Some(RunMetrics {
                goal_reached: true,
                final_distance_to_goal_m: 3.0,
                cross_track_rms_inside_m: 40.0,
                cross_track_rms_outside_m: cross.unwrap_or(0.0),
                cycles_outside: if cross.is_some() { 500 } else { 0 },
                course_swing_deg: 90.0,
                path_length_m: 2000.0,
                time_s: 900.0,
                rudder_saturated_s: 1.0,
                stern_saturated_s: 0.0,
                track_regained_s: Some(60.0),
            }),
            avoidability: Some(Avoidability {
                onset_time_s: clearance.map(|_| 50.0),
                // Infinite without obstacles, as the search gives.
                nominal_clearance_m: clearance.map(|c| c - 10.0),
                best_clearance_m: clearance.map(|c| c + 40.0),
                collision_avoidable: avoidable,
                near_miss_avoidable: avoidable,
                seen_before_onset: None,
            }),
            failures: Vec::new(),
            wall_s: 12.5,
        }
    }

    fn report(results: Vec<RunResult>) -> CampaignReport {
        CampaignReport {
            name: "synthetic".into(),
            id: "0123456789abcdef".into(),
            runs: results.len(),
            done: results.len(),
            statistics: summarize(&results),
            failed: Vec::new(),
            run_wall_s: results.iter().map(|r| r.wall_s).sum(),
            results,
        }
    }

    /// Three labels over three classes, with collisions, near misses, runs without obstacles
    /// and runs without cycles outside avoidance.
    fn synthetic() -> CampaignReport {
        let mut results = Vec::new();
        for (l, label) in LABELS.iter().enumerate() {
            for (c, class) in CLASSES.iter().enumerate() {
                for k in 0..8 {
                    let i = results.len();
                    let spread = (jitter(i * 7 + 3) - 0.2) * 90.0;
                    let clearance = 25.0 + spread - 12.0 * l as f64 - 8.0 * c as f64;
                    let cross = (k % 3 != 0).then_some(1.0 + l as f64 + jitter(i) * 4.0);
                    results.push(run(i, label, Some(class), Some(clearance), cross, k != 7));
                }
            }
            // The base launch file's own run, without obstacles.
            let i = results.len();
            results.push(run(i, label, None, None, Some(2.0), true));
        }
        report(results)
    }

    /// A folder of its own under the temporary folder.
    fn temp_out(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!(
            "auv-campaign-plots-{name}-{}-{:x}",
            std::process::id(),
            std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(0, |d| d.as_nanos())
        ));
        let _ = std::fs::remove_dir_all(&dir);
        dir
    }

    fn expected_files() -> Vec<String> {
        let mut names = vec!["report.txt".to_string(), "report.json".to_string()];
        for plot in Plot::ALL {
            names.push(format!("{}.png", plot.name()));
            names.push(format!("{}.svg", plot.name()));
        }
        names
    }

    /// Every text of an SVG, joined.
    fn svg_text(path: &Path) -> String {
        let text = std::fs::read_to_string(path).unwrap();
        let doc = roxmltree::Document::parse(&text)
            .unwrap_or_else(|e| panic!("{}: not XML: {e}", path.display()));
        assert_eq!(doc.root_element().tag_name().name(), "svg");
        doc.descendants()
            .filter(|n| n.tag_name().name() == "text")
            .filter_map(|n| n.text())
            .collect::<Vec<_>>()
            .join("\n")
    }

    /// Checks that `path` is a PNG of at least `min` pixels that is not blank.
    fn check_png(path: &Path, min: (u32, u32)) {
        let bytes = std::fs::read(path).unwrap();
        assert!(
            bytes.starts_with(b"\x89PNG\r\n\x1a\n"),
            "{}: no PNG signature",
            path.display()
        );
        let mut reader = png::Decoder::new(bytes.as_slice())
            .read_info()
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let mut pixels = vec![0; reader.output_buffer_size()];
        let frame = reader
            .next_frame(&mut pixels)
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert!(
            frame.width >= min.0 && frame.height >= min.1,
            "{}: {}x{}",
            path.display(),
            frame.width,
            frame.height
        );
        let px = &pixels[..3];
        let other = pixels[..frame.buffer_size()]
            .chunks(3)
            .filter(|p| *p != px)
            .count();
        assert!(other > 1000, "{}: nearly blank", path.display());
    }

    /// Every file of a report of three labels over three classes, checked for content.
    #[test]
    fn writes_every_file() {
        let report = synthetic();
        let out = temp_out("full");
        let written = write_report(&report, &out).unwrap();
        let names: Vec<String> = written
            .iter()
            .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
            .collect();
        assert_eq!(names, expected_files());
        assert!(written.iter().all(|p| p.parent() == Some(out.as_path())));

        let text = std::fs::read_to_string(out.join("report.txt")).unwrap();
        assert_eq!(text, report.to_string());

        // A run without obstacles has no clearance to assess: null.
        let json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap())
                .unwrap();
        let results = json["results"].as_array().unwrap();
        assert_eq!(results.len(), report.results.len());
        let without = results.iter().find(|r| r["class"].is_null()).unwrap();
        assert!(without["avoidability"]["nominal_clearance_m"].is_null());
        assert_eq!(
            json["statistics"]["by_label_and_class"]
                .as_array()
                .unwrap()
                .len(),
            LABELS.len() * CLASSES.len()
        );

        for plot in Plot::ALL {
            check_png(&out.join(format!("{}.png", plot.name())), (WIDTH, 400));
            let text = svg_text(&out.join(format!("{}.svg", plot.name())));
            for label in LABELS {
                assert!(text.contains(label), "{}: no {label}", plot.name());
            }
        }
        let clearance = svg_text(&out.join("clearance.svg"));
        assert!(clearance.contains("collision") && clearance.contains("near miss (20 m circle)"));
        assert!(svg_text(&out.join("cross_track.svg")).contains("median "));
        for plot in [Plot::Outcomes, Plot::CollisionRate] {
            let text = svg_text(&out.join(format!("{}.svg", plot.name())));
            for name in ["head on", "crossing", "beside track", "all classes"] {
                assert!(text.contains(name), "{}: no {name}", plot.name());
            }
        }
        std::fs::remove_dir_all(&out).unwrap();
    }

    /// A report without runs still writes every file, the plots saying there is nothing.
    #[test]
    fn empty_report_writes_files() {
        let report = report(Vec::new());
        let out = temp_out("empty");
        let written = write_report(&report, &out).unwrap();
        assert_eq!(written.len(), expected_files().len());
        assert!(written.iter().all(|p| p.is_file()));
        let json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap())
                .unwrap();
        assert_eq!(json["results"].as_array().unwrap().len(), 0);
        for plot in Plot::ALL {
            check_png(&out.join(format!("{}.png", plot.name())), (WIDTH, 200));
            assert!(svg_text(&out.join(format!("{}.svg", plot.name()))).contains("no run"));
        }
        std::fs::remove_dir_all(&out).unwrap();
    }

    /// A report whose runs all lack obstacles and classes: distribution rows say "none" or the
    /// plot says there is nothing, the class axes show "all classes" alone.
    #[test]
    fn runs_without_obstacles() {
        let report = report(vec![
            run(0, "a", None, None, None, true),
            run(1, "b", None, None, Some(3.0), true),
        ]);
        let out = temp_out("bare");
        write_report(&report, &out).unwrap();
        assert!(svg_text(&out.join("clearance.svg")).contains("no run with obstacles"));
        let cross = svg_text(&out.join("cross_track.svg"));
        assert!(cross.contains("none") && cross.contains("b (n=1)"));
        assert!(svg_text(&out.join("outcomes.svg")).contains("all classes"));
        std::fs::remove_dir_all(&out).unwrap();
    }

    #[test]
    fn helpers() {
        fonts().unwrap();
        assert_eq!(quantile(&[1.0], 0.25), 1.0);
        assert_eq!(quantile(&[1.0, 2.0, 3.0, 4.0], 0.5), 2.5);
        assert_eq!(quantile(&[1.0, 2.0, 3.0, 4.0, 5.0], 0.25), 2.0);
        assert!((0..1000).map(jitter).all(|j| (0.0..1.0).contains(&j)));
        assert_eq!(class_lines("head_on"), ["head on"]);
        assert_eq!(
            class_lines("static_beside_track"),
            ["static", "beside track"]
        );
        assert_eq!(class_lines("crossing_starboard"), ["crossing", "starboard"]);
        assert_eq!(label_colour(0), RUN_COLOURS[0]);
        assert_eq!(label_colour(8), label_colour(0));
        assert_eq!(fit("default/ideal", TICK, 1000), "default/ideal");
        let long = "fuzzy/".repeat(40);
        let cut = fit(&long, TICK, 300);
        assert!(
            cut.contains("...") && text_size(&cut, TICK).0 <= 300,
            "{cut}"
        );
        assert!(
            cut.starts_with("fuzzy/") && cut.ends_with("/fuzzy/"),
            "{cut}"
        );
    }
}
