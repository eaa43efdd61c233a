//! The bar plots by encounter class: the outcome shares of each label and the collision rates
//! with their Wilson intervals, on a shared class axis.

use auv_report::plot::{FONT, MARGIN, TRACK_COLOUR};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

use crate::stats::{GroupStats, Rate};

use super::data::Data;
use super::style::{
    fit, label_colour, message, percent, style, text_size, DrawResult, Ticked, BOX_COLOUR, CAPTION,
    CLASS_AREA, CLEAR_COLOUR, COLLISION_COLOUR, DESC, MAX_BAR_PX, NEAR_MISS_COLOUR, NOTE,
    NOTE_COLOUR, PERCENT_AREA, PERCENT_TICKS, TICK,
};

/// Writes each category's name below a class axis, `ticks` the axis' pixel at each category
/// (in the backend's coordinates).
pub(super) fn class_names<DB: DrawingBackend>(
    data: &Data,
    area: &DrawingArea<DB, Shift>,
    ticks: &[(i32, i32)],
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let (bx, by) = area.get_base_pixel();
    for (j, &(x, y)) in ticks.iter().enumerate() {
        for (k, line) in data.category_lines(j).iter().enumerate() {
            area.draw_text(
                line,
                &style(TICK, &BLACK, HPos::Center, VPos::Top),
                (x - bx, y - by + 8 + k as i32 * (TICK as i32 + 3)),
            )?;
        }
    }
    Ok(())
}

/// A chart of shares by encounter class on `panel`: `cats` class slots across (the last, the
/// whole variant, set apart by a dashed line), 0 to `top` up in percent, with its mesh drawn.
pub(super) fn class_chart<'a, DB: DrawingBackend>(
    panel: &'a DrawingArea<DB, Shift>,
    caption: &str,
    cats: usize,
    top: f64,
    y_desc: &str,
) -> Result<ChartContext<'a, DB, Cartesian2d<Ticked, Ticked>>, Box<dyn std::error::Error>>
where
    DB::ErrorType: 'static,
{
    let mut chart = ChartBuilder::on(panel)
        .caption(caption, (FONT, CAPTION))
        .margin(MARGIN)
        .margin_right(2 * MARGIN)
        .x_label_area_size(CLASS_AREA)
        .y_label_area_size(PERCENT_AREA)
        .build_cartesian_2d(
            Ticked::categories(cats, 0.0),
            Ticked::new(0.0, top, PERCENT_TICKS),
        )?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_label_formatter(&|_| String::new())
        .y_label_formatter(&percent)
        .y_desc(y_desc)
        .label_style((FONT, TICK))
        .axis_desc_style((FONT, DESC))
        .bold_line_style(BLACK.mix(0.12))
        .draw()?;
    if cats > 1 {
        chart.draw_series(DashedLineSeries::new(
            vec![(cats as f64 - 1.5, 0.0), (cats as f64 - 1.5, top)],
            6,
            6,
            TRACK_COLOUR.stroke_width(1),
        ))?;
    }
    Ok(chart)
}

pub(super) fn draw_outcomes<DB: DrawingBackend>(
    data: &Data,
    area: &DrawingArea<DB, Shift>,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    if data.labels.is_empty() {
        return message(area, "no runs");
    }
    let panels = area.split_evenly((data.labels.len(), 1));
    let cats = data.categories();
    let top = 1.14;
    for (panel, label) in panels.iter().zip(&data.labels) {
        let runs = data.group(label, cats - 1).map_or(0, |g| g.runs);
        let caption = fit(
            &format!("{label} ({runs} run{})", if runs == 1 { "" } else { "s" }),
            CAPTION,
            panel.dim_in_pixel().0.saturating_sub(4 * MARGIN),
        );
        let mut chart = class_chart(panel, &caption, cats, top, "share of runs")?;
        let (plot_w, plot_h) = chart.plotting_area().dim_in_pixel();
        let slot_px = f64::from(plot_w) / cats as f64;
        // Bars of 60 % of their class, at most MAX_BAR_PX wide.
        let half = 0.3f64.min(0.5 * f64::from(MAX_BAR_PX) / slot_px);
        let bar_px = 2.0 * half * slot_px;
        for j in 0..cats {
            let x = j as f64;
            let Some(g) = data.group(label, j).filter(|g| g.runs > 0) else {
                chart.draw_series(std::iter::once(Text::new(
                    "n=0",
                    (x, 0.01),
                    style(NOTE, &NOTE_COLOUR, HPos::Center, VPos::Bottom),
                )))?;
                continue;
            };
            let mut base = 0.0;
            for (share, c) in [
                (g.clear.rate, CLEAR_COLOUR),
                (g.near_miss.rate, NEAR_MISS_COLOUR),
                (g.collision.rate, COLLISION_COLOUR),
            ] {
                if share <= 0.0 {
                    continue;
                }
                let corners = [(x - half, base), (x + half, base + share)];
                chart.draw_series([
                    Rectangle::new(corners, c.filled()),
                    Rectangle::new(corners, WHITE.stroke_width(1)),
                ])?;
                let px = share / top * f64::from(plot_h);
                let text = format!("{:.0}%", 100.0 * share);
                let (tw, th) = text_size(&text, NOTE);
                if px >= f64::from(th + 4) && bar_px >= f64::from(tw + 4) {
                    chart.draw_series(std::iter::once(Text::new(
                        text,
                        (x, base + share / 2.0),
                        style(NOTE, &WHITE, HPos::Center, VPos::Center),
                    )))?;
                }
                base += share;
            }
            chart.draw_series(std::iter::once(Text::new(
                format!("n={}", g.runs),
                (x, 1.01),
                style(NOTE, &BLACK, HPos::Center, VPos::Bottom),
            )))?;
        }
        let ticks: Vec<(i32, i32)> = (0..cats)
            .map(|j| chart.backend_coord(&(j as f64, 0.0)))
            .collect();
        class_names(data, panel, &ticks)?;
    }
    Ok(())
}

