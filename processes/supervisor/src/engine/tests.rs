//! The engine cycle by cycle, without a process or a clock: each case is a launch file and a
//! script of what happens (a step) with what the engine must answer to it (its effects, as
//! [`describe`] writes them), run through one `check`.

use super::*;
use ipc_types::{timing_flags, FinCommand, Guidance, ObstacleTracks, ObstacleTruth};
use std::path::Path;
use ProcessKind::{Autopilot, Logger, Planner, Plant, Sonar};

/// A lockstep mission at 2 Hz (0.5 s a cycle); a case adds its faults and responses.
const LAUNCH: &str = r#"
[mission]
name = "engine"
control_rate_hz = 2.0
time_limit_s = 60.0

[vehicle]
position_m = [0.0, 0.0, 30.0]

[planner]
waypoints_m = [[0.0, 0.0, 30.0], [120.0, 0.0, 30.0]]
acceptance_radius_m = 10.0
vehicle_radius_m = 5.0
avoidance_radius_m = 60.0
max_pitch_cmd_deg = 30.0
algorithm = { kind = "vff", attract_magnitude = 1.0, track_magnitude = 0.5, repulse_magnitude = 2.0 }
"#;

/// What happens to the run, as the IO around the engine would tell it.
#[derive(Debug, Clone, Copy)]
enum Step {
    /// Every child has joined.
    Start,
    /// The plant published cycle `k` (and the stages their samples of it).
    Cycle(u64),
    /// The processes answered cycle `k` (a timing sample each).
    Answer(&'static [ProcessKind], u64),
    /// `process` answered cycle `k`, having dropped its output.
    Dropped(ProcessKind, u64),
    /// `process` answered cycle `k` having taken `exec_ms` to compute it.
    Took(ProcessKind, u64, u64),
    /// The plant reported cycle `k` as its last, for `reason`.
    Ends(u64, u32),
    /// Everything queued was read; the topic (by publisher) refused this many samples so far.
    Drained(&'static [(ProcessKind, u64)]),
    /// Time passes, ms.
    Wait(u64),
    /// The lockstep hold for the logger is checked.
    Release,
    /// A planned fault is checked (and, if one came, settled).
    Fault,
    /// `process` died.
    Died(ProcessKind),
    /// Hangs are checked.
    Hang,
    /// Injected hangs whose time is up are let go.
    Resume,
    /// A restart's back-off is over.
    RestartBegins(ProcessKind),
    /// The restarted process is about to start.
    RestartStarts,
    /// The restarted process joined (its restart's number).
    Joined(ProcessKind, u32),
    /// The restarted process did not join in time.
    NotJoined(ProcessKind),
    /// Whether the run is over.
    Finished,
    /// Whether the run is stuck.
    Stalled,
}

/// The run a script drives: the engine, the present and the children running.
struct Run {
    engine: Engine,
    now: Instant,
    start: Instant,
    running: Vec<ProcessKind>,
}

const PERIOD_NS: u64 = 500_000_000;

fn describe(effect: &Effect) -> String {
    let process = |p: u32| ProcessKind::from_u32(p).map_or("?", ProcessKind::name);
    match effect {
        Effect::Order(o) => {
            let until = match o.run_until_cycle {
                u64::MAX => "end".to_string(),
                k => k.to_string(),
            };
            let mut text = format!("order until {until}");
            for (flag, name) in [(o.started, " started"), (o.aborted, " aborted")] {
                if flag != 0 {
                    text.push_str(name);
                }
            }
            if o.reconnect_epoch > 0 {
                text.push_str(&format!(" epoch {}", o.reconnect_epoch));
            }
            text
        }
        Effect::Incident(e) => format!("{} @{}: {}", process(e.process), e.header.cycle, e.text()),
        Effect::Miss(e) => format!(
            "miss {} @{}: {}",
            process(e.process),
            e.header.cycle,
            e.text()
        ),
        Effect::Signal(p, s) => format!("signal {} {s:?}", p.name()),
        Effect::Reap {
            process,
            answer,
            within,
        } => {
            format!(
                "reap {} within {} ms{}",
                process.name(),
                within.as_millis(),
                if *answer { "" } else { " quietly" }
            )
        }
        Effect::Restart { process, backoff } => {
            format!(
                "restart {} after {} ms",
                process.name(),
                backoff.as_millis()
            )
        }
    }
}

impl Run {
    fn new(extra: &str) -> Run {
        let text = format!("{LAUNCH}\n{extra}");
        let launch = LaunchFile::parse(Path::new("engine.toml"), &text).expect("launch file");
        let start = Instant::now();
        let engine = Engine::new(
            &launch,
            EngineOptions {
                stall_timeout: Duration::from_secs(10),
                stop_grace: Duration::from_secs(5),
                first_log: PathBuf::from("logs/engine-run.mcap"),
            },
            start,
        );
        Run {
            engine,
            now: start,
            start,
            running: ProcessKind::CHILDREN.to_vec(),
        }
    }

    fn timing(&mut self, process: ProcessKind, k: u64, f: impl FnOnce(&mut StageTiming)) {
        let mut t = StageTiming {
            header: Header::new(k, k as f64 * 0.5),
            process: process as u32,
            ..Default::default()
        };
        f(&mut t);
        self.engine.timing(&t, self.now);
    }

    fn step(&mut self, step: Step) -> Vec<String> {
        let now = self.now;
        let effects: Vec<Effect> = match step {
            Step::Start => self.engine.started("run-1", now),
            Step::Cycle(k) => {
                let header = Header {
                    publish_ns: k * PERIOD_NS + 1,
                    ..Header::new(k, k as f64 * 0.5)
                };
                let nav = NavState {
                    header,
                    ..Default::default()
                };
                self.engine.sample(&nav, now);
                self.engine.sample(
                    &ObstacleTruth {
                        header,
                        ..Default::default()
                    },
                    now,
                );
                self.engine.sample(
                    &ObstacleTracks {
                        header,
                        ..Default::default()
                    },
                    now,
                );
                self.engine.sample(
                    &Guidance {
                        header,
                        ..Default::default()
                    },
                    now,
                );
                self.engine.sample(
                    &FinCommand {
                        header,
                        ..Default::default()
                    },
                    now,
                );
                Vec::new()
            }
            Step::Answer(processes, k) => {
                for p in processes {
                    self.timing(*p, k, |_| {});
                }
                Vec::new()
            }
            Step::Dropped(p, k) => {
                self.timing(p, k, |t| t.flags |= timing_flags::OUTPUT_DROPPED);
                Vec::new()
            }
            Step::Took(p, k, ms) => {
                self.timing(p, k, |t| t.exec_ns = ms * 1_000_000);
                Vec::new()
            }
            Step::Ends(k, reason) => {
                self.timing(Plant, k, |t| t.end_reason = reason);
                Vec::new()
            }
            Step::Drained(refused) => {
                let rejected: Vec<(&'static str, ProcessKind, u64)> =
                    refused.iter().map(|(p, n)| ("auv/topic", *p, *n)).collect();
                let now_ns = now.saturating_duration_since(self.start).as_nanos() as u64;
                self.engine.drained(now, now_ns, &rejected)
            }
            Step::Wait(ms) => {
                self.now += Duration::from_millis(ms);
                Vec::new()
            }
            Step::Release => self.engine.release_logger(&self.running),
            Step::Fault => match self.engine.due_fault(&self.running, now) {
                Some(mut effects) => {
                    effects.extend(self.engine.fault_settled(now));
                    effects
                }
                None => Vec::new(),
            },
            Step::Died(p) => {
                self.running.retain(|r| *r != p);
                self.engine.exited(p, "signal 9", &self.running, now)
            }
            Step::Hang => self.engine.detect_hang(&self.running, now),
            Step::Resume => self.engine.resume_hangs(now),
            Step::RestartBegins(p) => {
                let plan = self.engine.restart_begins(p);
                let mut text = format!("restart {} of {}", plan.count, p.name());
                if let Some(resume) = &plan.restart.resume {
                    text.push_str(&format!(", resumes at cycle {}", resume.cycle));
                }
                if let Some(path) = &plan.restart.log_path {
                    text.push_str(&format!(", logs to {}", path.display()));
                }
                if let Some(path) = &plan.recover {
                    text.push_str(&format!(", recovers {}", path.display()));
                }
                return vec![text];
            }
            Step::RestartStarts => self.engine.restart_starts(),
            Step::Joined(p, count) => {
                self.running.push(p);
                self.engine.restart_joined(p, count, 1, now)
            }
            Step::NotJoined(p) => {
                self.running.push(p);
                let joined = Joined::TimedOut {
                    timeout: Duration::from_secs(10),
                    missing: "auv/fin_command".into(),
                };
                self.engine.restart_failed(p, &joined, now)
            }
            Step::Finished => {
                return self
                    .engine
                    .finished(now)
                    .map(|end| vec![format!("end {end:?}")])
                    .unwrap_or_default();
            }
            Step::Stalled => {
                return self
                    .engine
                    .stalled(now)
                    .map(|(_, k)| vec![format!("stalled after cycle {k}")])
                    .unwrap_or_default();
            }
        };
        effects.iter().map(describe).collect()
    }
}

/// Runs `script` on a run of [`LAUNCH`] plus `extra`; each step must answer its effects.
fn check(name: &str, extra: &str, script: &[(Step, &[&str])]) {
    let mut run = Run::new(extra);
    for (i, (step, expected)) in script.iter().enumerate() {
        let got = run.step(*step);
        assert_eq!(got, *expected, "{name}: step {i} ({step:?})");
    }
}

const STAGES: &[ProcessKind] = &[Sonar, Planner, Autopilot, Plant];
const ALL: &[ProcessKind] = &[Sonar, Planner, Autopilot, Plant, Logger];

/// A cycle the whole loop and the logger went through.
fn full_cycle(k: u64) -> [(Step, &'static [&'static str]); 3] {
    [
        (Step::Cycle(k), &[]),
        (Step::Answer(ALL, k), &[]),
        (Step::Drained(&[]), &[]),
    ]
}

fn script(parts: &[&[(Step, &'static [&'static str])]]) -> Vec<(Step, &'static [&'static str])> {
    parts.iter().flat_map(|p| p.iter().copied()).collect()
}

