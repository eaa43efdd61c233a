//! The plots of a campaign report ([`Plot`]) and what each shows ([`Figure`]): its header, its
//! body (distribution rows, outcome shares or collision rates), its size, and its drawing.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::bars::{draw_outcomes, draw_rates};
use super::data::Data;
use super::header::{key, outcome_keys, Header, Key, Swatch};
use super::rows::{draw_rows, Mark, Rows};
use super::style::{
    fit, label_colour, DrawResult, BOX_COLOUR, CLASS_PX, COLLISION_COLOUR, HEADROOM, MAX_NAME_PX,
    NEAR_MISS_COLOUR, NOTE_COLOUR, PANEL_PX, PERCENT_AREA, ROW_PX, SUBTITLE, WIDTH, X_AREA,
};
use auv_report::plot::MARGIN;

/// The vehicle circle the near-miss line of the clearance plot marks, m.
pub const VEHICLE_CIRCLE_M: f64 = auv_vocabulary::paper::VEHICLE_RADIUS_M;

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

/// The bars of the outcome shares or of a rate.
pub(super) enum Body<'a> {
    Rows(Rows),
    Outcomes(&'a Data<'a>),
    Rates(&'a Data<'a>),
}

pub(super) struct Figure<'a> {
    pub(super) header: Header,
    pub(super) body: Body<'a>,
}

impl<'a> Figure<'a> {
    pub(super) fn of(plot: Plot, data: &'a Data<'a>) -> Figure<'a> {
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

    pub(super) fn width(&self) -> u32 {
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

    pub(super) fn body_height(&self) -> u32 {
        match &self.body {
            Body::Rows(r) => {
                let rows = r.rows.len().max(2) as f64 + HEADROOM;
                2 * MARGIN + X_AREA + (rows * f64::from(ROW_PX)) as u32
            }
            Body::Outcomes(d) => d.labels.len().max(1) as u32 * PANEL_PX,
            Body::Rates(_) => 2 * PANEL_PX,
        }
    }

    pub(super) fn size(&self) -> (u32, u32) {
        let width = self.width();
        (width, self.header.layout(width).height + self.body_height())
    }

    pub(super) fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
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
