//! The cycle loop of a run's clock: the process that opens each cycle, waits for the command
//! that closes it and advances ([`run_clock`]), its decisions the pure [`ClockCycles`].

use crate::clock::monotonic_ns;
use crate::error::RuntimeError;
use crate::node::Node;
use crate::stage::Control;
use crate::wait::sleep_until;
use crate::wait::{wait_any, wait_any_until, WaitOutcome, Wakeable};
use crate::FaultEffect;
use ipc_types::{end_reason, timing_flags, Header, RunControl, StageTiming, Topic};

/// How a clock paces its cycles.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ClockPace {
    /// A cycle opens as soon as the one before has its command, however long that takes.
    Lockstep,
    /// Cycle `k` opens at its tick, `k - first` periods after the first cycle this process
    /// opened (absolute times of CLOCK_MONOTONIC, so the ticks do not drift), and waits for its
    /// command until `deadline_ns` after its tick.
    RealTime { period_ns: u64, deadline_ns: u64 },
}

/// How a cycle of the clock ended: its timing sample's header, `end_reason` and `flags`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CycleEnd {
    pub header: Header,
    /// One of `ipc_types::end_reason`: `NONE` while the run goes on.
    pub end_reason: u32,
    /// `ipc_types::timing_flags` of the cycle (a missed command, for example).
    pub flags: u32,
}

/// The part of a run's clock that is its own: what it publishes when a cycle opens, how a
/// command closes a cycle, the safe state. [`run_clock`] does the rest.
pub trait ClockStage<C: Topic> {
    type Error: From<RuntimeError>;
    /// The cycle the clock opens first (0, or where a restarted clock resumes).
    fn first_cycle(&self) -> u64;
    /// One past the last cycle of the run.
    fn end_cycle(&self) -> u64;
    /// Publishes the samples that open cycle `k`, spoilt by the cycle's injected `fault` if it
    /// has one; returns the timing flags that say so ([`crate::apply_fault`]).
    fn publish(&mut self, k: u64, fault: Option<FaultEffect>) -> Result<u32, Self::Error>;
    /// Closes cycle `k` with its command (`None`: it missed its deadline, was refused or its
    /// producer dropped it) and advances to the next.
    fn advance(&mut self, k: u64, command: Option<&C>) -> Result<CycleEnd, Self::Error>;
    /// Aborts the run in cycle `k`: goes to the safe state and publishes what it leaves;
    /// returns the timing sample that ends the run.
    fn safe_state(&mut self, k: u64) -> Result<StageTiming, Self::Error>;
    /// Connects the stage's publishers to processes that joined late.
    fn reconnect(&self) -> Result<(), Self::Error>;
}