#[test]
fn a_lockstep_run_waits_for_the_logger_at_cycle_0_then_goes_to_its_end() {
    check(
        "complete",
        "",
        &script(&[
            &[
                (
                    Step::Start,
                    &["supervisor @0: run run-1 started", "order until 0 started"],
                ),
                // Not before the logger has written cycle 0.
                (Step::Cycle(0), &[]),
                (Step::Answer(STAGES, 0), &[]),
                (Step::Drained(&[]), &[]),
                (Step::Release, &[]),
                (Step::Answer(&[Logger], 0), &[]),
                (Step::Drained(&[]), &[]),
                (Step::Release, &["order until end started"]),
                (Step::Release, &[]),
            ],
            &full_cycle(1),
            &[
                (Step::Finished, &[]),
                (Step::Cycle(2), &[]),
                (Step::Ends(2, end_reason::MISSION_COMPLETE), &[]),
                (Step::Drained(&[]), &[]),
                // The stages have not answered the last cycle yet.
                (Step::Finished, &[]),
                (Step::Answer(&[Sonar, Planner, Autopilot], 2), &[]),
                (Step::Drained(&[]), &[]),
                (Step::Finished, &["end MissionComplete"]),
            ],
        ]),
    );
}

#[test]
fn a_run_without_its_logger_is_not_held_for_it() {
    check(
        "no logger",
        "[responses.logger]\naction = \"degrade\"\n",
        &[
            (
                Step::Start,
                &["supervisor @0: run run-1 started", "order until 0 started"],
            ),
            (Step::Died(Logger), &["logger @0: logger died (signal 9)"]),
            (Step::Release, &["order until end started"]),
        ],
    );
}

