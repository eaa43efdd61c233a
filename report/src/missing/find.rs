//! Finding what a log lacks: [`RunLog::missing`] (every per-cycle topic's missing cycles, each
//! range with the reason the clues give) and [`RunLog::gaps`] (the cycles without a
//! navigation state).

use super::clues::Clues;
use super::{CycleTopic, MissingRange, TopicGap};
use crate::read::RunLog;

impl RunLog {
    /// For every per-cycle topic that lacks a cycle from 0 to the last cycle any of them was
    /// logged for, its missing cycles with their reasons; topics that lack nothing are left
    /// out, so a complete log gives none.
    pub fn missing(&self) -> Vec<TopicGap> {
        let Some(&last) = self.cycles.keys().next_back() else {
            return Vec::new();
        };
        let clues = Clues::of(self);
        CycleTopic::ALL
            .iter()
            .filter_map(|&topic| {
                let ranges: Vec<MissingRange> = holes(self, topic, last)
                    .into_iter()
                    .flat_map(|(a, b)| clues.explain(topic, a, b, last))
                    .collect();
                (!ranges.is_empty()).then_some(TopicGap { topic, ranges })
            })
            .collect()
    }

    /// Cycle ranges, inclusive, that have no navigation state, from the run's first cycle (0)
    /// to the last cycle that has one.
    pub fn gaps(&self) -> Vec<(u64, u64)> {
        let nav = CycleTopic::Nav;
        let last = self.cycles.iter().rev().find(|(_, c)| nav.in_cycle(c));
        last.map_or_else(Vec::new, |(&last, _)| holes(self, nav, last))
    }
}

/// The inclusive ranges of cycles from 0 to `last` without a sample of `topic`.
pub(super) fn holes(run: &RunLog, topic: CycleTopic, last: u64) -> Vec<(u64, u64)> {
    let mut holes = Vec::new();
    let mut next = 0;
    for (&k, _) in run.cycles.iter().filter(|(_, c)| topic.in_cycle(c)) {
        if k > next {
            holes.push((next, k - 1));
        }
        next = k + 1;
    }
    if next <= last {
        holes.push((next, last));
    }
    holes
}
