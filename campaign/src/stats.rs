//! A campaign's numbers: [`summarize`] groups [`RunResult`]s by variant (and by variant and
//! encounter class) into [`GroupStats`], each rate with its 95 % Wilson score interval
//! ([`Rate`]). Pure.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

use crate::result::{Outcome, RunResult, FULL_CIRCLE_DEG};

/// z of the two-sided 95 % interval.
const Z95: f64 = 1.959_963_984_540_054;

/// `count` of `of`, with its 95 % Wilson score interval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Rate {
    pub count: usize,
    pub of: usize,
    /// count / of (0 when of is 0).
    pub rate: f64,
    /// The interval's ends.
    pub low: f64,
    pub high: f64,
}

impl Rate {
    /// `count` of `of`.
    pub fn new(count: usize, of: usize) -> Rate {
        let (low, high) = wilson(count, of);
        Rate {
            count,
            of,
            rate: if of == 0 {
                0.0
            } else {
                count as f64 / of as f64
            },
            low,
            high,
        }
    }
}

impl std::fmt::Display for Rate {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{}/{} {:.1}% [{:.1}, {:.1}]",
            self.count,
            self.of,
            100.0 * self.rate,
            100.0 * self.low,
            100.0 * self.high
        )
    }
}

/// The 95 % Wilson score interval of `k` successes in `n` trials: `(0, 1)` for `n = 0`.
pub fn wilson(k: usize, n: usize) -> (f64, f64) {
    if n == 0 {
        return (0.0, 1.0);
    }
    let n_f = n as f64;
    let p = k as f64 / n_f;
    let z2 = Z95 * Z95;
    let denominator = 1.0 + z2 / n_f;
    let centre = (p + z2 / (2.0 * n_f)) / denominator;
    let half = Z95 * (p * (1.0 - p) / n_f + z2 / (4.0 * n_f * n_f)).sqrt() / denominator;
    ((centre - half).max(0.0), (centre + half).min(1.0))
}

/// The median of `values` (NaN dropped); `None` when empty.
pub fn median(values: impl IntoIterator<Item = f64>) -> Option<f64> {
    let mut v: Vec<f64> = values.into_iter().filter(|x| !x.is_nan()).collect();
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    Some(if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    })
}

/// The numbers of one group of runs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GroupStats {
    /// Variant (and grid point).
    pub label: String,
    /// Encounter class; `None`: every class.
    pub class: Option<String>,
    pub runs: usize,
    /// Each outcome's rate over the runs: clear, near miss, collision.
    pub clear: Rate,
    pub near_miss: Rate,
    pub collision: Rate,
    /// Runs whose encounter was avoidable (a manoeuvre within the vehicle's limits keeps the
    /// centre out; with a forward-looking sonar, every obstacle seen before the onset).
    pub avoidable: usize,
    /// Collisions among them: the planner's.
    pub collision_avoidable: Rate,
    /// Runs whose encounter allowed keeping the vehicle circle clear, and near misses or
    /// collisions among them.
    pub near_miss_avoidable: Rate,
    /// Runs that ended within the acceptance radius of the last waypoint.
    pub goal_reached: Rate,
    /// Runs whose heading swung a full circle or more.
    pub circled: Rate,
    /// Runs that failed in any way.
    pub failed: Rate,
    /// Medians over the runs, m, s or deg (`None` when no run had the figure).
    pub median_min_clearance_m: Option<f64>,
    pub median_cross_track_outside_m: Option<f64>,
    pub median_cross_track_inside_m: Option<f64>,
    pub median_course_swing_deg: Option<f64>,
    pub median_path_length_m: Option<f64>,
    pub median_time_s: Option<f64>,
    pub median_fin_saturated_s: Option<f64>,
    pub median_track_regained_s: Option<f64>,
}

