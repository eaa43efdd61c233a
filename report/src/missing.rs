//! What a run's log lacks: for every per-cycle topic ([`CycleTopic`]), the cycles without a
//! sample ([`TopicGap`]), as ranges, each with the reason the log itself gives ([`GapReason`]),
//! read from the stage timings, the refused samples and the supervisor's events.
//!
//! The cycles looked at run from the run's first cycle (0, where every run starts) to the last
//! cycle any per-cycle topic was logged for, so a lost beginning, and a publisher that stopped
//! before the others, both show.
//!
//! Evidence of a single cycle comes first: a logged sample refused by validation, a dropped
//! output (the publisher's timing flag
//! [`timing_flags::OUTPUT_DROPPED`](ipc_types::timing_flags::OUTPUT_DROPPED), or the
//! [`event_kind::OUTPUT_DROPPED`] event), cycles the publisher went past (its timing samples'
//! `skipped` counts, or its [`event_kind::DEADLINE_MISS`] events), navigation cycles the logger
//! never received (the logger's own `skipped` counts). What is left is matched, as a whole run of
//! cycles, against the supervisor's events that carry only the cycle it stood at: invalid
//! samples of the topic (never written: a reader drops what fails validation), a process that
//! exited, hung, was restarted or had its log recovered, and the end of the run. Whatever none
//! of these explains is [`GapReason::Unexplained`].

use crate::read::Cycle;
use ipc_types::{
    event_kind, FinCommand, Guidance, NavState, ObstacleTracks, ObstacleTruth, ProcessKind,
    Publisher, Topic,
};

mod clues;
mod find;

/// How far, s of simulation time, the cycle a supervisor event is stamped with may lie from the
/// samples it concerns, either way: the supervisor stamps an event with the newest navigation
/// cycle it has read, which trails the loop, and a killed logger loses up to about a second of
/// what it had written before its death was seen.
pub const EVENT_REACH_S: f64 = 1.0;

/// How long, s of simulation time, the supervisor may gather invalid samples of a topic before
/// it reports them in one [`event_kind::INVALID_OUTPUT`] event (the first at once, later ones at
/// most once a second).
pub const INVALID_REPORT_S: f64 = 1.0;

/// A per-cycle topic, one field of [`Cycle`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum CycleTopic {
    Nav,
    Truth,
    Tracks,
    Guidance,
    Fin,
}

/// The one publisher of a per-cycle topic; evaluated at compile time, so a per-cycle topic
/// that every child publishes would not build.
const fn sole(publisher: Publisher) -> ProcessKind {
    match publisher {
        Publisher::One(p) => p,
        Publisher::EachChild => panic!("a per-cycle topic has a single publisher"),
    }
}

impl CycleTopic {
    /// Every per-cycle topic, in pipeline order.
    pub const ALL: [CycleTopic; 5] = [
        CycleTopic::Nav,
        CycleTopic::Truth,
        CycleTopic::Tracks,
        CycleTopic::Guidance,
        CycleTopic::Fin,
    ];

    /// The topic's name, as in the log.
    pub const fn name(self) -> &'static str {
        match self {
            CycleTopic::Nav => NavState::NAME,
            CycleTopic::Truth => ObstacleTruth::NAME,
            CycleTopic::Tracks => ObstacleTracks::NAME,
            CycleTopic::Guidance => Guidance::NAME,
            CycleTopic::Fin => FinCommand::NAME,
        }
    }

    /// The process that publishes it.
    pub const fn publisher(self) -> ProcessKind {
        const NAV: ProcessKind = sole(NavState::PUBLISHER);
        const TRUTH: ProcessKind = sole(ObstacleTruth::PUBLISHER);
        const TRACKS: ProcessKind = sole(ObstacleTracks::PUBLISHER);
        const GUIDANCE: ProcessKind = sole(Guidance::PUBLISHER);
        const FIN: ProcessKind = sole(FinCommand::PUBLISHER);
        match self {
            CycleTopic::Nav => NAV,
            CycleTopic::Truth => TRUTH,
            CycleTopic::Tracks => TRACKS,
            CycleTopic::Guidance => GUIDANCE,
            CycleTopic::Fin => FIN,
        }
    }

    /// Whether `cycle` holds this topic's sample.
    pub fn in_cycle(self, cycle: &Cycle) -> bool {
        match self {
            CycleTopic::Nav => cycle.nav.is_some(),
            CycleTopic::Truth => cycle.truth.is_some(),
            CycleTopic::Tracks => cycle.tracks.is_some(),
            CycleTopic::Guidance => cycle.guidance.is_some(),
            CycleTopic::Fin => cycle.fin.is_some(),
        }
    }

    /// Whether a dropped output of its publisher is this topic: a fault that drops the plant's
    /// output drops the obstacle truth, never the navigation state (the cycle's clock).
    const fn droppable(self) -> bool {
        !matches!(self, CycleTopic::Nav)
    }
}

