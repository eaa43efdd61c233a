//! What the plots draw, gathered once from the report ([`Data`]): the labels and encounter
//! classes in the report's order, each group's statistics, and the rows of runs of the
//! distribution plots.

use crate::encounter::EncounterClass;
use crate::stats::GroupStats;
use crate::{CampaignReport, Outcome};

use super::style::{text_size, BAR_PX, MANY_BARS, NOTE, ONE_LINE_CHARS};

/// A stable spread in [0, 1) for run `index`, so dots of a row do not sit on each other and a
/// report draws the same every time.
pub(super) fn jitter(index: usize) -> f64 {
    let h = (index as u64 ^ 0x5bd1_e995).wrapping_mul(0x9e37_79b9_7f4a_7c15);
    (h >> 11) as f64 / (1u64 << 53) as f64
}

/// A class name for an axis: words, on two lines when long.
pub(super) fn class_lines(name: &str) -> Vec<String> {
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
pub(super) struct Dot {
    pub(super) value: f64,
    pub(super) outcome: Outcome,
    /// Filled when the encounter was avoidable, hollow when not.
    pub(super) filled: bool,
    /// Where in the row's height, [0, 1).
    pub(super) spread: f64,
}

/// A label's runs in a distribution plot.
pub(super) struct Row {
    pub(super) label: String,
    pub(super) dots: Vec<Dot>,
}

/// What the plots draw, gathered once from the report.
pub(super) struct Data<'a> {
    pub(super) report: &'a CampaignReport,
    /// Labels in the report's order.
    pub(super) labels: Vec<&'a str>,
    /// Encounter classes with runs, in the report's order; the axes add "all classes".
    pub(super) classes: Vec<&'a str>,
}

impl<'a> Data<'a> {
    pub(super) fn of(report: &'a CampaignReport) -> Data<'a> {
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
    pub(super) fn categories(&self) -> usize {
        self.classes.len() + 1
    }

    pub(super) fn category_lines(&self, j: usize) -> Vec<String> {
        match self.classes.get(j) {
            Some(c) => class_lines(c),
            None => vec!["all classes".to_string()],
        }
    }

    /// The group of `label` in category `j` (the last: every class).
    pub(super) fn group(&self, label: &str, j: usize) -> Option<&'a GroupStats> {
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
    pub(super) fn count_px(&self) -> u32 {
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
    pub(super) fn shows_counts(&self) -> bool {
        self.labels.len() * self.categories() <= MANY_BARS
    }

    /// The width of a bar of the collision-rate plot, pixels: wide enough for the counts
    /// above it when it shows them.
    pub(super) fn bar_px(&self) -> u32 {
        if self.shows_counts() {
            BAR_PX.max(self.count_px() * 3 / 2 + 7)
        } else {
            BAR_PX
        }
    }

    /// A row per label of the finite `value`s of its runs.
    pub(super) fn rows(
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
