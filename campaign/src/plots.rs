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

use std::ops::Range;
use std::path::{Path, PathBuf};

use auv_report::plot::{
    bounds, fonts, COMMAND_COLOUR, FONT, LIMIT_COLOUR, MARGIN, OBSTACLE_COLOUR, RUN_COLOURS,
    TRACK_COLOUR,
};
use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::encounter::EncounterClass;
use crate::stats::{GroupStats, Rate};
use crate::{CampaignReport, Outcome};

/// The vehicle circle the near-miss line of the clearance plot marks, m.
pub const VEHICLE_CIRCLE_M: f64 = auv_vocabulary::paper::VEHICLE_RADIUS_M;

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

/// The plots of a campaign report.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Plot {
    /// Each run's least clearance, a row per label.
    Clearance,
    /// Each run's cross-track RMS outside avoidance, a row per label.
    CrossTrack,
    /// Outcome shares per encounter class, a panel per label.
    Outcomes,
    /// Collision rates per class and label with their Wilson intervals.
    CollisionRate,
}

impl Plot {
    pub const ALL: [Plot; 4] = [
        Plot::Clearance,
        Plot::CrossTrack,
        Plot::Outcomes,
        Plot::CollisionRate,
    ];

    /// The file name: `<name>.png` and `<name>.svg`.
    pub fn name(self) -> &'static str {
        match self {
            Plot::Clearance => "clearance",
            Plot::CrossTrack => "cross_track",
            Plot::Outcomes => "outcomes",
            Plot::CollisionRate => "collision_rate",
        }
    }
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

type DrawResult = Result<(), Box<dyn std::error::Error>>;

/// Picture width, pixels (wider when the classes need it).
const WIDTH: u32 = 1200;
/// Height of one label's row in the distribution plots, pixels.
const ROW_PX: u32 = 72;
/// Height of a bar panel, pixels.
const PANEL_PX: u32 = 300;
/// Width of one class on a class axis, pixels (at least).
const CLASS_PX: u32 = 120;
/// Width of one bar of the collision-rate plot, pixels (at least).
const BAR_PX: u32 = 30;
/// The widest bar, pixels.
const MAX_BAR_PX: u32 = 160;
/// Bars of the collision-rate plot beyond which they keep [`BAR_PX`] and lose their counts.
const MANY_BARS: usize = 24;
/// Label area below a class axis (two lines of names), pixels.
const CLASS_AREA: u32 = 52;
/// Label area below a value axis (numbers and the axis' name), pixels.
const X_AREA: u32 = 50;
/// Label area left of a percent axis, pixels.
const PERCENT_AREA: u32 = 80;
/// Font sizes: title, subtitle and legend, panel caption, tick labels, axis names, notes.
const TITLE: u32 = 24;
const SUBTITLE: u32 = 16;
const CAPTION: u32 = 19;
const TICK: u32 = 15;
const DESC: u32 = 16;
const NOTE: u32 = 13;
/// Rows of the distribution plots: half height of the box and of the jitter, and the room
/// above the top row for the threshold labels, in rows.
const BOX_HALF: f64 = 0.2;
const JITTER_HALF: f64 = 0.3;
const HEADROOM: f64 = 0.55;
/// The widest row name or legend entry, pixels; a longer one loses its middle.
const MAX_NAME_PX: u32 = 480;
/// A class name longer than this is set on two lines.
const ONE_LINE_CHARS: usize = 12;

/// Colours of the outcomes.
const CLEAR_COLOUR: RGBColor = RUN_COLOURS[2];
const NEAR_MISS_COLOUR: RGBColor = OBSTACLE_COLOUR;
const COLLISION_COLOUR: RGBColor = LIMIT_COLOUR;
/// Boxes, whiskers and medians.
const BOX_COLOUR: RGBColor = RGBColor(40, 40, 40);
const NOTE_COLOUR: RGBColor = RGBColor(70, 70, 70);

fn outcome_colour(o: Outcome) -> RGBColor {
    match o {
        Outcome::Clear => CLEAR_COLOUR,
        Outcome::NearMiss => NEAR_MISS_COLOUR,
        Outcome::Collision => COLLISION_COLOUR,
    }
}

/// The colour of the `i`-th label: the report's first run colour and its command colour, then
/// more of the same palette; its red, orange and green are the outcomes' here.
fn label_colour(i: usize) -> RGBColor {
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
fn fit(text: &str, size: u32, max_px: u32) -> String {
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
fn text_size(text: &str, size: u32) -> (u32, u32) {
    (FONT, size)
        .into_font()
        .box_size(text)
        .unwrap_or((text.chars().count() as u32 * size * 3 / 5, size))
}

fn style<'a>(size: u32, colour: &'a RGBColor, h: HPos, v: VPos) -> TextStyle<'a> {
    TextStyle::from((FONT, size).into_font())
        .color(colour)
        .pos(Pos::new(h, v))
}

