//! Drawing: every [`Figure`] of a report as PNG and SVG, for one run or a run and the runs it is
//! compared with ([`Trace`]). Long series are thinned for drawing only ([`decimate`],
//! [`stride`]); the numbers of the report never see that.

use crate::ReportError;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;
use std::path::{Path, PathBuf};

mod common;
mod paths;
pub use common::{
    bounds, stride, Figure, Trace, COMMAND_COLOUR, DRAW_POINTS, FONT, LIMIT_COLOUR, MARGIN,
    OBSTACLE_COLOUR, RUN_COLOURS, TRACK_COLOUR,
};
use common::{chart_2d, colour, draw_legend, legend_line, DrawResult};
use paths::{perspective, side, top};

const FONT_BYTES: &[u8] = epaint_default_fonts::HACK_REGULAR;

/// Bars of the latency histogram.
const HISTOGRAM_BINS: usize = 60;

/// Registers the embedded font once (under [`FONT`]); call it before drawing any text.
pub fn fonts() -> Result<(), ReportError> {
    static REGISTERED: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        plotters::style::register_font(FONT, FontStyle::Normal, FONT_BYTES).is_ok()
    });
    if ok {
        Ok(())
    } else {
        Err(ReportError::Font)
    }
}

/// Writes `figure` of `traces` (the first is the run reported) as `<dir>/<stem>.<name>.svg`
/// and `.png`; returns both paths.
pub fn write_figure(
    figure: Figure,
    traces: &[Trace],
    dir: &Path,
    stem: &str,
) -> Result<[PathBuf; 2], ReportError> {
    fonts()?;
    let svg = dir.join(format!("{stem}.{}.svg", figure.name()));
    let png = dir.join(format!("{stem}.{}.png", figure.name()));
    let failed = |path: &Path, e: Box<dyn std::error::Error>| ReportError::Plot {
        path: path.to_path_buf(),
        message: e.to_string(),
    };
    {
        let root = SVGBackend::new(&svg, figure.size()).into_drawing_area();
        draw(figure, traces, &root).map_err(|e| failed(&svg, e))?;
        root.present().map_err(|e| failed(&svg, e.into()))?;
    }
    {
        let root = BitMapBackend::new(&png, figure.size()).into_drawing_area();
        draw(figure, traces, &root).map_err(|e| failed(&png, e))?;
        root.present().map_err(|e| failed(&png, e.into()))?;
    }
    Ok([svg, png])
}

fn draw<DB: DrawingBackend>(
    figure: Figure,
    traces: &[Trace],
    root: &DrawingArea<DB, Shift>,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    match figure {
        Figure::Top => top(traces, root),
        Figure::Side => side(traces, root),
        Figure::Perspective => perspective(traces, root),
        Figure::Fins => fins(&traces[..1], root),
        Figure::Errors => errors(traces, root),
        Figure::Forces => forces(&traces[..1], root),
        Figure::Latency => latency(&traces[..1], root),
    }
}

/// At most `max` points of the finite values of `points` (in x order): per bucket its first,
/// smallest and largest, so peaks survive.
pub fn decimate(points: &[(f64, f64)], max: usize) -> Vec<(f64, f64)> {
    let finite: Vec<(f64, f64)> = points
        .iter()
        .copied()
        .filter(|(x, y)| x.is_finite() && y.is_finite())
        .collect();
    let buckets = (max / 3).max(1);
    if finite.len() <= max {
        return finite;
    }
    let size = finite.len().div_ceil(buckets);
    let mut out = Vec::with_capacity(max);
    for bucket in finite.chunks(size) {
        let mut keep = [0, 0, 0];
        for (i, (_, y)) in bucket.iter().enumerate() {
            if *y < bucket[keep[1]].1 {
                keep[1] = i;
            }
            if *y > bucket[keep[2]].1 {
                keep[2] = i;
            }
        }
        keep.sort_unstable();
        let mut last = usize::MAX;
        for i in keep {
            if i != last {
                out.push(bucket[i]);
                last = i;
            }
        }
    }
    out
}

/// One line of a time plot.
struct Line<'a> {
    label: String,
    time_s: &'a [f64],
    values: Vec<f64>,
    colour: RGBColor,
}

