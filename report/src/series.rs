//! A run's numbers: [`analyse`] feeds the logged cycles to the supervisor's own [`Metrics`]
//! and [`TimingReport`] (so a report gives the run's own summary) and extracts the per-cycle
//! [`Series`] the plots draw, and each obstacle's [`ClosestApproach`].

use crate::read::RunLog;
use auv_analysis::metrics::{clearance_m, distance_to_polyline, Clearance};
use auv_analysis::{Metrics, MetricsSetup, Summary, TimingReport, TimingSummary};
use ipc_types::{event_kind, ProcessKind};
use nalgebra::Vector3;
use std::collections::BTreeMap;

/// Per-cycle values over the cycles that have a navigation state, in cycle order. A value the
/// log lacks for a cycle (no guidance, no fin command) is NaN.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Series {
    pub cycle: Vec<u64>,
    pub time_s: Vec<f64>,
    /// NED position, m.
    pub position_m: Vec<[f64; 3]>,
    /// Distance along the track polyline of the point of the track nearest the vehicle, m.
    pub along_track_m: Vec<f64>,
    pub cross_track_m: Vec<f64>,
    pub rudder_rad: Vec<f64>,
    pub stern_rad: Vec<f64>,
    pub rudder_cmd_rad: Vec<f64>,
    pub stern_cmd_rad: Vec<f64>,
    /// The planner's force magnitudes, horizontal and vertical plane.
    pub alpha: [Vec<f64>; 2],
    pub beta: [Vec<f64>; 2],
    /// The largest gamma over the obstacles in the avoidance sphere (0 with none).
    pub gamma_max: [Vec<f64>; 2],
    /// Clearance to each obstacle (id) over time: (time s, clearance m).
    pub clearance_m: BTreeMap<u32, Vec<(f64, f64)>>,
}

/// An obstacle where the vehicle came closest to it.
#[derive(Debug, Clone, PartialEq)]
pub struct ClosestApproach {
    pub obstacle_id: u32,
    pub at_time_s: f64,
    pub clearance_m: f64,
    /// The obstacle's centre then, NED, m.
    pub obstacle_m: [f64; 3],
    pub radius_m: f64,
    /// The vehicle's position then, NED, m.
    pub vehicle_m: [f64; 3],
}

/// Everything a report shows of one run.
#[derive(Debug, Clone)]
pub struct Analysis {
    pub summary: Summary,
    pub timing: TimingSummary,
    pub series: Series,
    pub closest: Vec<ClosestApproach>,
    /// Every end-to-end latency, µs.
    pub end_to_end_us: Vec<f64>,
    pub waypoints_m: Vec<[f64; 3]>,
    pub fin_limit_rad: f64,
    pub vehicle_radius_m: f64,
}

/// The setup of the run's metrics, as the run recorded it.
pub fn metrics_setup(run: &RunLog) -> MetricsSetup {
    run.setup.metrics.clone()
}

/// The run's metrics, timing, series and closest approaches.
pub fn analyse(run: &RunLog) -> Analysis {
    let setup = metrics_setup(run);
    let mut metrics = Metrics::new(setup.clone());
    for cycle in run.cycles.values() {
        metrics.observe_cycle(cycle);
    }
    let mut timing = TimingReport::new(run.setup.budgets.clone()).keeping_end_to_end();
    for nav in run.cycles.values().filter_map(|c| c.nav.as_ref()) {
        timing.observe_nav(nav.header.cycle, nav.header.publish_ns);
    }
    for t in &run.timings {
        timing.observe_stage(t);
    }
    for e in run
        .events
        .iter()
        .filter(|e| e.kind == event_kind::PROCESS_RESTARTED)
    {
        if let Some(process) = ProcessKind::from_u32(e.process) {
            timing.restarted(process);
        }
    }
    let end_to_end_us = timing
        .end_to_end_ns()
        .iter()
        .map(|ns| *ns as f64 / 1e3)
        .collect();
    let summary = metrics.summary();
    Analysis {
        closest: closest_approaches(run, &summary.clearances),
        timing: timing.summary(),
        summary,
        series: series(run, &setup.waypoints_m),
        end_to_end_us,
        waypoints_m: setup.waypoints_m,
        fin_limit_rad: setup.fin_limit_rad,
        vehicle_radius_m: setup.vehicle_radius_m,
    }
}