/// Which records of the log say why cycles are missing.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Evidence {
    /// The process's own timing samples (their `skipped` counts or flags).
    pub timing: bool,
    /// The supervisor's events.
    pub events: bool,
}

impl Evidence {
    const TIMING: Evidence = Evidence {
        timing: true,
        events: false,
    };
    const EVENTS: Evidence = Evidence {
        timing: false,
        events: true,
    };

    fn or(self, other: Evidence) -> Evidence {
        Evidence {
            timing: self.timing || other.timing,
            events: self.events || other.events,
        }
    }

    /// Names the records, `timing` and `events` naming each kind.
    fn words(self, timing: &str, events: &str) -> String {
        let mut words = Vec::new();
        if self.timing {
            words.push(timing);
        }
        if self.events {
            words.push(events);
        }
        words.join(", ")
    }
}

/// What the supervisor's events say happened to a process.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Lifecycle {
    /// It answered nothing for its hang limit ([`event_kind::PROCESS_HUNG`]).
    Hung,
    /// It died, or the run went on without it ([`event_kind::PROCESS_EXITED`]).
    Exited,
    /// The file of the killed logger was recovered ([`event_kind::LOG_RECOVERED`]).
    LogRecovered,
    /// It was started again ([`event_kind::PROCESS_RESTARTED`]).
    Restarted,
}

impl Lifecycle {
    fn of(kind: u32) -> Option<Lifecycle> {
        Some(match kind {
            event_kind::PROCESS_HUNG => Lifecycle::Hung,
            event_kind::PROCESS_EXITED => Lifecycle::Exited,
            event_kind::LOG_RECOVERED => Lifecycle::LogRecovered,
            event_kind::PROCESS_RESTARTED => Lifecycle::Restarted,
            _ => return None,
        })
    }

    fn word(self) -> &'static str {
        match self {
            Lifecycle::Hung => "hung",
            Lifecycle::Exited => "exited",
            Lifecycle::LogRecovered => "log recovered",
            Lifecycle::Restarted => "restarted",
        }
    }
}

/// Why the log lacks a range of cycles of a topic.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum GapReason {
    /// The log holds the cycles' samples, but they failed validation and were left out.
    Refused,
    /// The publisher computed the cycles and did not publish its output (an injected fault).
    Dropped {
        process: ProcessKind,
        evidence: Evidence,
    },
    /// The publisher went past the cycles without computing them (a late real-time stage goes
    /// on with the newest input). From its timing samples' `skipped` counts, or its
    /// deadline-miss events: one that says it skipped them, or, for a stage, the event that
    /// sums its misses beyond the rate of single events over a span holding them.
    Skipped {
        process: ProcessKind,
        evidence: Evidence,
    },
    /// The logger never received the cycles' navigation states (its timing samples' `skipped`
    /// counts, or its deadline-miss events that say it skipped them).
    NotReceived { evidence: Evidence },
    /// The publisher published samples of the topic that failed validation next to the cycles
    /// (within [`EVENT_REACH_S`] after its [`event_kind::INVALID_OUTPUT`] event, or that and
    /// [`INVALID_REPORT_S`] before it); readers drop such samples, so the logger never wrote them.
    Invalid { process: ProcessKind },
    /// A process the topic depends on (its publisher, the plant that clocks every cycle, or the
    /// logger that writes it) hung, exited, had its log recovered or was restarted next to the
    /// cycles (within [`EVENT_REACH_S`], or the hang limit before a hang), as the supervisor's
    /// events say; `events` in [`Lifecycle`] order.
    Down {
        process: ProcessKind,
        events: Vec<Lifecycle>,
    },
    /// The cycles reach the last one of the run, and begin at most [`EVENT_REACH_S`] before the
    /// supervisor's event of the run's end: the run ended before they were logged.
    RunEnded,
    /// Nothing in the log explains them.
    Unexplained,
}

