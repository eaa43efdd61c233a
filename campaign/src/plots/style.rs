//! The look every plot shares: sizes and font sizes, the outcomes' and labels' colours, text
//! that fits, a linear axis with given ticks ([`Ticked`]), percent labels, and the message a
//! plot without data shows.

use std::ops::Range;

use auv_report::plot::{
    COMMAND_COLOUR, FONT, LIMIT_COLOUR, MARGIN, OBSTACLE_COLOUR, RUN_COLOURS, TRACK_COLOUR,
};
use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::Outcome;

pub(super) type DrawResult = Result<(), Box<dyn std::error::Error>>;

/// Picture width, pixels (wider when the classes need it).
pub(super) const WIDTH: u32 = 1200;
/// Height of one label's row in the distribution plots, pixels.
pub(super) const ROW_PX: u32 = 72;
/// Height of a bar panel, pixels.
pub(super) const PANEL_PX: u32 = 300;
/// Width of one class on a class axis, pixels (at least).
pub(super) const CLASS_PX: u32 = 120;
/// Width of one bar of the collision-rate plot, pixels (at least).
pub(super) const BAR_PX: u32 = 30;
/// The widest bar, pixels.
pub(super) const MAX_BAR_PX: u32 = 160;
/// Bars of the collision-rate plot beyond which they keep [`BAR_PX`] and lose their counts.
pub(super) const MANY_BARS: usize = 24;
/// Label area below a class axis (two lines of names), pixels.
pub(super) const CLASS_AREA: u32 = 52;
/// Label area below a value axis (numbers and the axis' name), pixels.
pub(super) const X_AREA: u32 = 50;
/// Label area left of a percent axis, pixels.
pub(super) const PERCENT_AREA: u32 = 80;
/// Font sizes: title, subtitle and legend, panel caption, tick labels, axis names, notes.
pub(super) const TITLE: u32 = 24;
pub(super) const SUBTITLE: u32 = 16;
pub(super) const CAPTION: u32 = 19;
pub(super) const TICK: u32 = 15;
pub(super) const DESC: u32 = 16;
pub(super) const NOTE: u32 = 13;
/// Rows of the distribution plots: half height of the box and of the jitter, and the room
/// above the top row for the threshold labels, in rows.
pub(super) const BOX_HALF: f64 = 0.2;
pub(super) const JITTER_HALF: f64 = 0.3;
pub(super) const HEADROOM: f64 = 0.55;
/// The widest row name or legend entry, pixels; a longer one loses its middle.
pub(super) const MAX_NAME_PX: u32 = 480;
/// A class name longer than this is set on two lines.
pub(super) const ONE_LINE_CHARS: usize = 12;

/// Colours of the outcomes.
pub(super) const CLEAR_COLOUR: RGBColor = RUN_COLOURS[2];
pub(super) const NEAR_MISS_COLOUR: RGBColor = OBSTACLE_COLOUR;
pub(super) const COLLISION_COLOUR: RGBColor = LIMIT_COLOUR;
/// Boxes, whiskers and medians.
pub(super) const BOX_COLOUR: RGBColor = RGBColor(40, 40, 40);
pub(super) const NOTE_COLOUR: RGBColor = RGBColor(70, 70, 70);

pub(super) fn outcome_colour(o: Outcome) -> RGBColor {
    match o {
        Outcome::Clear => CLEAR_COLOUR,
        Outcome::NearMiss => NEAR_MISS_COLOUR,
        Outcome::Collision => COLLISION_COLOUR,
    }
}

/// The colour of the `i`-th label: the report's first run colour and its command colour, then
/// more of the same palette; its red, orange and green are the outcomes' here.
pub(super) fn label_colour(i: usize) -> RGBColor {
    const COLOURS: [RGBColor; 8] = [
        RUN_COLOURS[0],
        COMMAND_COLOUR,
        RGBColor(140, 86, 75),
        RGBColor(227, 119, 194),
        RGBColor(23, 190, 207),
        RGBColor(188, 189, 34),
        RGBColor(127, 127, 127),
        RGBColor(31, 60, 110),
    ];
    COLOURS[i % COLOURS.len()]
}

/// `text`, its middle cut out ("...") until it is at most `max_px` wide at `size`.
pub(super) fn fit(text: &str, size: u32, max_px: u32) -> String {
    if text_size(text, size).0 <= max_px {
        return text.to_string();
    }
    let chars: Vec<char> = text.chars().collect();
    let mut keep = chars.len();
    while keep > 2 {
        keep -= 1;
        let head: String = chars[..keep.div_ceil(2)].iter().collect();
        let tail: String = chars[chars.len() - keep / 2..].iter().collect();
        let cut = format!("{head}...{tail}");
        if text_size(&cut, size).0 <= max_px {
            return cut;
        }
    }
    "...".to_string()
}

/// The width and height of `text` at `size`, pixels (a guess from the size if the font fails).
pub(super) fn text_size(text: &str, size: u32) -> (u32, u32) {
    (FONT, size)
        .into_font()
        .box_size(text)
        .unwrap_or((text.chars().count() as u32 * size * 3 / 5, size))
}

pub(super) fn style<'a>(size: u32, colour: &'a RGBColor, h: HPos, v: VPos) -> TextStyle<'a> {
    TextStyle::from((FONT, size).into_font())
        .color(colour)
        .pos(Pos::new(h, v))
}

/// A linear axis with the ticks given: rows, classes or percent steps. (plotters' own
/// `with_key_points` loses the axis' label formatter.)
#[derive(Debug, Clone)]
pub(super) struct Ticked {
    pub(super) range: Range<f64>,
    pub(super) ticks: Vec<f64>,
}

impl Ticked {
    /// From `lo` to `hi` with ticks at `ticks`.
    pub(super) fn new(lo: f64, hi: f64, ticks: impl IntoIterator<Item = f64>) -> Ticked {
        Ticked {
            range: lo..hi,
            ticks: ticks.into_iter().collect(),
        }
    }

    /// `n` categories (rows or classes) at 0, 1, ..., with half a unit either side.
    pub(super) fn categories(n: usize, extra: f64) -> Ticked {
        Ticked::new(-0.5, n as f64 - 0.5 + extra, (0..n).map(|i| i as f64))
    }
}

impl Ranged for Ticked {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        RangedCoordf64::from(self.range.clone()).map(value, limit)
    }

    fn key_points<H: KeyPointHint>(&self, _hint: H) -> Vec<f64> {
        self.ticks.clone()
    }

    fn range(&self) -> Range<f64> {
        self.range.clone()
    }
}

pub(super) fn percent(v: &f64) -> String {
    format!("{:.0} %", v * 100.0)
}

/// The ticks of a percent axis.
pub(super) const PERCENT_TICKS: [f64; 5] = [0.0, 0.25, 0.5, 0.75, 1.0];

/// `text` in the middle of `area`: what a plot without data shows.
pub(super) fn message<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, text: &str) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let (w, h) = area.dim_in_pixel();
    area.draw(&Rectangle::new(
        [
            (MARGIN as i32, 0),
            ((w - MARGIN) as i32, (h - MARGIN) as i32),
        ],
        TRACK_COLOUR.stroke_width(1),
    ))?;
    area.draw_text(
        text,
        &style(CAPTION, &NOTE_COLOUR, HPos::Center, VPos::Center),
        (w as i32 / 2, h as i32 / 2),
    )?;
    Ok(())
}