#[test]
fn a_planned_kill_holds_the_run_before_it_and_the_dead_stage_is_restarted() {
    check(
        "kill and restart",
        "[responses.planner]\naction = \"restart\"\nmax_restarts = 1\nbackoff_s = 0.25\n\n[[faults]]\nat_s = 1.0\nprocess = \"planner\"\nkind = \"kill\"\n",
        &script(&[
            // Held before cycle 2, the fault's.
            &[(
                Step::Start,
                &["supervisor @0: run run-1 started", "order until 0 started"],
            )],
            &full_cycle(0),
            &[
                (Step::Release, &["order until 1 started"]),
                (Step::Fault, &[]),
            ],
            &full_cycle(1),
            &[
                (
                    Step::Fault,
                    &[
                        "planner @1: injected kill of planner at cycle 2",
                        "signal planner Kill",
                        "reap planner within 5000 ms",
                        "order until end started",
                    ],
                ),
                (
                    Step::Died(Planner),
                    &[
                        "planner @1: planner died (signal 9)",
                        "restart planner after 250 ms",
                    ],
                ),
                (Step::RestartBegins(Planner), &["restart 1 of planner"]),
                (Step::RestartStarts, &["order until 1 started"]),
                (
                    Step::Joined(Planner, 1),
                    &[
                        "order until 2 started epoch 1",
                        "planner @1: planner restarted (1 of 1; 1 dead node(s) cleaned up)",
                    ],
                ),
                // The logger is to write one more cycle, with the newcomer's sample, before
                // the run goes on.
                (Step::Cycle(2), &[]),
                (Step::Answer(STAGES, 2), &[]),
                (Step::Drained(&[]), &[]),
                (Step::Release, &[]),
                (Step::Answer(&[Logger], 2), &[]),
                (Step::Drained(&[]), &[]),
                (Step::Release, &["order until end started epoch 1"]),
                // The second death uses up the restarts: a stage then aborts the mission.
                (
                    Step::Died(Planner),
                    &[
                        "planner @2: planner died (signal 9)",
                        "planner @2: planner used up its 1 restarts",
                        "planner @2: aborting the mission because of planner",
                        "order until end started aborted epoch 1",
                    ],
                ),
            ],
        ]),
    );
}