/// A linear axis with the ticks given: rows, classes or percent steps. (plotters' own
/// `with_key_points` loses the axis' label formatter.)
#[derive(Debug, Clone)]
struct Ticked {
    range: Range<f64>,
    ticks: Vec<f64>,
}

impl Ticked {
    /// From `lo` to `hi` with ticks at `ticks`.
    fn new(lo: f64, hi: f64, ticks: impl IntoIterator<Item = f64>) -> Ticked {
        Ticked {
            range: lo..hi,
            ticks: ticks.into_iter().collect(),
        }
    }

    /// `n` categories (rows or classes) at 0, 1, ..., with half a unit either side.
    fn categories(n: usize, extra: f64) -> Ticked {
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

/// The `p` quantile of `sorted` (linear between ranks); `sorted` is not empty.
fn quantile(sorted: &[f64], p: f64) -> f64 {
    let h = (sorted.len() - 1) as f64 * p;
    let i = h.floor() as usize;
    match sorted.get(i + 1) {
        Some(next) => sorted[i] + (h - i as f64) * (next - sorted[i]),
        None => sorted[i],
    }
}

/// A stable spread in [0, 1) for run `index`, so dots of a row do not sit on each other and a
/// report draws the same every time.
fn jitter(index: usize) -> f64 {
    let h = (index as u64 ^ 0x5bd1_e995).wrapping_mul(0x9e37_79b9_7f4a_7c15);
    (h >> 11) as f64 / (1u64 << 53) as f64
}

/// A class name for an axis: words, on two lines when long.
fn class_lines(name: &str) -> Vec<String> {
    let words = name.replace('_', " ");
    if words.chars().count() <= ONE_LINE_CHARS {
        return vec![words];
    }
    let best = words
        .match_indices(' ')
        .map(|(i, _)| i)
        .min_by_key(|&i| i.max(words.len() - i - 1));
    match best {
        Some(i) => vec![words[..i].to_string(), words[i + 1..].to_string()],
        None => vec![words],
    }
}

/// One run in a distribution row.
struct Dot {
    value: f64,
    outcome: Outcome,
    /// Filled when the encounter was avoidable, hollow when not.
    filled: bool,
    /// Where in the row's height, [0, 1).
    spread: f64,
}

/// A label's runs in a distribution plot.
struct Row {
    label: String,
    dots: Vec<Dot>,
}

/// What the plots draw, gathered once from the report.
struct Data<'a> {
    report: &'a CampaignReport,
    /// Labels in the report's order.
    labels: Vec<&'a str>,
    /// Encounter classes with runs, in the report's order; the axes add "all classes".
    classes: Vec<&'a str>,
}

impl<'a> Data<'a> {
    fn of(report: &'a CampaignReport) -> Data<'a> {
        let mut labels: Vec<&str> = Vec::new();
        let stats = &report.statistics;
        for label in stats
            .by_label
            .iter()
            .map(|g| g.label.as_str())
            .chain(report.results.iter().map(|r| r.label.as_str()))
        {
            if !labels.contains(&label) {
                labels.push(label);
            }
        }
        let present: Vec<&str> = stats
            .by_label_and_class
            .iter()
            .filter_map(|g| g.class.as_deref())
            .collect();
        let mut classes: Vec<&str> = EncounterClass::ALL
            .iter()
            .filter_map(|c| present.iter().copied().find(|p| *p == c.name()))
            .collect();
        for c in present {
            if !classes.contains(&c) {
                classes.push(c);
            }
        }
        Data {
            report,
            labels,
            classes,
        }
    }

    /// Classes, then "all classes".
    fn categories(&self) -> usize {
        self.classes.len() + 1
    }

    fn category_lines(&self, j: usize) -> Vec<String> {
        match self.classes.get(j) {
            Some(c) => class_lines(c),
            None => vec!["all classes".to_string()],
        }
    }

    /// The group of `label` in category `j` (the last: every class).
    fn group(&self, label: &str, j: usize) -> Option<&'a GroupStats> {
        let stats = &self.report.statistics;
        match self.classes.get(j) {
            Some(class) => stats
                .by_label_and_class
                .iter()
                .find(|g| g.label == label && g.class.as_deref() == Some(class)),
            None => stats.by_label.iter().find(|g| g.label == label),
        }
    }