/// A panel of lines against time, with dashed horizontal `marks` (value, label).
fn time_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    caption: &str,
    y_desc: &str,
    lines: &[Line],
    marks: &[(f64, &str)],
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let t = bounds(
        lines
            .iter()
            .flat_map(|l| [l.time_s.first(), l.time_s.last()])
            .flatten()
            .copied(),
        0.0,
    );
    let y = bounds(
        lines
            .iter()
            .flat_map(|l| l.values.iter().copied())
            .chain(marks.iter().map(|m| m.0)),
        0.05,
    );
    let mut chart = chart_2d(area, caption, t, y)?;
    chart
        .configure_mesh()
        .x_desc("time (s)")
        .y_desc(y_desc)
        .label_style((FONT, 14))
        .draw()?;
    for (value, label) in marks {
        let drawn = chart.draw_series(DashedLineSeries::new(
            vec![(t.0, *value), (t.1, *value)],
            8,
            6,
            LIMIT_COLOUR.stroke_width(1),
        ))?;
        if !label.is_empty() {
            drawn
                .label(label.to_string())
                .legend(legend_line(LIMIT_COLOUR));
        }
    }
    for line in lines {
        let points: Vec<(f64, f64)> = line
            .time_s
            .iter()
            .copied()
            .zip(line.values.iter().copied())
            .collect();
        chart
            // One pixel wide: plotters' wider lines grow spikes where a series jumps.
            .draw_series(LineSeries::new(
                decimate(&points, DRAW_POINTS),
                line.colour.stroke_width(1),
            ))?
            .label(line.label.clone())
            .legend(legend_line(line.colour));
    }
    draw_legend(&mut chart)
}

fn degrees(values: &[f64]) -> Vec<f64> {
    values.iter().map(|v| v.to_degrees()).collect()
}

fn fins<DB: DrawingBackend>(traces: &[Trace], root: &DrawingArea<DB, Shift>) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let a = traces[0].analysis;
    let s = &a.series;
    let limit = a.fin_limit_rad.to_degrees();
    let panels = root.split_evenly((2, 1));
    for (panel, (name, angle, command)) in panels.iter().zip([
        ("Rudder", &s.rudder_rad, &s.rudder_cmd_rad),
        ("Stern plane", &s.stern_rad, &s.stern_cmd_rad),
    ]) {
        time_panel(
            panel,
            name,
            "deflection (deg)",
            &[
                Line {
                    label: "command".into(),
                    time_s: &s.time_s,
                    values: degrees(command),
                    colour: COMMAND_COLOUR,
                },
                Line {
                    label: "angle".into(),
                    time_s: &s.time_s,
                    values: degrees(angle),
                    colour: colour(0),
                },
            ],
            &[(limit, "limit"), (-limit, "")],
        )?;
    }
    Ok(())
}

fn errors<DB: DrawingBackend>(traces: &[Trace], root: &DrawingArea<DB, Shift>) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let panels = root.split_evenly((2, 1));
    let cross: Vec<Line> = traces
        .iter()
        .enumerate()
        .map(|(i, t)| Line {
            label: t.label.clone(),
            time_s: &t.analysis.series.time_s,
            values: t.analysis.series.cross_track_m.clone(),
            colour: colour(i),
        })
        .collect();
    time_panel(
        &panels[0],
        "Cross-track error",
        "distance to the track (m)",
        &cross,
        &[],
    )?;
    let mut clearance_lines = Vec::new();
    let mut clearance_times = Vec::new();
    for (i, t) in traces.iter().enumerate() {
        for (id, values) in &t.analysis.series.clearance_m {
            clearance_times.push((
                i,
                format!("{}: obstacle {id}", t.label),
                values.iter().map(|v| v.0).collect::<Vec<f64>>(),
                values.iter().map(|v| v.1).collect::<Vec<f64>>(),
            ));
        }
    }
    for (n, (i, label, time, values)) in clearance_times.iter().enumerate() {
        // Runs keep their colour; a run's second obstacle a lighter shade.
        let c = colour(*i);
        let shade = (n % 2) as u8 * 60;
        clearance_lines.push(Line {
            label: label.clone(),
            time_s: time,
            values: values.clone(),
            colour: RGBColor(
                c.0.saturating_add(shade),
                c.1.saturating_add(shade),
                c.2.saturating_add(shade),
            ),
        });
    }
    let radius = traces[0].analysis.vehicle_radius_m;
    time_panel(
        &panels[1],
        "Clearance to each obstacle (centre distance minus radius)",
        "clearance (m)",
        &clearance_lines,
        &[(radius, "vehicle circle"), (0.0, "")],
    )
}

fn forces<DB: DrawingBackend>(traces: &[Trace], root: &DrawingArea<DB, Shift>) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let s = &traces[0].analysis.series;
    let panels = root.split_evenly((2, 1));
    for (plane, (panel, name)) in panels
        .iter()
        .zip(["horizontal plane", "vertical plane"])
        .enumerate()
    {
        time_panel(
            panel,
            &format!("Force magnitudes, {name}"),
            "magnitude",
            &[
                Line {
                    label: "alpha (attraction)".into(),
                    time_s: &s.time_s,
                    values: s.alpha[plane].clone(),
                    colour: RUN_COLOURS[0],
                },
                Line {
                    label: "beta (track keeping)".into(),
                    time_s: &s.time_s,
                    values: s.beta[plane].clone(),
                    colour: RUN_COLOURS[2],
                },
                Line {
                    label: "gamma (repulsion, largest)".into(),
                    time_s: &s.time_s,
                    values: s.gamma_max[plane].clone(),
                    colour: RUN_COLOURS[1],
                },
            ],
            &[],
        )?;
    }
    Ok(())
}

