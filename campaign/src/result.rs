//! What one run of a campaign gave: [`RunResult`], built from the run's own summary
//! ([`auv_analysis::Summary`], the numbers `auv run` printed), its exit code and the
//! encounter's [`Avoidability`]. Pure: the runner reads the files, this only combines.

use serde::{Deserialize, Serialize};

use auv_analysis::Summary;

use crate::plan::RunSpec;

/// The run's outcome toward the obstacles.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    /// The vehicle's 20 m circle stayed outside every sphere.
    Clear,
    /// The circle met a sphere, the centre stayed out.
    NearMiss,
    /// The vehicle's centre entered a sphere.
    Collision,
}

impl Outcome {
    /// Every outcome, in the report's order.
    pub const ALL: [Outcome; 3] = [Outcome::Clear, Outcome::NearMiss, Outcome::Collision];

    /// Its name in reports.
    pub fn name(self) -> &'static str {
        match self {
            Outcome::Clear => "clear",
            Outcome::NearMiss => "near miss",
            Outcome::Collision => "collision",
        }
    }
}

/// Whether the encounter could have been flown clear at all, from the kinematic search.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Avoidability {
    /// When the first obstacle came within the avoidance onset of the unmanoeuvring
    /// vehicle, s (`None`: never).
    pub onset_time_s: Option<f64>,
    /// The least clearance if the vehicle never manoeuvred, m (`None`: no obstacle).
    pub nominal_clearance_m: Option<f64>,
    /// The least clearance of the best manoeuvre found, m (`None`: no obstacle).
    pub best_clearance_m: Option<f64>,
    /// Some manoeuvre keeps the centre out of every sphere.
    pub collision_avoidable: bool,
    /// Some manoeuvre keeps the vehicle circle out of every sphere.
    pub near_miss_avoidable: bool,
    /// With a forward-looking sonar: every obstacle that comes within the onset is in its
    /// field of view (and range) at some time before the onset. `None`: the ideal sensor.
    pub seen_before_onset: Option<bool>,
}

/// One obstacle's closest approach in a run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ObstacleResult {
    /// The obstacle's id.
    pub id: u32,
    /// Least centre distance less the sphere's radius, m.
    pub clearance_m: f64,
    /// Least centre distance, m.
    pub cpa_distance_m: f64,
    /// When, s.
    pub cpa_time_s: f64,
}

/// The figures of a run's summary the report uses.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunMetrics {
    /// The vehicle ended within the acceptance radius of the last waypoint.
    pub goal_reached: bool,
    /// Its distance from the last waypoint at the end, m.
    pub final_distance_to_goal_m: f64,
    /// Cross-track RMS while the planner considered an obstacle, m.
    pub cross_track_rms_inside_m: f64,
    /// Cross-track RMS while it did not, m.
    pub cross_track_rms_outside_m: f64,
    /// Cycles outside avoidance (the RMS above is over these).
    pub cycles_outside: u64,
    /// The heading's swing, deg.
    pub course_swing_deg: f64,
    /// Path length, m.
    pub path_length_m: f64,
    /// Simulated time of the run, s.
    pub time_s: f64,
    /// Time the rudder spent at its limit, s.
    pub rudder_saturated_s: f64,
    /// Time the stern plane spent at its limit, s.
    pub stern_saturated_s: f64,
    /// How long after the last obstacle's closest approach the vehicle was back within 5 m of
    /// the track for good, s.
    pub track_regained_s: Option<f64>,
}

impl RunMetrics {
    /// The figures of `s`.
    pub fn of(s: &Summary) -> RunMetrics {
        RunMetrics {
            goal_reached: s.goal_reached,
            final_distance_to_goal_m: s.final_distance_to_goal_m,
            cross_track_rms_inside_m: s.cross_track_inside_avoidance.rms_m,
            cross_track_rms_outside_m: s.cross_track_outside_avoidance.rms_m,
            cycles_outside: s.cross_track_outside_avoidance.samples,
            course_swing_deg: s.course_swing_deg,
            path_length_m: s.path_length_m,
            time_s: s.sim_time_s,
            rudder_saturated_s: s.rudder.saturated_s,
            stern_saturated_s: s.stern.saturated_s,
            track_regained_s: s.track_regained_s,
        }
    }
}

