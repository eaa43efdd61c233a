use super::*;
use ipc_types::Header;

fn budgets() -> Budgets {
    let mut stage_ns = BTreeMap::new();
    for p in TIMED {
        stage_ns.insert(p, 1_000);
    }
    Budgets {
        end_to_end_ns: 5_000,
        stage_ns,
        period_ns: 20_000,
    }
}

fn timing(
    process: ProcessKind,
    cycle: u64,
    published: u64,
    received: u64,
    exec: u64,
) -> StageTiming {
    StageTiming {
        header: Header::new(cycle, 0.0),
        process: process as u32,
        input_published_ns: published,
        input_received_ns: received,
        output_sent_ns: received + exec,
        exec_ns: exec,
        ..StageTiming::default()
    }
}

/// Feeds (stage timings, nav publish stamps) and compares (stage misses, end-to-end misses,
/// end-to-end samples).
fn check(stages: &[StageTiming], navs: &[(u64, u64)], expected: (usize, u64, usize)) {
    let mut report = TimingReport::new(budgets());
    let mut stage_misses = 0;
    for t in stages {
        stage_misses += report
            .observe_stage(t)
            .iter()
            .filter(|m| !m.end_to_end)
            .count();
    }
    for (cycle, published) in navs {
        report.observe_nav(*cycle, *published);
    }
    report.restarted(ProcessKind::Sonar);
    let summary = report.summary();
    // What the supervisor writes (`<log>.timing.json`) reads back as the same summary, processes
    // by name.
    let json = serde_json::to_string(&summary).expect("serialises");
    let back: TimingSummary = serde_json::from_str(&json).expect("reads back");
    assert_eq!(back, summary, "{json}");
    assert!(json.contains("\"restarts\":{\"sonar\":1}"), "{json}");
    for s in &summary.stages {
        assert!(
            json.contains(&format!("\"process\":\"{}\"", s.process.name())),
            "{json}"
        );
    }
    assert_eq!(
        (
            stage_misses,
            summary.end_to_end_misses,
            summary.end_to_end.samples
        ),
        expected
    );
}

#[test]
fn misses_and_end_to_end() {
    use ProcessKind::*;
    // Within budgets: no miss; end to end 4 us.
    check(
        &[
            timing(Sonar, 0, 100, 200, 500),
            timing(Plant, 0, 3_000, 4_100, 100),
        ],
        &[(0, 100)],
        (0, 0, 1),
    );
    // A slow planner and a late fin command.
    check(
        &[
            timing(Planner, 0, 0, 10, 1_500),
            timing(Plant, 0, 3_000, 9_000, 100),
        ],
        &[(0, 100)],
        (1, 1, 1),
    );
    // Navigation stamps arriving first work the same.
    let mut report = TimingReport::new(budgets());
    assert!(report.observe_nav(7, 1_000).is_empty());
    let misses: Vec<Miss> = report
        .observe_stage(&timing(Plant, 7, 0, 7_000, 10))
        .into_iter()
        .filter(|m| m.end_to_end)
        .collect();
    assert_eq!(misses.len(), 1);
    assert!(misses[0].end_to_end && misses[0].took_ns == Some(6_000));
}

#[test]
fn the_cycles_a_stage_says_it_skipped_are_misses() {
    use ProcessKind::*;
    // (the planner's timing samples: (cycle, skipped before it); skipped in all; misses as
    // events: (first skipped cycle, count))
    for (samples, skipped, events) in [
        (&[(0u64, 0u32), (1, 0), (2, 0)][..], 0, &[][..]),
        (&[(0, 0), (1, 0), (3, 1), (4, 0)], 1, &[(2u64, 1u64)][..]),
        (&[(0, 0), (4, 3), (5, 0), (9, 3)], 6, &[(1, 3), (6, 3)]),
        // Samples lost on the way (cycles 2 and 3 never arrive) are no skip of the stage.
        (&[(0, 0), (1, 0), (4, 0)], 0, &[]),
    ] {
        let mut report = TimingReport::new(budgets());
        let mut seen = Vec::new();
        for (k, skipped) in samples {
            let t = StageTiming {
                skipped: *skipped,
                ..timing(Planner, *k, 0, 10, 100)
            };
            for m in report.observe_stage(&t) {
                assert!(!m.end_to_end && m.took_ns.is_none(), "{samples:?}: {m}");
                seen.push((m.cycle, m.skipped));
            }
        }
        assert_eq!(seen, events, "{samples:?}");
        let summary = report.summary();
        let planner = summary
            .stages
            .iter()
            .find(|s| s.process == ProcessKind::Planner)
            .expect("planner");
        assert_eq!(
            (planner.skipped, planner.misses),
            (skipped, skipped),
            "{samples:?}"
        );
        if skipped > 0 {
            assert!(summary.to_string().contains(" skipped"), "{summary}");
        }
    }
}

