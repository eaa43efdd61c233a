//! What every figure shares: the [`Figure`]s and their sizes, the runs drawn ([`Trace`]), the
//! font's name, colours, margins and label areas, and the thinning and bounds of series.

use crate::series::Analysis;
use plotters::coord::Shift;
use plotters::prelude::*;

/// Points a line is drawn with at most; a longer series is thinned to this many.
pub const DRAW_POINTS: usize = 4000;

/// The font every text of a plot is set in (embedded, so no system font is needed).
pub const FONT: &str = "sans-serif";

/// Points of a circle drawn as a polygon.
pub(super) const CIRCLE_POINTS: usize = 72;

/// Colours of the runs, in order: the run reported, then the runs compared with it.
pub const RUN_COLOURS: [RGBColor; 3] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
];
/// Obstacles.
pub const OBSTACLE_COLOUR: RGBColor = RGBColor(255, 127, 14);
/// The track and waypoints.
pub const TRACK_COLOUR: RGBColor = RGBColor(90, 90, 90);
/// Commands.
pub const COMMAND_COLOUR: RGBColor = RGBColor(148, 103, 189);
/// Limits, deadlines and thresholds.
pub const LIMIT_COLOUR: RGBColor = RGBColor(200, 0, 0);

/// One run to draw: its analysis and the name its lines carry.
pub struct Trace<'a> {
    pub label: String,
    pub analysis: &'a Analysis,
}

/// The plots of a report.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Figure {
    /// x-y path seen from above, north up, with track, waypoints and obstacles.
    Top,
    /// Depth against along-track distance.
    Side,
    /// A fixed oblique view of path, track and obstacle spheres.
    Perspective,
    /// Fin angles and commands with their limits over time.
    Fins,
    /// Cross-track error and clearance over time.
    Errors,
    /// The planner's alpha, beta and gamma over time.
    Forces,
    /// The end-to-end latency histogram with the deadline.
    Latency,
}

impl Figure {
    pub const ALL: [Figure; 7] = [
        Figure::Top,
        Figure::Side,
        Figure::Perspective,
        Figure::Fins,
        Figure::Errors,
        Figure::Forces,
        Figure::Latency,
    ];

    /// The file name part: `<stem>.<name>.png`.
    pub fn name(self) -> &'static str {
        match self {
            Figure::Top => "top",
            Figure::Side => "side",
            Figure::Perspective => "perspective",
            Figure::Fins => "fins",
            Figure::Errors => "errors",
            Figure::Forces => "forces",
            Figure::Latency => "latency",
        }
    }

    /// Picture size, pixels.
    pub(super) fn size(self) -> (u32, u32) {
        match self {
            Figure::Top => (900, 900),
            Figure::Side => (1200, 600),
            Figure::Perspective => (1000, 900),
            Figure::Fins | Figure::Errors | Figure::Forces => (1200, 800),
            Figure::Latency => (1000, 600),
        }
    }
}

pub(super) type DrawResult = Result<(), Box<dyn std::error::Error>>;

/// Every n-th of `items` so that at most `max` remain, and the last.
pub fn stride<T: Copy>(items: &[T], max: usize) -> Vec<T> {
    let step = items.len().div_ceil(max.max(1)).max(1);
    let mut out: Vec<T> = items.iter().step_by(step).copied().collect();
    if let Some(last) = items.last() {
        if !(items.len() - 1).is_multiple_of(step) {
            out.push(*last);
        }
    }
    out
}

/// The smallest and largest finite value, padded by `pad` of the span (by 1 when flat).
pub fn bounds(values: impl Iterator<Item = f64>, pad: f64) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let span = hi - lo;
    if span <= 0.0 {
        (lo - 1.0, hi + 1.0)
    } else {
        (lo - pad * span, hi + pad * span)
    }
}

pub(super) fn colour(i: usize) -> RGBColor {
    RUN_COLOURS[i % RUN_COLOURS.len()]
}

pub(super) fn legend_line(c: RGBColor) -> impl Fn((i32, i32)) -> PathElement<(i32, i32)> {
    move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
}

/// Draws the legend of `chart`'s labelled series, as every figure sets it.
pub(super) fn draw_legend<'a, DB, CT>(chart: &mut ChartContext<'a, DB, CT>) -> DrawResult
where
    DB: DrawingBackend + 'a,
    DB::ErrorType: 'static,
    CT: plotters::coord::CoordTranslate,
{
    chart
        .configure_series_labels()
        .label_font((FONT, 14))
        .border_style(BLACK)
        .background_style(WHITE.mix(0.85))
        .draw()?;
    Ok(())
}

/// Label areas and margins of a 2D chart, pixels: what the plot area leaves of the picture.
pub const MARGIN: u32 = 15;
pub(super) const X_LABELS: u32 = 45;
pub(super) const Y_LABELS: u32 = 70;
pub(super) const CAPTION: u32 = 40;

pub(super) fn plot_pixels(size: (u32, u32)) -> (f64, f64) {
    (
        f64::from(size.0 - 2 * MARGIN - Y_LABELS),
        f64::from(size.1 - 2 * MARGIN - X_LABELS - CAPTION),
    )
}

/// A 2D chart of a figure, in plain numbers both ways.
pub(super) type Chart2d<'a, DB> = ChartContext<
    'a,
    DB,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// A 2D chart on `area` with `caption`, ranges `x` and `y`, and the shared margins.
pub(super) fn chart_2d<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    caption: &str,
    x: (f64, f64),
    y: (f64, f64),
) -> Result<Chart2d<'a, DB>, Box<dyn std::error::Error>>
where
    DB::ErrorType: 'static,
{
    Ok(ChartBuilder::on(area)
        .caption(caption, (FONT, 22))
        .margin(MARGIN)
        .x_label_area_size(X_LABELS)
        .y_label_area_size(Y_LABELS)
        .build_cartesian_2d(x.0..x.1, y.0..y.1)?)
}