/// Inclusive range of cycles a topic lacks, with its reason.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MissingRange {
    pub first: u64,
    pub last: u64,
    pub reason: GapReason,
}

impl MissingRange {
    /// How many cycles the range holds.
    pub fn cycles(&self) -> u64 {
        self.last - self.first + 1
    }
}

impl std::fmt::Display for MissingRange {
    /// `952 (planner skipped it; its timing, deadline events)`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} ({})",
            self.span(),
            self.reason.describe(self.cycles() > 1)
        )
    }
}

impl MissingRange {
    /// `952`, or `1200-1201`.
    fn span(&self) -> String {
        if self.first == self.last {
            self.first.to_string()
        } else {
            format!("{}-{}", self.first, self.last)
        }
    }
}

impl GapReason {
    /// The reason in words, of one cycle or of `several`.
    pub fn describe(&self, several: bool) -> String {
        let it = if several { "them" } else { "it" };
        match self {
            GapReason::Refused => "logged but refused by validation".to_string(),
            GapReason::Dropped { process, evidence } => format!(
                "{} dropped {it}; {}",
                process.name(),
                evidence.words("its timing", "drop event")
            ),
            GapReason::Skipped { process, evidence } => format!(
                "{} skipped {it}; {}",
                process.name(),
                evidence.words("its timing", "deadline events")
            ),
            GapReason::NotReceived { evidence } => format!(
                "the logger never received {it}; {}",
                evidence.words("its timing", "deadline events")
            ),
            GapReason::Invalid { process } => {
                format!(
                    "{} published {it} invalid; supervisor events",
                    process.name()
                )
            }
            GapReason::Down { process, events } => {
                let words: Vec<&str> = events.iter().map(|e| e.word()).collect();
                format!("{} {}; supervisor events", process.name(), words.join(", "))
            }
            GapReason::RunEnded => "the run ended first; its end event".to_string(),
            GapReason::Unexplained => "unexplained".to_string(),
        }
    }
}

/// The cycles one topic lacks.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TopicGap {
    pub topic: CycleTopic,
    /// In cycle order; neighbours differ in reason.
    pub ranges: Vec<MissingRange>,
}

impl TopicGap {
    /// How many cycles the topic lacks.
    pub fn cycles(&self) -> u64 {
        self.ranges.iter().map(MissingRange::cycles).sum()
    }
}