#[test]
fn a_restarted_plant_resumes_where_the_run_stands_and_a_logger_in_a_new_file() {
    check(
        "restart plans",
        "",
        &script(&[
            &full_cycle(0),
            &full_cycle(1),
            &[
                (
                    Step::RestartBegins(Plant),
                    &["restart 1 of plant, resumes at cycle 1"],
                ),
                (
                    Step::RestartBegins(Logger),
                    &["restart 1 of logger, logs to logs/engine-run-1.mcap, recovers logs/engine-run.mcap"],
                ),
                (
                    Step::RestartBegins(Logger),
                    &["restart 2 of logger, logs to logs/engine-run-2.mcap, recovers logs/engine-run-1.mcap"],
                ),
                (Step::RestartBegins(Sonar), &["restart 1 of sonar"]),
                // A newcomer that does not join is stopped, and the run held as before.
                (
                    Step::NotJoined(Sonar),
                    &[
                        "sonar @1: sonar did not join within 10s of its restart (still waiting for auv/fin_command): stopped",
                        "signal sonar Kill",
                        "reap sonar within 1000 ms quietly",
                        "order until end",
                    ],
                ),
            ],
        ]),
    );
}

#[test]
fn a_plant_that_dies_without_a_restart_aborts_and_ends_the_run_at_once() {
    check(
        "plant lost",
        "[responses.plant]\naction = \"degrade\"\n",
        &script(&[
            &full_cycle(0),
            &[
                (
                    Step::Died(Plant),
                    &[
                        "plant @0: plant died (signal 9)",
                        "plant @0: aborting the mission because of plant",
                        "order until end aborted",
                    ],
                ),
                (Step::Finished, &["end Aborted"]),
            ],
        ]),
    );
}