/// One run, as the report counts it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunResult {
    /// The run's number and name.
    pub index: usize,
    pub name: String,
    /// The encounter's number, class and track (`None` for the base launch file's own
    /// obstacles).
    pub encounter: Option<usize>,
    pub class: Option<String>,
    pub track: Option<String>,
    /// Variant and grid point, as `variant` or `variant/grid`.
    pub label: String,
    /// The hash of the run's launch text.
    pub launch_hash: String,
    /// The exit code of `auv run` (`None`: it was killed by a signal).
    pub exit_code: Option<i32>,
    /// Toward the obstacles.
    pub outcome: Outcome,
    /// Each obstacle's closest approach.
    pub obstacles: Vec<ObstacleResult>,
    /// The least clearance over every obstacle, m (`None`: no obstacle).
    pub min_clearance_m: Option<f64>,
    /// What the run's summary says (`None`: it wrote none, the run failed before its end).
    pub metrics: Option<RunMetrics>,
    /// The encounter's avoidability.
    pub avoidability: Option<Avoidability>,
    /// Why the run counts as failed (empty: it passed).
    pub failures: Vec<String>,
    /// Wall time of the run, s.
    pub wall_s: f64,
}

/// The heading swing at which the vehicle has turned a full circle, deg.
pub const FULL_CIRCLE_DEG: f64 = 360.0;

impl RunResult {
    /// The result of `spec`, run to `exit_code` with `summary` (`None`: no summary was
    /// written, the run failed before its end), and the encounter's `avoidability`. The outcome
    /// is the summary's own verdict (`collision`, `circles_met`); `vehicle_radius_m`, the run's
    /// vehicle circle, only goes into the words of a near miss.
    pub fn new(
        spec: &RunSpec,
        exit_code: Option<i32>,
        summary: Option<&Summary>,
        avoidability: Option<Avoidability>,
        vehicle_radius_m: f64,
        wall_s: f64,
    ) -> RunResult {
        let obstacles: Vec<ObstacleResult> = summary
            .map(|s| {
                s.clearances
                    .iter()
                    .map(|c| ObstacleResult {
                        id: c.obstacle_id,
                        clearance_m: c.min_clearance_m,
                        cpa_distance_m: c.cpa_distance_m,
                        cpa_time_s: c.at_time_s,
                    })
                    .collect()
            })
            .unwrap_or_default();
        let min_clearance_m = summary.and_then(Summary::least_clearance_m);
        let outcome = match summary {
            Some(s) if s.collision => Outcome::Collision,
            Some(s) if s.circles_met => Outcome::NearMiss,
            _ => Outcome::Clear,
        };
        let metrics = summary.map(RunMetrics::of);
        let mut failures = Vec::new();
        match exit_code {
            Some(0) => {}
            Some(code) => failures.push(format!("auv run exited {code}")),
            None => failures.push("auv run was killed".to_string()),
        }
        if summary.is_none() {
            failures.push("no summary".to_string());
        }
        let clearance = min_clearance_m.unwrap_or(f64::INFINITY);
        match outcome {
            Outcome::Collision => failures.push(format!(
                "collision: {:.1} m inside a sphere",
                -clearance
            )),
            Outcome::NearMiss => failures.push(format!(
                "near miss: {clearance:.1} m clearance, within the {vehicle_radius_m} m vehicle circle"
            )),
            Outcome::Clear => {}
        }
        if let Some(m) = &metrics {
            if !m.goal_reached {
                failures.push(format!(
                    "ended {:.1} m from the last waypoint",
                    m.final_distance_to_goal_m
                ));
            }
            if m.course_swing_deg >= FULL_CIRCLE_DEG {
                failures.push(format!(
                    "circled: heading swung {:.0} deg",
                    m.course_swing_deg
                ));
            }
        }
        let encounter = spec.encounter.as_ref();
        RunResult {
            index: spec.index,
            name: spec.name.clone(),
            encounter: encounter.map(|e| e.index),
            class: encounter.map(|e| e.class.name().to_string()),
            track: encounter.map(|e| e.track.clone()),
            label: spec.label(),
            launch_hash: spec.launch_hash.clone(),
            exit_code,
            outcome,
            min_clearance_m,
            obstacles,
            metrics,
            avoidability,
            failures,
            wall_s,
        }
    }

    /// True when the run failed in any way.
    pub fn failed(&self) -> bool {
        !self.failures.is_empty()
    }