/// The statistics of `runs` (all of one group).
pub fn group(label: &str, class: Option<&str>, runs: &[&RunResult]) -> GroupStats {
    let n = runs.len();
    let count = |f: &dyn Fn(&RunResult) -> bool| runs.iter().filter(|r| f(r)).count();
    let avoidable: Vec<&&RunResult> = runs.iter().filter(|r| r.avoidable()).collect();
    let near_avoidable: Vec<&&RunResult> = runs
        .iter()
        .filter(|r| {
            r.avoidability
                .is_none_or(|a| a.near_miss_avoidable && a.seen_before_onset.unwrap_or(true))
        })
        .collect();
    let metric = |f: &dyn Fn(&RunResult) -> Option<f64>| median(runs.iter().filter_map(|r| f(r)));
    GroupStats {
        label: label.to_string(),
        class: class.map(str::to_string),
        runs: n,
        clear: Rate::new(count(&|r| r.outcome == Outcome::Clear), n),
        near_miss: Rate::new(count(&|r| r.outcome == Outcome::NearMiss), n),
        collision: Rate::new(count(&|r| r.outcome == Outcome::Collision), n),
        avoidable: avoidable.len(),
        collision_avoidable: Rate::new(
            avoidable
                .iter()
                .filter(|r| r.outcome == Outcome::Collision)
                .count(),
            avoidable.len(),
        ),
        near_miss_avoidable: Rate::new(
            near_avoidable
                .iter()
                .filter(|r| r.outcome != Outcome::Clear)
                .count(),
            near_avoidable.len(),
        ),
        goal_reached: Rate::new(
            count(&|r| r.metrics.as_ref().is_some_and(|m| m.goal_reached)),
            n,
        ),
        circled: Rate::new(
            count(&|r| {
                r.metrics
                    .as_ref()
                    .is_some_and(|m| m.course_swing_deg >= FULL_CIRCLE_DEG)
            }),
            n,
        ),
        failed: Rate::new(count(&|r| r.failed()), n),
        median_min_clearance_m: metric(&|r| r.min_clearance_m),
        median_cross_track_outside_m: metric(&|r| {
            r.metrics
                .as_ref()
                .filter(|m| m.cycles_outside > 0)
                .map(|m| m.cross_track_rms_outside_m)
        }),
        median_cross_track_inside_m: metric(&|r| {
            r.metrics.as_ref().map(|m| m.cross_track_rms_inside_m)
        }),
        median_course_swing_deg: metric(&|r| r.metrics.as_ref().map(|m| m.course_swing_deg)),
        median_path_length_m: metric(&|r| r.metrics.as_ref().map(|m| m.path_length_m)),
        median_time_s: metric(&|r| r.metrics.as_ref().map(|m| m.time_s)),
        median_fin_saturated_s: metric(&|r| {
            r.metrics
                .as_ref()
                .map(|m| m.rudder_saturated_s + m.stern_saturated_s)
        }),
        median_track_regained_s: metric(&|r| r.metrics.as_ref().and_then(|m| m.track_regained_s)),
    }
}

/// A campaign's statistics: per label (variant and grid point), and per label and class.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Statistics {
    pub by_label: Vec<GroupStats>,
    pub by_label_and_class: Vec<GroupStats>,
}

/// Groups `results` by label (in first-seen order) and by label and class.
pub fn summarize(results: &[RunResult]) -> Statistics {
    let mut labels: Vec<&str> = Vec::new();
    for r in results {
        if !labels.contains(&r.label.as_str()) {
            labels.push(&r.label);
        }
    }
    let mut by_label = Vec::new();
    let mut by_label_and_class = Vec::new();
    for label in labels {
        let runs: Vec<&RunResult> = results.iter().filter(|r| r.label == label).collect();
        by_label.push(group(label, None, &runs));
        let mut classes: BTreeMap<usize, (&str, Vec<&RunResult>)> = BTreeMap::new();
        for r in &runs {
            if let Some(class) = r.class.as_deref() {
                let order = crate::encounter::EncounterClass::ALL
                    .iter()
                    .position(|c| c.name() == class)
                    .unwrap_or(usize::MAX);
                classes
                    .entry(order)
                    .or_insert((class, Vec::new()))
                    .1
                    .push(r);
            }
        }
        for (_, (class, runs)) in classes {
            by_label_and_class.push(group(label, Some(class), &runs));
        }
    }
    Statistics {
        by_label,
        by_label_and_class,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The Wilson interval against values computed by hand from its formula, and its limits.
    #[test]
    fn wilson_interval() {
        for (k, n, low, high) in [
            (0, 10, 0.0, 0.277_532),
            (10, 10, 0.722_468, 1.0),
            (5, 10, 0.236_593, 0.763_407),
            (1, 100, 0.001_767, 0.054_489),
            (0, 500, 0.0, 0.007_625),
        ] {
            let (l, h) = wilson(k, n);
            assert!(
                (l - low).abs() < 1e-5 && (h - high).abs() < 1e-5,
                "{k}/{n}: {l} {h}"
            );
        }
        assert_eq!(wilson(0, 0), (0.0, 1.0));
    }

    #[test]
    fn medians() {
        assert_eq!(median([3.0, 1.0, 2.0]), Some(2.0));
        assert_eq!(median([4.0, 1.0, 2.0, 3.0]), Some(2.5));
        assert_eq!(median([f64::NAN, 1.0]), Some(1.0));
        assert_eq!(median(std::iter::empty()), None);
    }
}