#[test]
fn a_stage_that_answers_nothing_is_reported_hung_once_and_answered_as_configured() {
    check(
        "hang",
        "[deadlines]\nlockstep_hang_s = 1.0\n\n[responses.autopilot]\naction = \"restart\"\nmax_restarts = 2\n",
        &script(&[
            &full_cycle(0),
            &[
                (Step::Cycle(1), &[]),
                (Step::Answer(&[Sonar, Planner], 1), &[]),
                (Step::Drained(&[]), &[]),
                (Step::Wait(900), &[]),
                (Step::Hang, &[]),
                (Step::Wait(200), &[]),
                (
                    Step::Hang,
                    &[
                        "autopilot @1: autopilot answered nothing for 1000 ms",
                        "signal autopilot Kill",
                        "reap autopilot within 5000 ms",
                    ],
                ),
                (Step::Hang, &[]),
            ],
        ]),
    );
}

#[test]
fn an_injected_hang_stops_the_process_for_its_duration() {
    check(
        "injected hang",
        "[[faults]]\nat_s = 0.5\nprocess = \"sonar\"\nkind = \"hang\"\nduration_s = 1.0\n",
        &script(&[
            &full_cycle(0),
            &[
                (
                    Step::Fault,
                    &[
                        "sonar @0: injected hang of sonar at cycle 1",
                        "signal sonar Stop",
                        "order until end",
                    ],
                ),
                (Step::Wait(999), &[]),
                (Step::Resume, &[]),
                (Step::Wait(1), &[]),
                (Step::Resume, &["signal sonar Continue"]),
                (Step::Resume, &[]),
            ],
        ]),
    );
}

#[test]
fn refused_samples_and_dropped_outputs_are_reported_when_they_start_not_every_cycle() {
    check(
        "refused",
        "",
        &script(&[&[
            (Step::Cycle(0), &[]),
            (
                Step::Drained(&[(Sonar, 1)]),
                &["sonar @0: sonar published 1 invalid sample(s) on auv/topic"],
            ),
            // At most once a second of simulation time (two cycles at 2 Hz).
            (Step::Cycle(1), &[]),
            (Step::Drained(&[(Sonar, 3)]), &[]),
            (Step::Cycle(2), &[]),
            (
                Step::Drained(&[(Sonar, 3)]),
                &["sonar @2: sonar published 2 invalid sample(s) on auv/topic"],
            ),
            (Step::Dropped(Planner, 2), &[]),
            (
                Step::Drained(&[(Sonar, 3)]),
                &["planner @2: planner dropped its output from cycle 2"],
            ),
            (Step::Dropped(Planner, 3), &[]),
            (Step::Drained(&[(Sonar, 3)]), &[]),
            (Step::Answer(&[Planner], 4), &[]),
            (Step::Dropped(Planner, 5), &[]),
            (
                Step::Drained(&[(Sonar, 3)]),
                &["planner @2: planner dropped its output from cycle 5"],
            ),
        ]]),
    );
}

#[test]
fn a_stage_over_its_budget_is_a_deadline_miss_event() {
    check(
        "miss",
        "[deadlines]\nplanner_s = 0.1\n",
        &[
            (Step::Cycle(0), &[]),
            (Step::Took(Planner, 0, 50), &[]),
            (Step::Drained(&[]), &[]),
            (Step::Took(Planner, 0, 150), &[]),
            (
                Step::Drained(&[]),
                &["miss planner @0: cycle 0: planner budget missed: 150000.0 us > 100000.0 us"],
            ),
        ],
    );
}

#[test]
fn a_run_that_does_not_move_for_the_stall_timeout_is_stuck() {
    check(
        "stall",
        "",
        &script(&[
            &full_cycle(0),
            &full_cycle(1),
            &[
                (Step::Wait(10_000), &[]),
                (Step::Stalled, &[]),
                (Step::Wait(1), &[]),
                (Step::Stalled, &["stalled after cycle 1"]),
            ],
        ]),
    );
}