/// The per-cycle series of `run` against the track through `waypoints`.
pub fn series(run: &RunLog, waypoints: &[[f64; 3]]) -> Series {
    let mut s = Series::default();
    let nan = f64::NAN;
    for (k, cycle) in &run.cycles {
        let Some(nav) = &cycle.nav else { continue };
        let p = Vector3::from(nav.position_m);
        s.cycle.push(*k);
        s.time_s.push(nav.header.sim_time_s);
        s.position_m.push(nav.position_m);
        s.along_track_m.push(along_track_m(&p, waypoints));
        s.cross_track_m.push(distance_to_polyline(&p, waypoints));
        s.rudder_rad.push(nav.rudder_rad);
        s.stern_rad.push(nav.stern_rad);
        s.rudder_cmd_rad
            .push(cycle.fin.map_or(nan, |f| f.rudder_cmd_rad));
        s.stern_cmd_rad
            .push(cycle.fin.map_or(nan, |f| f.stern_cmd_rad));
        for plane in 0..2 {
            let g = cycle.guidance.as_ref();
            s.alpha[plane].push(g.map_or(nan, |g| g.alpha[plane]));
            s.beta[plane].push(g.map_or(nan, |g| g.beta[plane]));
            s.gamma_max[plane].push(g.map_or(nan, |g| {
                let gammas = if plane == 0 {
                    &g.gamma_horizontal
                } else {
                    &g.gamma_vertical
                };
                let n = (g.obstacle_count as usize).min(gammas.len());
                gammas[..n].iter().copied().fold(0.0, f64::max)
            }));
        }
        if let Some(truth) = &cycle.truth {
            for o in truth.active() {
                s.clearance_m
                    .entry(o.id)
                    .or_default()
                    .push((nav.header.sim_time_s, clearance_m(&p, o)));
            }
        }
    }
    s
}

/// Where each obstacle of `clearances` (the summary's) was at its closest approach, and the
/// vehicle with it: the cycle whose truth is stamped with the clearance's time.
pub fn closest_approaches(run: &RunLog, clearances: &[Clearance]) -> Vec<ClosestApproach> {
    clearances
        .iter()
        .filter_map(|c| {
            run.cycles.values().find_map(|cycle| {
                let (nav, truth) = (cycle.nav.as_ref()?, cycle.truth.as_ref()?);
                if truth.header.sim_time_s != c.at_time_s {
                    return None;
                }
                let o = truth.active().iter().find(|o| o.id == c.obstacle_id)?;
                Some(ClosestApproach {
                    obstacle_id: o.id,
                    at_time_s: c.at_time_s,
                    clearance_m: c.min_clearance_m,
                    obstacle_m: o.position_m,
                    radius_m: o.radius_m,
                    vehicle_m: nav.position_m,
                })
            })
        })
        .collect()
}

