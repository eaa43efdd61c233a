//! The run's log as the logger process writes it (`Recorder`), without topics or a clock: what
//! each pass's samples leave in the file under which topic, each cycle once, the events with
//! their log lines, the logger's own timing per navigation state written, and the chunks the
//! flush schedule closes. One `check` helper fed a table of passes.

use auv_logger::{LogFile, LoggerProcessConfig, McapSink, Recorder, SinkOptions, LOG_TOPIC};
use ipc_types::{
    event_kind, Header, NavState, ObstacleTruth, ProcessKind, StageTiming, SupervisorEvent, Topic,
};
use std::collections::BTreeMap;
use std::io::Cursor;

const MS: u64 = 1_000_000;

/// A sample the process hands on, by its cycle.
#[derive(Clone, Copy)]
enum Sample {
    Nav(u64),
    Truth(u64),
    Timing(ProcessKind, u64),
    Event(u64),
}

/// One pass: its samples, when it received them and what the clock reads when the flush is
/// judged and when the pass is in the file (ms), and the cycles and skips of the logger's own
/// timing samples it must give.
struct Pass {
    samples: &'static [Sample],
    received_ms: u64,
    clock_ms: [u64; 2],
    own: &'static [(u64, u32)],
}

fn header(k: u64) -> Header {
    Header::new(k, k as f64 * 0.1)
}

fn config() -> LoggerProcessConfig {
    LoggerProcessConfig {
        path: "unused.mcap".into(),
        flush_interval_s: 1.0,
        flush_interval_sim_s: 1.0,
        scene: None,
        log_clock: Default::default(),
        metadata: BTreeMap::new(),
    }
}

/// Feeds `passes` to a recorder and compares the cycles logged per topic and the chunks.
fn check(name: &str, passes: &[Pass], expected: &[(&str, &[u64])], chunks: u32) {
    let sink = McapSink::new(Cursor::new(Vec::new()), SinkOptions::default()).expect("sink");
    let mut recorder = Recorder::new(sink, &config(), 0, 0).expect("recorder");
    let key = |r: &Recorder<_>, name: &str| r.key(name).expect("a channel");
    for (i, pass) in passes.iter().enumerate() {
        for sample in pass.samples {
            match *sample {
                Sample::Nav(k) => {
                    let nav = NavState {
                        header: header(k),
                        ..NavState::default()
                    };
                    let key = key(&recorder, NavState::NAME);
                    recorder.write(key, &nav)
                }
                Sample::Truth(k) => {
                    let truth = ObstacleTruth {
                        header: header(k),
                        ..ObstacleTruth::default()
                    };
                    let key = key(&recorder, ObstacleTruth::NAME);
                    recorder.write(key, &truth)
                }
                Sample::Timing(process, k) => {
                    let timing = StageTiming {
                        header: header(k),
                        process: process as u32,
                        ..StageTiming::default()
                    };
                    let key = key(&recorder, &StageTiming::service_name(process));
                    recorder.write(key, &timing)
                }
                Sample::Event(k) => {
                    let event = SupervisorEvent::new(
                        header(k),
                        event_kind::DEADLINE_MISS,
                        ProcessKind::Planner,
                        0.0,
                        "late",
                    );
                    let key = key(&recorder, SupervisorEvent::NAME);
                    recorder.write(key, &event)
                }
            }
            .expect("written");
        }
        let mut clock = pass.clock_ms.iter().map(|ms| ms * MS);
        let own = recorder
            .end_pass(pass.received_ms * MS, || {
                clock.next().expect("two readings")
            })
            .expect("pass");
        let got: Vec<(u64, u32)> = own.iter().map(|t| (t.header.cycle, t.skipped)).collect();
        assert_eq!(got, pass.own, "{name}: pass {i}");
        assert!(own.iter().all(|t| t.process == ProcessKind::Logger as u32));
    }
    assert!(recorder
        .key(&StageTiming::service_name(ProcessKind::Logger))
        .is_err());
    let (summary, cursor) = recorder.finish_into_inner().expect("finished");
    assert_eq!(summary.chunk_count, chunks, "{name}: chunks");
    let mut logged: BTreeMap<String, Vec<u64>> = BTreeMap::new();
    for message in LogFile::from_bytes(cursor.into_inner())
        .messages()
        .expect("read")
    {
        let cycle = message.json["header"]["cycle"].as_u64();
        logged
            .entry(message.topic)
            .or_default()
            .push(cycle.unwrap_or(u64::MAX));
    }
    let expected: BTreeMap<String, Vec<u64>> = expected
        .iter()
        .map(|(topic, cycles)| (topic.to_string(), cycles.to_vec()))
        .collect();
    assert_eq!(logged, expected, "{name}");
}