/// Histogram counts of `values` in `bins` equal bins over `range`; values beyond it go to the
/// last bin.
pub fn histogram(values: &[f64], range: (f64, f64), bins: usize) -> Vec<u64> {
    let mut counts = vec![0; bins.max(1)];
    let width = (range.1 - range.0) / counts.len() as f64;
    for v in values.iter().filter(|v| v.is_finite()) {
        let i = if width > 0.0 {
            (((v - range.0) / width).floor().max(0.0) as usize).min(counts.len() - 1)
        } else {
            0
        };
        counts[i] += 1;
    }
    counts
}

fn latency<DB: DrawingBackend>(traces: &[Trace], root: &DrawingArea<DB, Shift>) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let a = traces[0].analysis;
    let deadline = a.timing.end_to_end_deadline_us;
    let largest = a.end_to_end_us.iter().copied().fold(0.0, f64::max);
    let top = largest.max(deadline) * 1.05;
    let top = if top > 0.0 { top } else { 1.0 };
    let counts = histogram(&a.end_to_end_us, (0.0, top), HISTOGRAM_BINS);
    let width = top / HISTOGRAM_BINS as f64;
    let highest = counts.iter().copied().max().unwrap_or(0).max(1) as f64;
    let caption = format!(
        "End-to-end latency, {} cycles (p50 {:.1} us, p99 {:.1} us, {} misses)",
        a.end_to_end_us.len(),
        a.timing.end_to_end.p50_us,
        a.timing.end_to_end.p99_us,
        a.timing.end_to_end_misses
    );
    let mut chart = chart_2d(root, &caption, (0.0, top), (0.0, highest * 1.1))?;
    chart
        .configure_mesh()
        .x_desc("navigation state published to fin command received (us)")
        .y_desc("cycles")
        .label_style((FONT, 14))
        .draw()?;
    chart
        .draw_series(counts.iter().enumerate().map(|(i, n)| {
            let x0 = i as f64 * width;
            Rectangle::new([(x0, 0.0), (x0 + width, *n as f64)], colour(0).filled())
        }))?
        .label("cycles")
        .legend(|(x, y)| Rectangle::new([(x, y - 5), (x + 20, y + 5)], colour(0).filled()));
    chart
        .draw_series(DashedLineSeries::new(
            vec![(deadline, 0.0), (deadline, highest * 1.1)],
            8,
            6,
            LIMIT_COLOUR.stroke_width(2),
        ))?
        .label(format!("deadline {deadline:.0} us"))
        .legend(legend_line(LIMIT_COLOUR));
    draw_legend(&mut chart)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Thins `n` points of y = f(i) to at most `max` and checks the count, the order and that
    /// the extremes survive.
    fn check(n: usize, max: usize, f: impl Fn(usize) -> f64) {
        let points: Vec<(f64, f64)> = (0..n).map(|i| (i as f64, f(i))).collect();
        let thin = decimate(&points, max);
        assert!(thin.len() <= max.max(n.min(max)), "{} > {max}", thin.len());
        assert!(thin.windows(2).all(|w| w[0].0 < w[1].0), "out of order");
        let finite = points.iter().filter(|p| p.1.is_finite());
        let lo = finite.clone().map(|p| p.1).fold(f64::INFINITY, f64::min);
        let hi = finite.map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
        assert!(thin.iter().any(|p| p.1 == lo) && thin.iter().any(|p| p.1 == hi));
        assert!(thin.iter().all(|p| p.1.is_finite()));
    }

    #[test]
    fn thinning_keeps_order_and_peaks() {
        check(10, 100, |i| i as f64);
        check(17_000, DRAW_POINTS, |i| (i as f64 * 0.01).sin());
        // One spike in a flat series survives.
        check(17_000, 300, |i| if i == 12_345 { 9.0 } else { 0.0 });
        // Gaps (NaN) are left out.
        check(5_000, 300, |i| if i % 7 == 0 { f64::NAN } else { i as f64 });
        let s = stride(&(0..10).collect::<Vec<_>>(), 4);
        assert_eq!(s, [0, 3, 6, 9]);
        assert_eq!(stride(&(0..11).collect::<Vec<_>>(), 4), [0, 3, 6, 9, 10]);
    }

    #[test]
    fn histogram_bins() {
        assert_eq!(
            histogram(&[0.0, 0.5, 1.0, 3.9, 10.0, f64::NAN], (0.0, 4.0), 4),
            [2, 1, 0, 2]
        );
    }
}
