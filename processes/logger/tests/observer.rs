//! The logger process's decisions without its topics or clock: the flush schedule, the
//! one-sample-per-cycle filter, its own timing samples and the log line of an event. One
//! `check` helper per decision, each fed a table.

use auv_logger::foxglove::LogLevel;
use auv_logger::observer::{event_line, interval_ns, CycleFilter, FlushSchedule, OwnTiming};
use ipc_types::{event_kind, Header, ProcessKind, SupervisorEvent};
use std::time::Duration;

const MS: u64 = 1_000_000;

/// Feeds (now ms, newest navigation sim time ms) and compares whether each flushes.
fn check_flushes(name: &str, wall_ms: u64, sim_ms: u64, steps: &[(u64, Option<u64>, bool)]) {
    let mut schedule = FlushSchedule::new(wall_ms * MS, sim_ms * MS, 0);
    for (now, nav, flushes) in steps {
        assert_eq!(
            schedule.due(now * MS, nav.map(|t| t * MS)),
            *flushes,
            "{name}: at {now} ms, nav {nav:?}"
        );
    }
}

#[test]
fn a_chunk_closes_after_a_second_of_wall_time_or_of_simulation_time() {
    check_flushes(
        "wall clock",
        1_000,
        1_000,
        &[
            (500, Some(10), false),
            (999, None, false),
            (1_000, None, true),
            (1_500, Some(20), false),
            (2_000, None, true),
        ],
    );
    // Lockstep: simulation time runs far ahead of the wall clock.
    check_flushes(
        "simulation time",
        1_000,
        1_000,
        &[
            (1, Some(400), false),
            (2, Some(999), false),
            (3, Some(1_000), true),
            (4, Some(1_500), false),
            // Not newer: nothing more to flush for.
            (5, Some(1_200), false),
            (6, Some(2_000), true),
        ],
    );
    let schedule = FlushSchedule::new(1_000 * MS, 1_000 * MS, 0);
    assert_eq!(schedule.until_due(250 * MS), Duration::from_millis(750));
    assert_eq!(schedule.until_due(5_000 * MS), Duration::from_nanos(1));
}

#[test]
fn an_interval_must_be_positive_and_finite() {
    assert_eq!(interval_ns("flush_interval_s", 0.5), Ok(500 * MS));
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let error = interval_ns("flush_interval_s", bad).expect_err("refused");
        assert_eq!(error.key, "flush_interval_s");
        assert!(error.to_string().contains("must be positive"), "{error}");
    }
}

#[test]
fn a_cycle_published_again_after_a_restart_is_written_once() {
    let mut filter = CycleFilter::default();
    let admitted: Vec<bool> = [0, 1, 2, 2, 1, 3, 5]
        .into_iter()
        .map(|c| filter.admit(c))
        .collect();
    assert_eq!(admitted, [true, true, true, false, false, true, true]);
}

/// A batch of navigation cycles written, received and sent (ns), the (cycle, skipped) of each
/// timing sample expected, and each sample's share of the batch's time, ns.
type Batch = (&'static [u64], u64, u64, &'static [(u64, u32)], u64);

#[test]
fn the_logger_s_own_timing_shares_a_batch_and_counts_cycles_it_never_received() {
    let header = |cycle: u64| Header {
        cycle,
        sim_time_s: cycle as f64 * 0.02,
        publish_ns: 1_000 + cycle,
    };
    let mut timing = OwnTiming::default();
    // (cycles of a batch, received, sent) -> (cycle, skipped) per sample, each exec_ns.
    let batches: &[Batch] = &[
        (&[0, 1], 10_000, 10_400, &[(0, 0), (1, 0)], 200),
        (&[4], 20_000, 20_100, &[(4, 2)], 100),
        (&[], 30_000, 30_100, &[], 0),
        (
            &[5, 6, 7, 8],
            40_000,
            40_400,
            &[(5, 0), (6, 0), (7, 0), (8, 0)],
            100,
        ),
    ];
    for (cycles, received, sent, expected, exec) in batches {
        let headers: Vec<Header> = cycles.iter().map(|c| header(*c)).collect();
        let samples = timing.samples(&headers, *received, *sent);
        let got: Vec<(u64, u32)> = samples
            .iter()
            .map(|s| (s.header.cycle, s.skipped))
            .collect();
        assert_eq!(&got, expected, "{cycles:?}");
        for s in &samples {
            assert_eq!(s.process, ProcessKind::Logger as u32);
            assert_eq!(s.exec_ns, *exec);
            assert_eq!(s.header.publish_ns, *sent);
            assert_eq!(s.input_published_ns, 1_000 + s.header.cycle);
            assert_eq!((s.input_received_ns, s.output_sent_ns), (*received, *sent));
            assert_eq!(s.header.sim_time_s, s.header.cycle as f64 * 0.02);
        }
    }
}

#[test]
fn an_event_becomes_a_log_line_of_its_severity_and_process() {
    let cases = [
        (
            event_kind::RUN_STARTED,
            Some(ProcessKind::Supervisor),
            LogLevel::Info,
            "supervisor",
        ),
        (
            event_kind::DEADLINE_MISS,
            Some(ProcessKind::Planner),
            LogLevel::Warning,
            "planner",
        ),
        (event_kind::PROCESS_EXITED, None, LogLevel::Error, "unknown"),
        (
            event_kind::RUN_ABORTED,
            Some(ProcessKind::Plant),
            LogLevel::Fatal,
            "plant",
        ),
    ];
    for (kind, process, level, name) in cases {
        let mut event = SupervisorEvent::new(
            Header::new(12, 0.24),
            kind,
            process.unwrap_or(ProcessKind::Plant),
            1.5,
            "it happened",
        );
        if process.is_none() {
            event.process = 99;
        }
        let line = event_line(&event, 2_500_000_000);
        assert_eq!(line.level, level, "{kind}");
        assert_eq!(line.name, name);
        assert_eq!(line.message, "cycle 12: it happened");
        assert_eq!((line.timestamp.sec, line.timestamp.nsec), (2, 500_000_000));
    }
}