/// Distance along the polyline through `waypoints` to the point of it nearest `p`, m (0 for
/// fewer than two waypoints).
pub fn along_track_m(p: &Vector3<f64>, waypoints: &[[f64; 3]]) -> f64 {
    let mut best = (f64::INFINITY, 0.0);
    let mut before = 0.0;
    for leg in waypoints.windows(2) {
        let (a, b) = (Vector3::from(leg[0]), Vector3::from(leg[1]));
        let ab = b - a;
        let length = ab.norm();
        let t = if length > 0.0 {
            ((p - a).dot(&ab) / (length * length)).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let distance = (p - (a + ab * t)).norm();
        if distance < best.0 {
            best = (distance, before + t * length);
        }
        before += length;
    }
    best.1
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::read::Cycle;
    use crate::tests::run_of;
    use ipc_types::{FinCommand, Guidance, Header, NavState, Obstacle, ObstacleTruth};

    fn close(got: &[f64], expected: &[f64]) {
        assert_eq!(got.len(), expected.len(), "{got:?} against {expected:?}");
        for (g, e) in got.iter().zip(expected) {
            assert!((g - e).abs() < 1e-9, "{got:?} against {expected:?}");
        }
    }

    /// One cycle: position, rudder command (None: no fin command), and obstacle 7's centre.
    type Input = ([f64; 3], Option<f64>, [f64; 3]);

    fn cycles(inputs: &[Input]) -> Vec<Cycle> {
        inputs
            .iter()
            .enumerate()
            .map(|(k, (p, rudder_cmd, o))| {
                let header = Header::new(k as u64, k as f64 * 0.5);
                let mut truth = ObstacleTruth {
                    header,
                    count: 1,
                    ..ObstacleTruth::default()
                };
                truth.obstacles[0] = Obstacle {
                    id: 7,
                    position_m: *o,
                    radius_m: 10.0,
                    ..Obstacle::default()
                };
                let mut guidance = Guidance {
                    header,
                    obstacle_count: 2,
                    alpha: [0.5, 0.25],
                    ..Guidance::default()
                };
                guidance.gamma_horizontal[..3].copy_from_slice(&[0.2, 0.7, 0.9]);
                Cycle {
                    nav: Some(NavState {
                        header,
                        position_m: *p,
                        rudder_rad: 0.1,
                        ..NavState::default()
                    }),
                    truth: Some(truth),
                    tracks: None,
                    guidance: Some(guidance),
                    fin: rudder_cmd.map(|r| FinCommand {
                        header,
                        rudder_cmd_rad: r,
                        ..FinCommand::default()
                    }),
                }
            })
            .collect()
    }

    /// Extracts the series and closest approaches of `inputs` (track: the launch file's, from
    /// (0, 0, 30) to (120, 0, 30)) and hands them to `expect`.
    fn check(inputs: &[Input], expect: impl Fn(&Series, &[ClosestApproach])) {
        let run = run_of(cycles(inputs));
        let analysis = analyse(&run);
        expect(&analysis.series, &analysis.closest);
    }

    #[test]
    fn series_follow_the_cycles() {
        check(
            &[
                ([0.0, 3.0, 30.0], Some(0.2), [60.0, 40.0, 30.0]),
                ([10.0, 3.0, 34.0], None, [60.0, 30.0, 30.0]),
                ([130.0, 0.0, 30.0], Some(-0.2), [60.0, 20.0, 30.0]),
            ],
            |s, _| {
                assert_eq!(s.cycle, [0, 1, 2]);
                assert_eq!(s.time_s, [0.0, 0.5, 1.0]);
                close(&s.along_track_m, &[0.0, 10.0, 120.0]);
                close(&s.cross_track_m, &[3.0, 5.0, 10.0]);
                assert_eq!(s.rudder_cmd_rad[0], 0.2);
                assert!(s.rudder_cmd_rad[1].is_nan());
                assert_eq!(s.alpha[1], [0.25; 3]);
                // Only the obstacles in the sphere count: the third gamma is not one of them.
                assert_eq!(s.gamma_max[0], [0.7; 3]);
                let c: Vec<f64> = s.clearance_m[&7].iter().map(|v| v.1).collect();
                let expect = [
                    (60f64 * 60.0 + 37.0 * 37.0).sqrt() - 10.0,
                    (50f64 * 50.0 + 27.0 * 27.0 + 16.0).sqrt() - 10.0,
                    (70f64 * 70.0 + 20.0 * 20.0).sqrt() - 10.0,
                ];
                close(&c, &expect);
            },
        );
    }

    #[test]
    fn closest_approach_is_where_the_clearance_is_least() {
        // The obstacle comes nearest in the middle cycle; the vehicle is then at (10, 4, 34).
        check(
            &[
                ([0.0, 3.0, 30.0], Some(0.0), [60.0, 40.0, 30.0]),
                ([10.0, 4.0, 34.0], Some(0.0), [20.0, 10.0, 34.0]),
                ([20.0, 0.0, 30.0], Some(0.0), [60.0, 20.0, 30.0]),
            ],
            |_, closest| {
                assert_eq!(closest.len(), 1);
                let c = &closest[0];
                assert_eq!((c.obstacle_id, c.at_time_s), (7, 0.5));
                assert_eq!(c.obstacle_m, [20.0, 10.0, 34.0]);
                assert_eq!(c.vehicle_m, [10.0, 4.0, 34.0]);
                assert_eq!(c.clearance_m, (136f64).sqrt() - 10.0);
            },
        );
        // Moving away all the time: the first cycle.
        check(
            &[
                ([0.0, 0.0, 30.0], Some(0.0), [30.0, 0.0, 30.0]),
                ([1.0, 0.0, 30.0], Some(0.0), [50.0, 0.0, 30.0]),
            ],
            |_, closest| {
                assert_eq!(closest[0].at_time_s, 0.0);
                assert_eq!(closest[0].vehicle_m, [0.0, 0.0, 30.0]);
            },
        );
    }

    #[test]
    fn along_track_on_a_bent_track() {
        let track = [[0.0, 0.0, 0.0], [10.0, 0.0, 0.0], [10.0, 10.0, 0.0]];
        for (p, along) in [
            ([5.0, 2.0, 0.0], 5.0),
            ([-3.0, 4.0, 0.0], 0.0),
            ([12.0, 5.0, 0.0], 15.0),
            ([10.0, 13.0, 4.0], 20.0),
        ] {
            close(&[along_track_m(&Vector3::from(p), &track)], &[along]);
        }
    }
}