#[test]
fn every_sample_is_logged_once_under_its_topic_with_the_loggers_own_timing() {
    let plant = StageTiming::service_name(ProcessKind::Plant);
    let logger = StageTiming::service_name(ProcessKind::Logger);
    check(
        "two passes",
        &[
            Pass {
                samples: &[
                    Sample::Nav(0),
                    Sample::Truth(0),
                    Sample::Timing(ProcessKind::Plant, 0),
                    Sample::Nav(1),
                ],
                received_ms: 10,
                clock_ms: [11, 12],
                own: &[(0, 0), (1, 0)],
            },
            Pass {
                // A restarted plant publishes cycle 1 again: logged once. Cycle 2 never came.
                samples: &[Sample::Nav(1), Sample::Nav(3), Sample::Event(3)],
                received_ms: 20,
                clock_ms: [21, 22],
                own: &[(3, 1)],
            },
        ],
        &[
            (NavState::NAME, &[0, 1, 3]),
            (ObstacleTruth::NAME, &[0]),
            (&plant, &[0]),
            (SupervisorEvent::NAME, &[3]),
            // The event's log line has no header.
            (LOG_TOPIC, &[u64::MAX]),
            (&logger, &[0, 1, 3]),
        ],
        1,
    );
}

#[test]
fn a_chunk_closes_after_a_second_of_wall_time_or_of_navigation_states() {
    check(
        "wall time",
        &[
            Pass {
                samples: &[Sample::Nav(0)],
                received_ms: 0,
                clock_ms: [500, 500],
                own: &[(0, 0)],
            },
            Pass {
                samples: &[Sample::Nav(1)],
                received_ms: 1_000,
                clock_ms: [1_000, 1_000],
                own: &[(1, 0)],
            },
            Pass {
                samples: &[Sample::Nav(2)],
                received_ms: 1_100,
                clock_ms: [1_100, 1_100],
                own: &[(2, 0)],
            },
        ],
        &[
            (NavState::NAME, &[0, 1, 2]),
            (&StageTiming::service_name(ProcessKind::Logger), &[0, 1, 2]),
        ],
        2,
    );
    // Ten cycles of 0.1 s: a second of simulation time, however little wall time passed.
    check(
        "simulation time",
        &[
            Pass {
                samples: &[Sample::Nav(0), Sample::Nav(9)],
                received_ms: 0,
                clock_ms: [1, 1],
                own: &[(0, 0), (9, 8)],
            },
            Pass {
                samples: &[Sample::Truth(10), Sample::Nav(10)],
                received_ms: 2,
                clock_ms: [3, 3],
                own: &[(10, 0)],
            },
            Pass {
                // Another topic's newer sample claims no flush.
                samples: &[Sample::Truth(30)],
                received_ms: 4,
                clock_ms: [5, 5],
                own: &[],
            },
        ],
        &[
            (NavState::NAME, &[0, 9, 10]),
            (ObstacleTruth::NAME, &[10, 30]),
            (&StageTiming::service_name(ProcessKind::Logger), &[0, 9, 10]),
        ],
        2,
    );
}