/// Which rate of a group a panel shows.
pub(super) type RateOf = fn(&GroupStats) -> Rate;

pub(super) fn draw_rates<DB: DrawingBackend>(
    data: &Data,
    area: &DrawingArea<DB, Shift>,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    if data.labels.is_empty() {
        return message(area, "no runs");
    }
    let panels = area.split_evenly((2, 1));
    let cats = data.categories();
    let labels = data.labels.len();
    let top = 1.12;
    let panel_specs: [(&str, RateOf); 2] = [
        ("Collision rate, all runs", |g| g.collision),
        (
            "Collision rate in avoidable encounters (the planner's)",
            |g| g.collision_avoidable,
        ),
    ];
    for (panel, (caption, rate_of)) in panels.iter().zip(panel_specs) {
        let mut chart = class_chart(panel, caption, cats, top, "runs that collided")?;
        let plot_w = chart.plotting_area().dim_in_pixel().0;
        let slot_px = f64::from(plot_w) / cats as f64;
        // Each label's share of a class, its bar 80 % of that, at most MAX_BAR_PX wide.
        let width = 0.84 / labels as f64;
        let half = (0.4 * width).min(0.5 * f64::from(MAX_BAR_PX) / slot_px);
        let fits = data.shows_counts();
        for j in 0..cats {
            for (i, label) in data.labels.iter().enumerate() {
                let x = j as f64 - 0.42 + (i as f64 + 0.5) * width;
                let rate = data.group(label, j).map(rate_of);
                let c = label_colour(i);
                let count = rate.map_or("0/0".to_string(), |r| format!("{}/{}", r.count, r.of));
                let Some(r) = rate.filter(|r| r.of > 0) else {
                    if fits {
                        chart.draw_series(std::iter::once(Text::new(
                            count,
                            (x, 0.01),
                            style(NOTE, &NOTE_COLOUR, HPos::Center, VPos::Bottom),
                        )))?;
                    }
                    continue;
                };
                chart.draw_series([
                    Rectangle::new([(x - half, 0.0), (x + half, r.rate)], c.filled()),
                    // A rate of 0 still shows as a line of the label's colour.
                    Rectangle::new([(x - half, 0.0), (x + half, r.rate)], c.stroke_width(2)),
                ])?;
                let cap = 0.5 * half;
                chart.draw_series([
                    PathElement::new(vec![(x, r.low), (x, r.high)], BOX_COLOUR.stroke_width(2)),
                    PathElement::new(
                        vec![(x - cap, r.low), (x + cap, r.low)],
                        BOX_COLOUR.stroke_width(2),
                    ),
                    PathElement::new(
                        vec![(x - cap, r.high), (x + cap, r.high)],
                        BOX_COLOUR.stroke_width(2),
                    ),
                ])?;
                if fits {
                    chart.draw_series(std::iter::once(Text::new(
                        count,
                        (x, r.high + 0.01),
                        style(NOTE, &BLACK, HPos::Center, VPos::Bottom),
                    )))?;
                }
            }
        }
        let ticks: Vec<(i32, i32)> = (0..cats)
            .map(|j| chart.backend_coord(&(j as f64, 0.0)))
            .collect();
        class_names(data, panel, &ticks)?;
    }
    Ok(())
}