    /// The widest "collisions/runs" text of the collision-rate plot, pixels.
    fn count_px(&self) -> u32 {
        let most = self
            .report
            .statistics
            .by_label
            .iter()
            .map(|g| g.runs)
            .max()
            .unwrap_or(0);
        text_size(&format!("{most}/{most}"), NOTE).0
    }

    /// Whether the collision-rate plot writes the counts above its bars: not when there are
    /// so many bars that the picture would grow too wide for them.
    fn shows_counts(&self) -> bool {
        self.labels.len() * self.categories() <= MANY_BARS
    }

    /// The width of a bar of the collision-rate plot, pixels: wide enough for the counts
    /// above it when it shows them.
    fn bar_px(&self) -> u32 {
        if self.shows_counts() {
            BAR_PX.max(self.count_px() * 3 / 2 + 7)
        } else {
            BAR_PX
        }
    }

    /// A row per label of the finite `value`s of its runs.
    fn rows(
        &self,
        value: impl Fn(&crate::RunResult) -> Option<f64>,
        avoidable_shown: bool,
    ) -> Vec<Row> {
        self.labels
            .iter()
            .map(|label| Row {
                label: label.to_string(),
                dots: self
                    .report
                    .results
                    .iter()
                    .filter(|r| r.label == *label)
                    .filter_map(|r| {
                        value(r).filter(|v| v.is_finite()).map(|v| Dot {
                            value: v,
                            outcome: r.outcome,
                            filled: !avoidable_shown || r.avoidable(),
                            spread: jitter(r.index),
                        })
                    })
                    .collect(),
            })
            .collect()
    }
}

/// What a legend entry shows before its text.
enum Swatch {
    Fill(RGBColor),
    Dot(RGBColor, bool),
    Dash(RGBColor),
    Bar(RGBColor),
}

struct Key {
    swatch: Swatch,
    text: String,
}

fn key(swatch: Swatch, text: impl Into<String>) -> Key {
    Key {
        swatch,
        text: text.into(),
    }
}

/// The legend entries of the outcomes.
fn outcome_keys(dots: bool) -> Vec<Key> {
    Outcome::ALL
        .iter()
        .map(|&o| {
            let c = outcome_colour(o);
            key(
                if dots {
                    Swatch::Dot(c, true)
                } else {
                    Swatch::Fill(c)
                },
                o.name(),
            )
        })
        .collect()
}

/// The strip above a plot: title, subtitle (wrapped) and legend (wrapped).
struct Header {
    title: String,
    subtitle: String,
    keys: Vec<Key>,
}

/// Where a header's parts go for a picture `width` wide.
struct HeaderLayout {
    subtitle: Vec<String>,
    /// Each key's left end and row.
    keys: Vec<(i32, usize)>,
    height: u32,
}

const TITLE_Y: i32 = 10;
const LINE_PX: i32 = 22;
const KEY_PX: i32 = 28;
const SWATCH_PX: i32 = 22;

impl Header {
    fn layout(&self, width: u32) -> HeaderLayout {
        let room = width.saturating_sub(2 * MARGIN) as i32;
        let mut subtitle: Vec<String> = Vec::new();
        for word in self.subtitle.split_whitespace() {
            match subtitle.last_mut() {
                Some(line) if (text_size(&format!("{line} {word}"), SUBTITLE).0 as i32) < room => {
                    line.push(' ');
                    line.push_str(word);
                }
                _ => subtitle.push(word.to_string()),
            }
        }
        let mut keys = Vec::new();
        let (mut x, mut row) = (0, 0);
        for k in &self.keys {
            let w = SWATCH_PX + 8 + text_size(&k.text, SUBTITLE).0 as i32 + 26;
            if x > 0 && x + w > room {
                (x, row) = (0, row + 1);
            }
            keys.push((MARGIN as i32 + x, row));
            x += w;
        }
        let rows = if self.keys.is_empty() { 0 } else { row + 1 };
        let height = TITLE_Y
            + TITLE as i32
            + 10
            + LINE_PX * subtitle.len() as i32
            + KEY_PX * rows as i32
            + 6;
        HeaderLayout {
            subtitle,
            keys,
            height: height as u32,
        }
    }