/// Runs a run's clock, `stage` closing each cycle with command `C`, until SIGTERM or SIGINT.
///
/// Cycle `k` opens once the supervisor's [`RunControl`] lets it (started, and not held before
/// `k`); the stage publishes it, and the clock waits for the command of `k` (in real time at
/// most until the deadline, see [`ClockPace`]). A command refused by validation or dropped by
/// its producer (its timing sample says so) closes the cycle without it. An abort puts the
/// stage in its safe state. After every cycle the clock publishes its [`StageTiming`]; once a
/// cycle ends the run (or the last cycle is done), it stays, connecting its publishers to late
/// joiners, until it is told to stop. The decisions are [`ClockCycles`]'.
pub fn run_clock<C: Topic, S: ClockStage<C>>(
    node: &Node,
    pace: ClockPace,
    stage: &mut S,
) -> Result<(), S::Error> {
    let timing = node.publisher::<StageTiming>()?;
    let mut control = Control::open(node)?;
    let mut commands = node.subscriber::<C>()?;
    // The command's producer announces in its timing when it dropped a command.
    let producer = match C::PUBLISHER {
        ipc_types::Publisher::One(p) => p,
        ipc_types::Publisher::EachChild => node.process(),
    };
    let mut producer_timing = node.subscriber_of::<StageTiming>(producer)?;
    let mut dropped: Option<u64> = None;
    let mut cycles = ClockCycles::new(pace, stage.first_cycle(), stage.end_cycle());
    let mut fault_flags = 0;
    let mut timed_out = false;
    loop {
        // Past the deadline only the command is read again: the cycle closes, with it or not.
        if !timed_out {
            if control.refresh()? {
                stage.reconnect()?;
                timing.update_connections()?;
            }
            producer_timing.receive_each(|t| {
                if t.flags & timing_flags::OUTPUT_DROPPED != 0 {
                    dropped = Some(t.header.cycle);
                }
            })?;
        }
        commands.refresh()?;
        let inputs = ClockInputs {
            order: control.latest().copied(),
            command: commands.latest().map(|c| c.header().cycle),
            refused: commands.rejected_cycle(),
            dropped,
            timed_out,
        };
        timed_out = false;
        match cycles.next(&inputs, monotonic_ns()) {
            ClockStep::Publish { k, at_ns } => {
                if at_ns.is_some_and(|tick| !sleep_until(tick)) {
                    return Ok(());
                }
                fault_flags = stage.publish(k, node.settings().fault_at(k))?;
            }
            ClockStep::Advance { k, command } => {
                let command = commands.latest().copied().filter(|_| command);
                let received = command.map_or(0, |_| monotonic_ns());
                let started = monotonic_ns();
                let end = stage.advance(k, command.as_ref())?;
                let done = monotonic_ns();
                timing.publish_timing(&StageTiming {
                    header: end.header,
                    process: node.process() as u32,
                    end_reason: end.end_reason,
                    input_received_ns: received,
                    output_sent_ns: done,
                    exec_ns: done.saturating_sub(started),
                    input_published_ns: command.map_or(0, |c| c.header().publish_ns),
                    flags: end.flags | fault_flags,
                    ..StageTiming::default()
                })?;
                if end.end_reason != end_reason::NONE {
                    cycles.end_run();
                }
            }
            ClockStep::SafeState { k } => timing.publish_timing(&stage.safe_state(k)?)?,
            ClockStep::Wait { on, until_ns } => {
                let outcome = match on {
                    ClockWait::Orders => wait_any(&[control.input()], None)?,
                    ClockWait::Command => {
                        let inputs: [&dyn Wakeable; 3] =
                            [&commands, control.input(), &producer_timing];
                        match until_ns {
                            None => wait_any(&inputs, None)?,
                            Some(deadline) => wait_any_until(&inputs, deadline)?,
                        }
                    }
                };
                match outcome {
                    WaitOutcome::Stop => return Ok(()),
                    WaitOutcome::Timeout => timed_out = true,
                    WaitOutcome::Woken => {}
                }
            }
        }
    }
}

/// What a clock knows when it decides: the supervisor's newest order and what it received of
/// the commands.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ClockInputs {
    /// The newest order of the supervisor.
    pub order: Option<RunControl>,
    /// The cycle of the newest valid command.
    pub command: Option<u64>,
    /// The cycle of the newest command validation refused.
    pub refused: Option<u64>,
    /// The newest cycle whose command its producer said it dropped.
    pub dropped: Option<u64>,
    /// The wait before this decision ended at its deadline.
    pub timed_out: bool,
}

/// What a clock does next.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ClockStep {
    /// Open cycle `k`: publish its samples, in real time at its tick `at_ns` (ns of
    /// CLOCK_MONOTONIC: sleep until then first).
    Publish { k: u64, at_ns: Option<u64> },
    /// Close cycle `k` with the newest command, which is `k`'s, when `command`; without a
    /// command otherwise.
    Advance { k: u64, command: bool },
    /// The run is aborted in cycle `k`: go to the safe state.
    SafeState { k: u64 },
    /// Sleep until one of `on` wakes the clock, a stop, or `until_ns` (ns of CLOCK_MONOTONIC;
    /// `None`: no deadline).
    Wait {
        on: ClockWait,
        until_ns: Option<u64>,
    },
}