    /// True when a collision here counts against the planner: the encounter was avoidable
    /// (and, with a forward-looking sonar, every obstacle was seen before the onset).
    pub fn avoidable(&self) -> bool {
        self.avoidability
            .is_none_or(|a| a.collision_avoidable && a.seen_before_onset.unwrap_or(true))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::encounter::{generate_one, EncounterSpec};
    use auv_analysis::metrics::{Clearance, ErrorStats, FinActivity};

    const VEHICLE_RADIUS_M: f64 = 20.0;

    /// A summary with obstacles at `clearances` (ids 1, 2, ...) and every other figure
    /// distinct, so that a field read from the wrong place shows.
    fn summary(clearances: &[f64], goal_reached: bool, course_swing_deg: f64) -> Summary {
        let stats = |rms_m: f64, samples: u64| ErrorStats {
            rms_m,
            max_m: rms_m * 3.0,
            samples,
        };
        let fin = |saturated_s: f64| FinActivity {
            mean_abs_deg: 1.5,
            saturated_s,
            mean_abs_cmd_rate_dps: 0.25,
        };
        Summary {
            cycles: 4600,
            sim_time_s: 230.0,
            clearances: clearances
                .iter()
                .enumerate()
                .map(|(i, c)| Clearance {
                    obstacle_id: i as u32 + 1,
                    radius_m: 60.0,
                    cpa_distance_m: 60.0 + c,
                    min_clearance_m: *c,
                    margin_m: c - VEHICLE_RADIUS_M,
                    at_time_s: 50.0 + i as f64,
                    passed_at_s: 70.0 + i as f64,
                })
                .collect(),
            collision: clearances.iter().any(|c| *c < 0.0),
            circles_met: clearances.iter().any(|c| *c < VEHICLE_RADIUS_M),
            cross_track: stats(4.0, 4600),
            cross_track_outside_avoidance: stats(1.25, 4000),
            cross_track_inside_avoidance: stats(11.5, 600),
            path_length_m: 712.5,
            time_to_last_waypoint_s: goal_reached.then_some(229.0),
            final_distance_to_goal_m: if goal_reached { 4.5 } else { 123.4 },
            goal_reached,
            course_swing_deg,
            track_regained_s: Some(17.0),
            rudder: fin(3.5),
            stern: fin(0.75),
            estimation: vec![],
        }
    }

    fn run_spec() -> RunSpec {
        RunSpec {
            index: 7,
            name: "c-0007".into(),
            encounter: Some(generate_one(&EncounterSpec::default(), 1, 3)),
            variant: "paper".into(),
            grid: "sonar".into(),
            launch_text: "[mission]\n".into(),
            launch_hash: "0123456789abcdef".into(),
        }
    }

    fn avoidability(collision_avoidable: bool, seen_before_onset: Option<bool>) -> Avoidability {
        Avoidability {
            onset_time_s: Some(40.0),
            nominal_clearance_m: Some(-30.0),
            best_clearance_m: Some(25.0),
            collision_avoidable,
            near_miss_avoidable: collision_avoidable,
            seen_before_onset,
        }
    }

    /// The run of `exit_code` and `summary` has `outcome`, `min` and failures that begin with
    /// `failures`, in order.
    fn check(
        exit_code: Option<i32>,
        summary: Option<&Summary>,
        outcome: Outcome,
        min: Option<f64>,
        failures: &[&str],
    ) {
        let r = RunResult::new(&run_spec(), exit_code, summary, None, VEHICLE_RADIUS_M, 1.5);
        let what = format!("{exit_code:?}, {:?}", summary.map(|s| &s.clearances));
        assert_eq!(r.outcome, outcome, "{what}");
        assert_eq!(r.min_clearance_m, min, "{what}");
        assert_eq!(r.failures.len(), failures.len(), "{what}: {:?}", r.failures);
        for (got, want) in r.failures.iter().zip(failures) {
            assert!(got.starts_with(want), "{what}: `{got}` is not `{want}...`");
        }
        assert_eq!(r.failed(), !failures.is_empty(), "{what}");
        assert_eq!(r.metrics.is_some(), summary.is_some());
        assert_eq!(r.obstacles.len(), summary.map_or(0, |s| s.clearances.len()));
    }

    #[test]
    fn outcomes_and_failures() {
        let s = |c: &[f64]| summary(c, true, 40.0);
        check(
            Some(0),
            Some(&s(&[50.0, 30.0])),
            Outcome::Clear,
            Some(30.0),
            &[],
        );
        check(Some(0), Some(&s(&[20.0])), Outcome::Clear, Some(20.0), &[]);
        check(Some(0), Some(&s(&[])), Outcome::Clear, None, &[]);
        check(
            Some(0),
            Some(&s(&[50.0, 19.9])),
            Outcome::NearMiss,
            Some(19.9),
            &["near miss: 19.9 m clearance, within the 20 m vehicle circle"],
        );
        check(
            Some(0),
            Some(&s(&[0.0])),
            Outcome::NearMiss,
            Some(0.0),
            &["near miss"],
        );
        check(
            Some(5),
            Some(&s(&[40.0, -3.3, 10.0])),
            Outcome::Collision,
            Some(-3.3),
            &["auv run exited 5", "collision: 3.3 m inside a sphere"],
        );
        check(
            Some(3),
            Some(&summary(&[45.0], false, 40.0)),
            Outcome::Clear,
            Some(45.0),
            &["auv run exited 3", "ended 123.4 m from the last waypoint"],
        );
        check(
            Some(0),
            Some(&summary(&[45.0], true, 360.0)),
            Outcome::Clear,
            Some(45.0),
            &["circled: heading swung 360 deg"],
        );
        check(
            Some(0),
            Some(&summary(&[45.0], true, 359.9)),
            Outcome::Clear,
            Some(45.0),
            &[],
        );
        check(
            Some(6),
            Some(&summary(&[-1.0], false, 720.0)),
            Outcome::Collision,
            Some(-1.0),
            &["auv run exited 6", "collision", "ended", "circled"],
        );
        check(
            Some(1),
            None,
            Outcome::Clear,
            None,
            &["auv run exited 1", "no summary"],
        );
        check(
            None,
            None,
            Outcome::Clear,
            None,
            &["auv run was killed", "no summary"],
        );
        check(Some(0), None, Outcome::Clear, None, &["no summary"]);
    }

    #[test]
    fn result_carries_the_run() {
        let spec = run_spec();
        let s = summary(&[50.0, 30.0], true, 40.0);
        let a = avoidability(true, None);
        let r = RunResult::new(&spec, Some(0), Some(&s), Some(a), VEHICLE_RADIUS_M, 12.5);
        let e = spec.encounter.as_ref().unwrap();
        assert_eq!((r.index, r.name.as_str()), (7, "c-0007"));
        assert_eq!(r.encounter, Some(3));
        assert_eq!(r.class.as_deref(), Some(e.class.name()));
        assert_eq!(r.track.as_deref(), Some(e.track.as_str()));
        assert_eq!(r.label, "paper/sonar");
        assert_eq!(r.launch_hash, "0123456789abcdef");
        assert_eq!((r.exit_code, r.wall_s), (Some(0), 12.5));
        assert_eq!(r.avoidability, Some(a));
        assert_eq!(
            r.obstacles,
            [
                ObstacleResult {
                    id: 1,
                    clearance_m: 50.0,
                    cpa_distance_m: 110.0,
                    cpa_time_s: 50.0
                },
                ObstacleResult {
                    id: 2,
                    clearance_m: 30.0,
                    cpa_distance_m: 90.0,
                    cpa_time_s: 51.0
                },
            ]
        );
        assert_eq!(r.metrics, Some(RunMetrics::of(&s)));

        let base = RunSpec {
            encounter: None,
            grid: String::new(),
            ..spec
        };
        let r = RunResult::new(&base, Some(0), Some(&s), None, VEHICLE_RADIUS_M, 1.0);
        assert_eq!((r.encounter, r.class, r.track), (None, None, None));
        assert_eq!(r.label, "paper");
    }

    #[test]
    fn metrics_of_summary() {
        let m = RunMetrics::of(&summary(&[10.0], false, 95.0));
        assert_eq!(
            m,
            RunMetrics {
                goal_reached: false,
                final_distance_to_goal_m: 123.4,
                cross_track_rms_inside_m: 11.5,
                cross_track_rms_outside_m: 1.25,
                cycles_outside: 4000,
                course_swing_deg: 95.0,
                path_length_m: 712.5,
                time_s: 230.0,
                rudder_saturated_s: 3.5,
                stern_saturated_s: 0.75,
                track_regained_s: Some(17.0),
            }
        );
    }

    #[test]
    fn avoidable_runs() {
        for (a, expected) in [
            (None, true),
            (Some(avoidability(true, None)), true),
            (Some(avoidability(true, Some(true))), true),
            (Some(avoidability(true, Some(false))), false),
            (Some(avoidability(false, None)), false),
            (Some(avoidability(false, Some(true))), false),
        ] {
            let s = summary(&[-5.0], true, 10.0);
            let r = RunResult::new(&run_spec(), Some(5), Some(&s), a, VEHICLE_RADIUS_M, 1.0);
            assert_eq!(r.avoidable(), expected, "{a:?}");
        }
    }
}