    fn draw<DB: DrawingBackend>(
        &self,
        layout: &HeaderLayout,
        area: &DrawingArea<DB, Shift>,
    ) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let m = MARGIN as i32;
        area.draw_text(
            &self.title,
            &style(TITLE, &BLACK, HPos::Left, VPos::Top),
            (m, TITLE_Y),
        )?;
        let mut y = TITLE_Y + TITLE as i32 + 10;
        for line in &layout.subtitle {
            area.draw_text(
                line,
                &style(SUBTITLE, &NOTE_COLOUR, HPos::Left, VPos::Top),
                (m, y),
            )?;
            y += LINE_PX;
        }
        for (k, &(x, row)) in self.keys.iter().zip(&layout.keys) {
            let cy = y + KEY_PX * row as i32 + KEY_PX / 2 - 2;
            match k.swatch {
                Swatch::Fill(c) => area.draw(&Rectangle::new(
                    [(x, cy - 8), (x + SWATCH_PX, cy + 8)],
                    c.filled(),
                ))?,
                Swatch::Dot(c, filled) => area.draw(&Circle::new(
                    (x + SWATCH_PX / 2, cy),
                    6,
                    if filled {
                        c.filled()
                    } else {
                        c.stroke_width(2)
                    },
                ))?,
                Swatch::Dash(c) => {
                    for (a, b) in [(0, 8), (13, SWATCH_PX)] {
                        area.draw(&PathElement::new(
                            vec![(x + a, cy), (x + b, cy)],
                            c.stroke_width(3),
                        ))?;
                    }
                }
                Swatch::Bar(c) => area.draw(&PathElement::new(
                    vec![(x + SWATCH_PX / 2, cy - 9), (x + SWATCH_PX / 2, cy + 9)],
                    c.stroke_width(3),
                ))?,
            }
            area.draw_text(
                &k.text,
                &style(SUBTITLE, &BLACK, HPos::Left, VPos::Center),
                (x + SWATCH_PX + 8, cy),
            )?;
        }
        Ok(())
    }
}

/// A vertical line across a distribution plot.
struct Mark {
    value: f64,
    text: String,
    colour: RGBColor,
}

/// A distribution plot: a row per label.
struct Rows {
    rows: Vec<Row>,
    x_desc: &'static str,
    unit: &'static str,
    marks: Vec<Mark>,
    /// The axis starts at 0 (values are never negative).
    from_zero: bool,
    /// Shown when no row has a value.
    empty: &'static str,
}

/// The bars of the outcome shares or of a rate.
enum Body<'a> {
    Rows(Rows),
    Outcomes(&'a Data<'a>),
    Rates(&'a Data<'a>),
}

struct Figure<'a> {
    header: Header,
    body: Body<'a>,
}