impl std::fmt::Display for TopicGap {
    /// The ranges, neighbours of one reason under one statement of it: `41, 43-44 (planner
    /// skipped them; its timing), 120-122 (planner exited, restarted; supervisor events)`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let mut groups: Vec<&[MissingRange]> = Vec::new();
        let mut rest = self.ranges.as_slice();
        while let Some(head) = rest.first() {
            let n = rest
                .iter()
                .position(|r| r.reason != head.reason)
                .unwrap_or(rest.len());
            let (group, tail) = rest.split_at(n);
            groups.push(group);
            rest = tail;
        }
        for (i, group) in groups.iter().enumerate() {
            if i > 0 {
                f.write_str(", ")?;
            }
            let spans: Vec<String> = group.iter().map(MissingRange::span).collect();
            let several = group.len() > 1 || group.iter().any(|r| r.cycles() > 1);
            if let Some(head) = group.first() {
                write!(
                    f,
                    "{} ({})",
                    spans.join(", "),
                    head.reason.describe(several)
                )?;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::clues::skip_last;
    use super::*;
    use crate::tests::run_of;
    use auv_analysis::timing::{Miss, MissBatch};
    use ipc_types::{timing_flags, Header, StageTiming, SupervisorEvent};
    use CycleTopic::{Fin, Guidance as Guid, Nav, Tracks, Truth};
    use ProcessKind::{Autopilot, Logger, Planner, Plant, Sonar};

    /// A timing sample of `process` at `cycle` with a `skipped` count and flags.
    fn timing(process: ProcessKind, cycle: u64, skipped: u32, flags: u32) -> StageTiming {
        StageTiming {
            header: Header::new(cycle, 0.0),
            process: process as u32,
            flags,
            skipped,
            ..StageTiming::default()
        }
    }

    /// A supervisor event of `kind` about `process`, stamped with `cycle`.
    fn event(
        kind: u32,
        process: ProcessKind,
        cycle: u64,
        value: f64,
        text: &str,
    ) -> SupervisorEvent {
        SupervisorEvent::new(Header::new(cycle, 0.0), kind, process, value, text)
    }

    /// The deadline-miss event the supervisor publishes for a stage that skipped `n` cycles
    /// from `cycle` on (its own text).
    fn skip_event(process: ProcessKind, cycle: u64, n: u64) -> SupervisorEvent {
        let miss = Miss {
            cycle,
            process,
            end_to_end: false,
            took_ns: None,
            budget_ns: 1_000_000,
            skipped: n,
        };
        event(
            event_kind::DEADLINE_MISS,
            process,
            cycle,
            1e-3,
            &miss.to_string(),
        )
    }

    /// What [`check`] is given: cycles 0 to `last`, less those each topic lacks.
    struct Case<'a> {
        last: u64,
        lacks: &'a [(CycleTopic, &'a [u64])],
        timings: Vec<StageTiming>,
        events: Vec<SupervisorEvent>,
        refused: &'a [(CycleTopic, &'a [u64])],
    }

    impl Case<'_> {
        fn new(last: u64) -> Self {
            Case {
                last,
                lacks: &[],
                timings: Vec::new(),
                events: Vec::new(),
                refused: &[],
            }
        }
    }

    /// A missing range: first and last cycle, reason.
    type Range = (u64, u64, GapReason);

    /// Builds the run of `case` (the unit launch file: 2 Hz, so [`EVENT_REACH_S`] is 2 cycles)
    /// and checks its missing cycles, topic by topic.
    fn check(case: Case, expect: &[(CycleTopic, &[Range])]) {
        let lacks = |t: CycleTopic, k: u64| {
            case.lacks
                .iter()
                .any(|(topic, ks)| *topic == t && ks.contains(&k))
        };
        let cycles = (0..=case.last)
            .map(|k| Cycle {
                nav: (!lacks(Nav, k)).then(Default::default),
                truth: (!lacks(Truth, k)).then(Default::default),
                tracks: (!lacks(Tracks, k)).then(Default::default),
                guidance: (!lacks(Guid, k)).then(Default::default),
                fin: (!lacks(Fin, k)).then(Default::default),
            })
            .collect();
        let mut run = run_of(cycles);
        run.timings = case.timings;
        run.events = case.events;
        for (topic, ks) in case.refused {
            run.refused_cycles
                .insert(topic.name().to_string(), ks.iter().copied().collect());
        }
        let got: Vec<(CycleTopic, Vec<Range>)> = run
            .missing()
            .into_iter()
            .map(|g| {
                let ranges = g
                    .ranges
                    .into_iter()
                    .map(|r| (r.first, r.last, r.reason))
                    .collect();
                (g.topic, ranges)
            })
            .collect();
        let expect: Vec<(CycleTopic, Vec<Range>)> = expect
            .iter()
            .map(|(t, ranges)| (*t, ranges.to_vec()))
            .collect();
        assert_eq!(got, expect);
    }

    const TIMING: Evidence = Evidence::TIMING;
    const EVENTS: Evidence = Evidence::EVENTS;
    const BOTH: Evidence = Evidence {
        timing: true,
        events: true,
    };

    #[test]
    fn a_complete_log_lacks_nothing() {
        check(Case::new(30), &[]);
        // Evidence without a gap explains nothing.
        check(
            Case {
                timings: vec![timing(Planner, 12, 2, 0)],
                events: vec![skip_event(Planner, 10, 2)],
                ..Case::new(30)
            },
            &[],
        );
    }

    #[test]
    fn skipped_cycles_are_explained_by_the_stages_timing_and_deadline_events() {
        // The planner skipped 10 and 11 (it says so at 12) and 20 (its event alone; the
        // timing sample is lost); the autopilot, with no guidance, skipped 10 too.
        check(
            Case {
                lacks: &[(Guid, &[10, 11, 20]), (Fin, &[10])],
                timings: vec![timing(Planner, 12, 2, 0), timing(Autopilot, 11, 1, 0)],
                events: vec![skip_event(Planner, 10, 2), skip_event(Planner, 20, 1)],
                ..Case::new(30)
            },
            &[
                (
                    Guid,
                    &[
                        (
                            10,
                            11,
                            GapReason::Skipped {
                                process: Planner,
                                evidence: BOTH,
                            },
                        ),
                        (
                            20,
                            20,
                            GapReason::Skipped {
                                process: Planner,
                                evidence: EVENTS,
                            },
                        ),
                    ],
                ),
                (
                    Fin,
                    &[(
                        10,
                        10,
                        GapReason::Skipped {
                            process: Autopilot,
                            evidence: TIMING,
                        },
                    )],
                ),
            ],
        );
        // Misses beyond the rate come as one event over a span: a stage's counts, the
        // logger's not (they may be slow writes).
        let batch = |process| {
            let batch = MissBatch {
                process,
                first_cycle: 5,
                last_cycle: 9,
                cycles: 5,
                worst_ns: None,
                per_second: 50,
            };
            event(
                event_kind::DEADLINE_MISS,
                process,
                5,
                0.0,
                &batch.to_string(),
            )
        };
        check(
            Case {
                lacks: &[(Tracks, &[7]), (Nav, &[8])],
                events: vec![batch(Sonar), batch(Logger)],
                ..Case::new(30)
            },
            &[
                (Nav, &[(8, 8, GapReason::Unexplained)]),
                (
                    Tracks,
                    &[(
                        7,
                        7,
                        GapReason::Skipped {
                            process: Sonar,
                            evidence: EVENTS,
                        },
                    )],
                ),
            ],
        );
    }

    #[test]
    fn a_dropped_output_is_explained_by_its_flag_and_event() {
        let dropped = |p, k| timing(p, k, 0, timing_flags::OUTPUT_DROPPED);
        check(
            Case {
                lacks: &[(Tracks, &[4, 5, 6]), (Truth, &[9])],
                timings: vec![dropped(Sonar, 4), dropped(Sonar, 5), dropped(Sonar, 6)],
                events: vec![
                    event(
                        event_kind::OUTPUT_DROPPED,
                        Sonar,
                        3,
                        4.0,
                        "sonar dropped its output from cycle 4",
                    ),
                    event(
                        event_kind::OUTPUT_DROPPED,
                        Plant,
                        9,
                        9.0,
                        "plant dropped its output from cycle 9",
                    ),
                ],
                ..Case::new(30)
            },
            &[
                (
                    Truth,
                    &[(
                        9,
                        9,
                        GapReason::Dropped {
                            process: Plant,
                            evidence: EVENTS,
                        },
                    )],
                ),
                (
                    Tracks,
                    &[(
                        4,
                        6,
                        GapReason::Dropped {
                            process: Sonar,
                            evidence: BOTH,
                        },
                    )],
                ),
            ],
        );
        // The plant's drop is of the truth: a missing navigation state of that cycle is not.
        check(
            Case {
                lacks: &[(Nav, &[9]), (Truth, &[9])],
                timings: vec![dropped(Plant, 9)],
                ..Case::new(30)
            },
            &[
                (Nav, &[(9, 9, GapReason::Unexplained)]),
                (
                    Truth,
                    &[(
                        9,
                        9,
                        GapReason::Dropped {
                            process: Plant,
                            evidence: TIMING,
                        },
                    )],
                ),
            ],
        );
    }

    #[test]
    fn a_restart_gap_is_explained_by_the_publishers_lifecycle_events() {
        let sonar_down = || {
            vec![
                event(
                    event_kind::PROCESS_EXITED,
                    Sonar,
                    10,
                    0.0,
                    "sonar died (killed by signal 9)",
                ),
                event(
                    event_kind::PROCESS_RESTARTED,
                    Sonar,
                    10,
                    1.0,
                    "sonar restarted (1 of 3; 1 dead node(s) cleaned up)",
                ),
            ]
        };
        // Real time: the new sonar joins several cycles after the supervisor's stamp.
        check(
            Case {
                lacks: &[(Tracks, &[11, 12, 13, 14, 15, 16])],
                events: sonar_down(),
                ..Case::new(30)
            },
            &[(
                Tracks,
                &[(
                    11,
                    16,
                    GapReason::Down {
                        process: Sonar,
                        events: vec![Lifecycle::Exited, Lifecycle::Restarted],
                    },
                )],
            )],
        );
        // A gap beyond the events' reach is not theirs.
        check(
            Case {
                lacks: &[(Tracks, &[11]), (Guid, &[25])],
                events: sonar_down(),
                ..Case::new(30)
            },
            &[
                (
                    Tracks,
                    &[(
                        11,
                        11,
                        GapReason::Down {
                            process: Sonar,
                            events: vec![Lifecycle::Exited, Lifecycle::Restarted],
                        },
                    )],
                ),
                (Guid, &[(25, 25, GapReason::Unexplained)]),
            ],
        );
        // A hang is noticed its limit (3 s: 6 cycles) after the planner last answered; a
        // killed logger's unflushed cycles precede its exit, and every topic lacks them.
        check(
            Case {
                lacks: &[
                    (Guid, &[14, 15, 16, 17, 18, 19, 20]),
                    (Nav, &[0, 1, 2]),
                    (Truth, &[0, 1, 2]),
                    (Tracks, &[0, 1, 2]),
                    (Fin, &[0, 1, 2]),
                ],
                events: vec![
                    event(
                        event_kind::PROCESS_HUNG,
                        Planner,
                        22,
                        3.0,
                        "planner answered nothing for 3000 ms",
                    ),
                    event(event_kind::PROCESS_EXITED, Logger, 4, 0.0, "logger died"),
                    event(event_kind::LOG_RECOVERED, Logger, 4, 0.0, "recovered"),
                ],
                ..Case::new(30)
            },
            &[
                (
                    Nav,
                    &[(
                        0,
                        2,
                        GapReason::Down {
                            process: Logger,
                            events: vec![Lifecycle::Exited, Lifecycle::LogRecovered],
                        },
                    )],
                ),
                (
                    Truth,
                    &[(
                        0,
                        2,
                        GapReason::Down {
                            process: Logger,
                            events: vec![Lifecycle::Exited, Lifecycle::LogRecovered],
                        },
                    )],
                ),
                (
                    Tracks,
                    &[(
                        0,
                        2,
                        GapReason::Down {
                            process: Logger,
                            events: vec![Lifecycle::Exited, Lifecycle::LogRecovered],
                        },
                    )],
                ),
                (
                    Guid,
                    &[(
                        14,
                        20,
                        GapReason::Down {
                            process: Planner,
                            events: vec![Lifecycle::Hung],
                        },
                    )],
                ),
                (
                    Fin,
                    &[(
                        0,
                        2,
                        GapReason::Down {
                            process: Logger,
                            events: vec![Lifecycle::Exited, Lifecycle::LogRecovered],
                        },
                    )],
                ),
            ],
        );
    }

    #[test]
    fn an_unexplained_gap_is_reported_and_one_topic_alone_may_lack_cycles() {
        // Nothing says why: still reported, on that topic alone.
        check(
            Case {
                lacks: &[(Guid, &[3, 4, 7])],
                ..Case::new(30)
            },
            &[(
                Guid,
                &[
                    (3, 4, GapReason::Unexplained),
                    (7, 7, GapReason::Unexplained),
                ],
            )],
        );
        // A gap partly explained: the rest of it stays unexplained, and a gap at the end with
        // no end event too.
        check(
            Case {
                lacks: &[(Guid, &[10, 11, 12]), (Fin, &[29, 30])],
                timings: vec![timing(Planner, 12, 1, 0)],
                ..Case::new(30)
            },
            &[
                (
                    Guid,
                    &[
                        (10, 10, GapReason::Unexplained),
                        (
                            11,
                            11,
                            GapReason::Skipped {
                                process: Planner,
                                evidence: TIMING,
                            },
                        ),
                        (12, 12, GapReason::Unexplained),
                    ],
                ),
                (Fin, &[(29, 30, GapReason::Unexplained)]),
            ],
        );
    }

    #[test]
    fn refused_samples_lost_navigation_and_the_runs_end_are_reasons_too() {
        check(
            Case {
                lacks: &[(Guid, &[6]), (Nav, &[15, 16]), (Fin, &[30])],
                refused: &[(Guid, &[6])],
                timings: vec![timing(Logger, 17, 2, 0)],
                events: vec![event(
                    event_kind::RUN_INTERRUPTED,
                    ProcessKind::Supervisor,
                    30,
                    0.0,
                    "stopped by a signal",
                )],
                ..Case::new(30)
            },
            &[
                (
                    Nav,
                    &[(15, 16, GapReason::NotReceived { evidence: TIMING })],
                ),
                (Guid, &[(6, 6, GapReason::Refused)]),
                (Fin, &[(30, 30, GapReason::RunEnded)]),
            ],
        );
    }

    #[test]
    fn invalid_samples_are_explained_by_the_publishers_events_on_their_topic() {
        let invalid = |p: ProcessKind, cycle, n: u32, topic: CycleTopic| {
            let text = format!(
                "{} published {n} invalid sample(s) on {}",
                p.name(),
                topic.name()
            );
            event(event_kind::INVALID_OUTPUT, p, cycle, f64::from(n), &text)
        };
        check(
            Case {
                lacks: &[(Fin, &[10, 11, 12, 13]), (Nav, &[20]), (Truth, &[20])],
                events: vec![
                    // The first at once, the rest gathered for a second (2 cycles).
                    invalid(Autopilot, 10, 1, Fin),
                    invalid(Autopilot, 16, 3, Fin),
                    invalid(Plant, 20, 1, Truth),
                ],
                ..Case::new(30)
            },
            &[
                (Nav, &[(20, 20, GapReason::Unexplained)]),
                (Truth, &[(20, 20, GapReason::Invalid { process: Plant })]),
                (Fin, &[(10, 13, GapReason::Invalid { process: Autopilot })]),
            ],
        );
    }

    #[test]
    fn ranges_are_written_with_their_reasons() {
        let line = |first, last, reason| {
            MissingRange {
                first,
                last,
                reason,
            }
            .to_string()
        };
        assert_eq!(
            line(
                952,
                952,
                GapReason::Skipped {
                    process: Planner,
                    evidence: BOTH
                }
            ),
            "952 (planner skipped it; its timing, deadline events)"
        );
        assert_eq!(
            line(1200, 1201, GapReason::Unexplained),
            "1200-1201 (unexplained)"
        );
        assert_eq!(
            line(
                3,
                9,
                GapReason::Down {
                    process: Sonar,
                    events: vec![Lifecycle::Exited, Lifecycle::Restarted]
                }
            ),
            "3-9 (sonar exited, restarted; supervisor events)"
        );
        // Neighbours of one reason share its statement.
        let skipped = GapReason::Skipped {
            process: Planner,
            evidence: TIMING,
        };
        let range = |first, last, reason: &GapReason| MissingRange {
            first,
            last,
            reason: reason.clone(),
        };
        let gap = TopicGap {
            topic: Guid,
            ranges: vec![
                range(41, 41, &skipped),
                range(43, 44, &skipped),
                range(50, 50, &GapReason::Unexplained),
                range(60, 60, &skipped),
            ],
        };
        assert_eq!(
            gap.to_string(),
            "41, 43-44 (planner skipped them; its timing), 50 (unexplained), \
             60 (planner skipped it; its timing)"
        );
        assert_eq!(gap.cycles(), 5);
    }

    #[test]
    fn only_skip_texts_of_deadline_events_give_spans() {
        let slow = Miss {
            cycle: 4,
            process: Planner,
            end_to_end: false,
            took_ns: Some(2_000_000),
            budget_ns: 1_000_000,
            skipped: 0,
        };
        let e = |m: &Miss| {
            event(
                event_kind::DEADLINE_MISS,
                Planner,
                m.cycle,
                0.0,
                &m.to_string(),
            )
        };
        assert_eq!(skip_last(&e(&slow), true), None);
        assert_eq!(skip_last(&skip_event(Planner, 4, 3), false), Some(6));
        for garbled in [
            "cycle 4: planner skipped 1 cycle(s) (4 to x): no output",
            "cycle 4: planner skipped 1 cycle(s) (4 to 3): no output",
            "cycles 4 to: planner missed 2 more deadline(s)",
        ] {
            let e = event(event_kind::DEADLINE_MISS, Planner, 4, 0.0, garbled);
            assert_eq!(skip_last(&e, true), None, "{garbled}");
        }
    }
}