/// The inputs a waiting clock sleeps on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ClockWait {
    /// The supervisor's orders alone: before a cycle opens, and after the run.
    Orders,
    /// The command, its producer's timing and the orders: while a cycle is open.
    Command,
}

/// Where a clock stands.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Phase {
    /// Waiting for the order that lets cycle `k` open.
    Order(u64),
    /// Cycle `k` is open, waiting for its command until `deadline_ns`.
    Open { k: u64, deadline_ns: Option<u64> },
    /// The run is over: wait for the stop.
    Over,
}

/// The decisions of [`run_clock`], cycle by cycle, without its topics or its clock.
///
/// Cycle `k` opens once the newest order is started and lets the run go to `k`
/// (`run_until_cycle`), or ends in the safe state when it is aborted. An open cycle closes with
/// its command as soon as that is there, without it when the command was refused or dropped
/// or the wait passed its deadline (a command there by then is still taken), and goes to the
/// safe state when an abort comes first. In real time the first cycle opens at once and every
/// later one a period after the one before, with its deadline after its tick.
#[derive(Debug, Clone, PartialEq)]
pub struct ClockCycles {
    pace: ClockPace,
    first: u64,
    end: u64,
    phase: Phase,
    /// When the first cycle opened, ns of CLOCK_MONOTONIC (real time).
    start_ns: Option<u64>,
}

impl ClockCycles {
    /// A clock of `pace` that opens cycles `first` up to `end` (exclusive).
    pub fn new(pace: ClockPace, first: u64, end: u64) -> ClockCycles {
        ClockCycles {
            pace,
            first,
            end,
            phase: if first < end {
                Phase::Order(first)
            } else {
                Phase::Over
            },
            start_ns: None,
        }
    }

    /// What to do at `now_ns` with `inputs`.
    pub fn next(&mut self, inputs: &ClockInputs, now_ns: u64) -> ClockStep {
        let aborted = inputs.order.is_some_and(|c| c.aborted != 0);
        match self.phase {
            Phase::Order(k) => {
                let go = inputs
                    .order
                    .is_some_and(|c| c.started != 0 && c.run_until_cycle >= k);
                if aborted {
                    self.phase = Phase::Over;
                    return ClockStep::SafeState { k };
                }
                if !go {
                    return ClockStep::Wait {
                        on: ClockWait::Orders,
                        until_ns: None,
                    };
                }
                let (at_ns, deadline_ns) = match self.pace {
                    ClockPace::Lockstep => (None, None),
                    ClockPace::RealTime {
                        period_ns,
                        deadline_ns,
                    } => {
                        let periods = (k - self.first).saturating_mul(period_ns);
                        let start = *self
                            .start_ns
                            .get_or_insert_with(|| now_ns.saturating_sub(periods));
                        let tick = start.saturating_add(periods);
                        (Some(tick), Some(tick.saturating_add(deadline_ns)))
                    }
                };
                self.phase = Phase::Open { k, deadline_ns };
                ClockStep::Publish { k, at_ns }
            }
            Phase::Open { k, deadline_ns } => {
                let command = inputs.command == Some(k);
                let close = if inputs.timed_out {
                    Some(command)
                } else if aborted {
                    self.phase = Phase::Over;
                    return ClockStep::SafeState { k };
                } else if command {
                    Some(true)
                } else if inputs.refused == Some(k) || inputs.dropped == Some(k) {
                    Some(false)
                } else {
                    None
                };
                match close {
                    Some(command) => {
                        self.phase = if k + 1 < self.end {
                            Phase::Order(k + 1)
                        } else {
                            Phase::Over
                        };
                        ClockStep::Advance { k, command }
                    }
                    None => ClockStep::Wait {
                        on: ClockWait::Command,
                        until_ns: deadline_ns,
                    },
                }
            }
            Phase::Over => ClockStep::Wait {
                on: ClockWait::Orders,
                until_ns: None,
            },
        }
    }

    /// The cycle just advanced ended the run (mission complete, waypoint missed, time limit):
    /// no cycle opens after it.
    pub fn end_run(&mut self) {
        self.phase = Phase::Over;
    }
}