impl<'a> Figure<'a> {
    fn of(plot: Plot, data: &'a Data<'a>) -> Figure<'a> {
        let name = &data.report.name;
        match plot {
            Plot::Clearance => {
                let mut keys = outcome_keys(true);
                keys.push(key(
                    Swatch::Dot(NOTE_COLOUR, false),
                    "hollow: encounter not avoidable",
                ));
                keys.push(key(Swatch::Dash(COLLISION_COLOUR), "0 m: collision"));
                keys.push(key(
                    Swatch::Dash(NEAR_MISS_COLOUR),
                    format!("{VEHICLE_CIRCLE_M} m: vehicle circle (near miss)"),
                ));
                Figure {
                    header: Header {
                        title: "Least clearance per run, by variant".into(),
                        subtitle: format!(
                            "Campaign {name}. A dot per run with obstacles (least centre distance \
                             less the sphere's radius, over its obstacles); box: quartiles and \
                             median; whiskers: 1.5 IQR."
                        ),
                        keys,
                    },
                    body: Body::Rows(Rows {
                        rows: data.rows(|r| r.min_clearance_m, true),
                        x_desc: "least clearance (m)",
                        unit: "m",
                        marks: vec![
                            Mark {
                                value: 0.0,
                                text: "collision".into(),
                                colour: COLLISION_COLOUR,
                            },
                            Mark {
                                value: VEHICLE_CIRCLE_M,
                                text: format!("near miss ({VEHICLE_CIRCLE_M} m circle)"),
                                colour: NEAR_MISS_COLOUR,
                            },
                        ],
                        from_zero: false,
                        empty: "no run with obstacles",
                    }),
                }
            }
            Plot::CrossTrack => {
                let mut keys = outcome_keys(true);
                keys.push(key(Swatch::Bar(BOX_COLOUR), "median"));
                Figure {
                    header: Header {
                        title: "Cross-track RMS outside avoidance, by variant".into(),
                        subtitle: format!(
                            "Campaign {name}. A dot per run with cycles outside avoidance, \
                             coloured by the run's outcome; box: quartiles and median; \
                             whiskers: 1.5 IQR."
                        ),
                        keys,
                    },
                    body: Body::Rows(Rows {
                        rows: data.rows(
                            |r| {
                                r.metrics
                                    .as_ref()
                                    .filter(|m| m.cycles_outside > 0)
                                    .map(|m| m.cross_track_rms_outside_m)
                            },
                            false,
                        ),
                        x_desc: "cross-track RMS outside avoidance (m)",
                        unit: "m",
                        marks: Vec::new(),
                        from_zero: true,
                        empty: "no run with cycles outside avoidance",
                    }),
                }
            }
            Plot::Outcomes => Figure {
                header: Header {
                    title: "Outcomes per encounter class, by variant".into(),
                    subtitle: format!(
                        "Campaign {name}. Share of each class's runs: clear, near miss (the \
                         vehicle circle met a sphere), collision (the centre entered one); n \
                         runs above each bar."
                    ),
                    keys: outcome_keys(false),
                },
                body: Body::Outcomes(data),
            },
            Plot::CollisionRate => {
                let counts = if data.shows_counts() {
                    "collisions / runs above each bar"
                } else {
                    "collisions / runs in report.txt"
                };
                let mut keys: Vec<Key> = data
                    .labels
                    .iter()
                    .enumerate()
                    .map(|(i, l)| key(Swatch::Fill(label_colour(i)), fit(l, SUBTITLE, MAX_NAME_PX)))
                    .collect();
                keys.push(key(Swatch::Bar(BOX_COLOUR), "95 % Wilson interval"));
                Figure {
                    header: Header {
                        title: "Collision rate per encounter class, by variant".into(),
                        subtitle: format!(
                            "Campaign {name}. Over all runs, and over the runs whose encounter \
                             was avoidable (the planner's); {counts}."
                        ),
                        keys,
                    },
                    body: Body::Rates(data),
                }
            }
        }
    }

    fn width(&self) -> u32 {
        // What the bar charts' margins and label area leave of the width.
        let margins = 3 * MARGIN + PERCENT_AREA + 4;
        match &self.body {
            Body::Rows(_) => WIDTH,
            Body::Outcomes(d) => WIDTH.max(margins + d.categories() as u32 * CLASS_PX),
            Body::Rates(d) => {
                let slot = CLASS_PX.max(d.labels.len() as u32 * d.bar_px() + 30);
                WIDTH.max(margins + d.categories() as u32 * slot)
            }
        }
    }

    fn body_height(&self) -> u32 {
        match &self.body {
            Body::Rows(r) => {
                let rows = r.rows.len().max(2) as f64 + HEADROOM;
                2 * MARGIN + X_AREA + (rows * f64::from(ROW_PX)) as u32
            }
            Body::Outcomes(d) => d.labels.len().max(1) as u32 * PANEL_PX,
            Body::Rates(_) => 2 * PANEL_PX,
        }
    }

    fn size(&self) -> (u32, u32) {
        let width = self.width();
        (width, self.header.layout(width).height + self.body_height())
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE)?;
        let layout = self.header.layout(root.dim_in_pixel().0);
        let (top, body) = root.split_vertically(layout.height);
        self.header.draw(&layout, &top)?;
        match &self.body {
            Body::Rows(rows) => draw_rows(rows, &body),
            Body::Outcomes(data) => draw_outcomes(data, &body),
            Body::Rates(data) => draw_rates(data, &body),
        }
    }
}

/// `text` in the middle of `area`: what a plot without data shows.
fn message<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, text: &str) -> DrawResult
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

fn draw_rows<DB: DrawingBackend>(spec: &Rows, area: &DrawingArea<DB, Shift>) -> DrawResult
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

/// Writes each category's name below a class axis, `ticks` the axis' pixel at each category
/// (in the backend's coordinates).
fn class_names<DB: DrawingBackend>(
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
fn class_chart<'a, DB: DrawingBackend>(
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

fn percent(v: &f64) -> String {
    format!("{:.0} %", v * 100.0)
}

/// The ticks of a percent axis.
const PERCENT_TICKS: [f64; 5] = [0.0, 0.25, 0.5, 0.75, 1.0];

fn draw_outcomes<DB: DrawingBackend>(data: &Data, area: &DrawingArea<DB, Shift>) -> DrawResult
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
type RateOf = fn(&GroupStats) -> Rate;

fn draw_rates<DB: DrawingBackend>(data: &Data, area: &DrawingArea<DB, Shift>) -> DrawResult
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::result::{Avoidability, ObstacleResult, RunMetrics, RunResult};
    use crate::stats::summarize;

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
