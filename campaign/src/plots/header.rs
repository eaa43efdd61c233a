//! The strip above a plot ([`Header`]): its title, its wrapped subtitle and its legend of
//! [`Key`]s, laid out for the picture's width and drawn.

use auv_report::plot::MARGIN;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

use crate::Outcome;

use super::style::{outcome_colour, style, text_size, DrawResult, NOTE_COLOUR, SUBTITLE, TITLE};

/// What a legend entry shows before its text.
pub(super) enum Swatch {
    Fill(RGBColor),
    Dot(RGBColor, bool),
    Dash(RGBColor),
    Bar(RGBColor),
}

pub(super) struct Key {
    pub(super) swatch: Swatch,
    pub(super) text: String,
}

pub(super) fn key(swatch: Swatch, text: impl Into<String>) -> Key {
    Key {
        swatch,
        text: text.into(),
    }
}

/// The legend entries of the outcomes.
pub(super) fn outcome_keys(dots: bool) -> Vec<Key> {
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
pub(super) struct Header {
    pub(super) title: String,
    pub(super) subtitle: String,
    pub(super) keys: Vec<Key>,
}

/// Where a header's parts go for a picture `width` wide.
pub(super) struct HeaderLayout {
    pub(super) subtitle: Vec<String>,
    /// Each key's left end and row.
    pub(super) keys: Vec<(i32, usize)>,
    pub(super) height: u32,
}

pub(super) const TITLE_Y: i32 = 10;
pub(super) const LINE_PX: i32 = 22;
pub(super) const KEY_PX: i32 = 28;
pub(super) const SWATCH_PX: i32 = 22;

impl Header {
    pub(super) fn layout(&self, width: u32) -> HeaderLayout {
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

    pub(super) fn draw<DB: DrawingBackend>(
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