#[test]
fn stamps_that_lose_their_partner_do_not_pile_up() {
    use ProcessKind::*;
    let mut report = TimingReport::new(budgets());
    let mut paired = 0;
    for k in 0..3000u64 {
        let published = k * 20_000;
        // Every third plant timing and every fifth navigation stamp never arrive.
        if k % 5 != 0 {
            report.observe_nav(k, published);
        }
        if k % 3 != 0 {
            report.observe_stage(&timing(Plant, k, 0, published + 4_000, 10));
            paired += u64::from(k % 5 != 0);
        }
        let (navs, fins) = report.waiting();
        assert!(
            navs + fins <= 2,
            "cycle {k}: {navs} navigation and {fins} fin stamps wait"
        );
    }
    let summary = report.summary();
    assert_eq!(summary.end_to_end.samples as u64, paired);
    assert_eq!(summary.end_to_end.max_us, 4.0);
    assert!(report.end_to_end_ns().is_empty(), "not kept unless asked");
    let mut kept = TimingReport::new(budgets()).keeping_end_to_end();
    kept.observe_nav(1, 1_000);
    kept.observe_stage(&timing(Plant, 1, 0, 3_500, 10));
    assert_eq!(kept.end_to_end_ns(), [2_500]);
}

#[test]
fn percentiles() {
    let mut values: Vec<u64> = (1..=1000).map(|v| v * 1000).collect();
    let d = Distribution::of(&mut values);
    assert_eq!(
        (d.p50_us, d.p99_us, d.p999_us, d.max_us),
        (500.0, 990.0, 999.0, 1000.0)
    );
    assert_eq!(Distribution::of(&mut []).samples, 0);
}

/// Feeds misses `(process, cycle, skipped, at_ms)` to a limiter of `per_second` and
/// compares what it publishes, in order: `(process, first cycle, cycles)`, one cycle for a
/// single event.
fn check_events(
    per_second: u32,
    misses: &[(ProcessKind, u64, u64, u64)],
    expected: &[(ProcessKind, u64, u64)],
) {
    let mut limiter = MissEvents::new(per_second);
    let mut got = Vec::new();
    let mut seen = |events: Vec<MissEvent>| {
        for e in events {
            got.push(match e {
                MissEvent::One(m) => (m.process, m.cycle, 1),
                MissEvent::Many(b) => (b.process, b.first_cycle, b.cycles),
            });
        }
    };
    for &(process, cycle, skipped, at_ms) in misses {
        let miss = Miss {
            cycle,
            process,
            end_to_end: false,
            took_ns: Some(1_000),
            budget_ns: 500,
            skipped,
        };
        let now_ns = at_ms * 1_000_000;
        seen(limiter.due(now_ns));
        seen(limiter.admit(miss, now_ns).into_iter().collect());
    }
    seen(limiter.flush());
    assert_eq!(got, expected, "{misses:?}");
}

#[test]
fn miss_events_past_the_rate_go_out_as_one_per_second() {
    use ProcessKind::{Planner, Sonar};
    // Under the rate: each one.
    check_events(
        2,
        &[(Planner, 1, 0, 0), (Planner, 2, 0, 10)],
        &[(Planner, 1, 1), (Planner, 2, 1)],
    );
    // Past it: the rest of the second in one event, skipped cycles counted each; the
    // next second opens a new window with single events again.
    check_events(
        2,
        &[
            (Planner, 1, 0, 0),
            (Planner, 2, 0, 1),
            (Planner, 3, 0, 2),
            (Planner, 4, 5, 3),
            (Planner, 10, 0, 1_000),
            (Planner, 11, 0, 1_001),
            (Planner, 12, 0, 1_002),
        ],
        &[
            (Planner, 1, 1),
            (Planner, 2, 1),
            (Planner, 3, 6),
            (Planner, 10, 1),
            (Planner, 11, 1),
            (Planner, 12, 1),
        ],
    );
    // Each process has its own window.
    check_events(
        1,
        &[(Planner, 1, 0, 0), (Sonar, 1, 0, 0), (Planner, 2, 0, 1)],
        &[(Planner, 1, 1), (Sonar, 1, 1), (Planner, 2, 1)],
    );
}
