//! The distribution plots ([`Rows`]): a row per label of its runs' values as dots, with box,
//! whiskers, median and the vertical [`Mark`]s of thresholds.

use auv_report::plot::{bounds, FONT, MARGIN};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

use super::data::Row;
use super::style::{
    fit, message, outcome_colour, style, text_size, DrawResult, Ticked, BOX_COLOUR, BOX_HALF, DESC,
    HEADROOM, JITTER_HALF, MAX_NAME_PX, NOTE, NOTE_COLOUR, TICK, X_AREA,
};

/// A vertical line across a distribution plot.
pub(super) struct Mark {
    pub(super) value: f64,
    pub(super) text: String,
    pub(super) colour: RGBColor,
}

/// A distribution plot: a row per label.
pub(super) struct Rows {
    pub(super) rows: Vec<Row>,
    pub(super) x_desc: &'static str,
    pub(super) unit: &'static str,
    pub(super) marks: Vec<Mark>,
    /// The axis starts at 0 (values are never negative).
    pub(super) from_zero: bool,
    /// Shown when no row has a value.
    pub(super) empty: &'static str,
}

/// The `p` quantile of `sorted` (linear between ranks); `sorted` is not empty.
pub(super) fn quantile(sorted: &[f64], p: f64) -> f64 {
    let h = (sorted.len() - 1) as f64 * p;
    let i = h.floor() as usize;
    match sorted.get(i + 1) {
        Some(next) => sorted[i] + (h - i as f64) * (next - sorted[i]),
        None => sorted[i],
    }
}

pub(super) fn draw_rows<DB: DrawingBackend>(
    spec: &Rows,
    area: &DrawingArea<DB, Shift>,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let values = || {
        spec.rows
            .iter()
            .flat_map(|r| r.dots.iter().map(|d| d.value))
    };
    if values().next().is_none() {
        return message(area, spec.empty);
    }
    let n = spec.rows.len();
    let (mut lo, hi) = bounds(values().chain(spec.marks.iter().map(|m| m.value)), 0.05);
    if spec.from_zero {
        lo = 0.0;
    }
    let names: Vec<String> = spec
        .rows
        .iter()
        .map(|r| {
            fit(
                &format!("{} (n={})", r.label, r.dots.len()),
                TICK,
                MAX_NAME_PX,
            )
        })
        .collect();
    let name_px = names
        .iter()
        .map(|t| text_size(t, TICK).0)
        .max()
        .unwrap_or(0);
    let top = n as f64 - 0.5 + HEADROOM;
    // Row i (from the top) is drawn at y = n - 1 - i.
    let y_of = |i: usize| (n - 1 - i) as f64;
    let mut chart = ChartBuilder::on(area)
        .margin(MARGIN)
        .margin_right(3 * MARGIN)
        .x_label_area_size(X_AREA)
        .y_label_area_size(name_px + 25)
        .build_cartesian_2d(lo..hi, Ticked::categories(n, HEADROOM))?;
    let row_name = |v: &f64| {
        let y = v.round();
        if y >= 0.0 && (y as usize) < n {
            names[n - 1 - y as usize].clone()
        } else {
            String::new()
        }
    };
    chart
        .configure_mesh()
        .x_desc(spec.x_desc)
        .y_label_formatter(&row_name)
        .label_style((FONT, TICK))
        .axis_desc_style((FONT, DESC))
        .bold_line_style(BLACK.mix(0.12))
        .light_line_style(BLACK.mix(0.04))
        .draw()?;
    for (k, mark) in spec.marks.iter().enumerate() {
        chart.draw_series(DashedLineSeries::new(
            vec![(mark.value, -0.5), (mark.value, top)],
            10,
            6,
            mark.colour.stroke_width(2),
        ))?;
        // Each label on its own line of the headroom, so close lines do not mix them.
        let y = top - 0.05 - k as f64 * 0.24;
        chart.draw_series(std::iter::once(Text::new(
            format!(" {}", mark.text),
            (mark.value, y),
            style(NOTE + 1, &mark.colour, HPos::Left, VPos::Top),
        )))?;
    }
    let span = hi - lo;
    for (i, row) in spec.rows.iter().enumerate() {
        let y0 = y_of(i);
        if row.dots.is_empty() {
            chart.draw_series(std::iter::once(Text::new(
                "  none",
                (lo, y0),
                style(NOTE, &NOTE_COLOUR, HPos::Left, VPos::Center),
            )))?;
            continue;
        }
        chart.draw_series(row.dots.iter().map(|d| {
            let c = outcome_colour(d.outcome);
            let style = if d.filled {
                c.mix(0.6).filled()
            } else {
                c.stroke_width(2)
            };
            let y = y0 + (2.0 * d.spread - 1.0) * JITTER_HALF;
            Circle::new((d.value, y), 4, style)
        }))?;
        let mut sorted: Vec<f64> = row.dots.iter().map(|d| d.value).collect();
        sorted.sort_by(f64::total_cmp);
        let (q1, median, q3) = (
            quantile(&sorted, 0.25),
            quantile(&sorted, 0.5),
            quantile(&sorted, 0.75),
        );
        let iqr = q3 - q1;
        let low = sorted
            .iter()
            .copied()
            .find(|v| *v >= q1 - 1.5 * iqr)
            .unwrap_or(q1);
        let high = sorted
            .iter()
            .rev()
            .copied()
            .find(|v| *v <= q3 + 1.5 * iqr)
            .unwrap_or(q3);
        let line = |points: Vec<(f64, f64)>, width: u32| {
            PathElement::new(points, BOX_COLOUR.stroke_width(width))
        };
        chart.draw_series([
            line(vec![(low, y0), (q1, y0)], 2),
            line(vec![(q3, y0), (high, y0)], 2),
            line(
                vec![(low, y0 - BOX_HALF / 2.0), (low, y0 + BOX_HALF / 2.0)],
                2,
            ),
            line(
                vec![(high, y0 - BOX_HALF / 2.0), (high, y0 + BOX_HALF / 2.0)],
                2,
            ),
            line(
                vec![
                    (q1, y0 - BOX_HALF),
                    (q3, y0 - BOX_HALF),
                    (q3, y0 + BOX_HALF),
                    (q1, y0 + BOX_HALF),
                    (q1, y0 - BOX_HALF),
                ],
                2,
            ),
            line(
                vec![
                    (median, y0 - BOX_HALF - 0.05),
                    (median, y0 + BOX_HALF + 0.05),
                ],
                4,
            ),
        ])?;
        // The median's value above the box, kept inside the plot near its edges.
        let h = match (median - lo) / span {
            f if f < 0.12 => HPos::Left,
            f if f > 0.88 => HPos::Right,
            _ => HPos::Center,
        };
        chart.draw_series(std::iter::once(Text::new(
            format!("median {median:.1} {}", spec.unit),
            (median, y0 + BOX_HALF + 0.07),
            style(NOTE + 1, &BOX_COLOUR, h, VPos::Bottom),
        )))?;
    }
    Ok(())
}
