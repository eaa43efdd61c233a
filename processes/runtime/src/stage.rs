//! The cycle loop of a pipeline stage.

use crate::clock::monotonic_ns;
use crate::error::RuntimeError;
use crate::node::{Input, Node, Output};
use crate::wait::{wait_any, WaitOutcome};
use ipc_types::{timing_flags, Header, RunControl, StageTiming, Topic};
use std::time::Duration;

/// Follows [`RunControl`] for a process: connects its publishers to late joiners.
pub struct Control {
    input: Input<RunControl>,
    epoch: u64,
}

impl Control {
    pub fn open(node: &Node) -> Result<Control, RuntimeError> {
        Ok(Control {
            input: node.subscriber::<RunControl>()?,
            epoch: 0,
        })
    }

    /// Reads the newest order; true when a process joined since the last call (the caller then
    /// updates its publishers' connections).
    pub fn refresh(&mut self) -> Result<bool, RuntimeError> {
        self.input.refresh()?;
        let epoch = self.input.latest().map_or(0, |c| c.reconnect_epoch);
        let changed = epoch != self.epoch;
        self.epoch = epoch;
        Ok(changed)
    }

    /// The newest order, if any.
    pub fn latest(&self) -> Option<&RunControl> {
        self.input.latest()
    }

    pub fn input(&self) -> &Input<RunControl> {
        &self.input
    }
}

/// Runs a stage that turns input `A` (the cycle's clock: the navigation state) and input `B`
/// (the upstream stage's output) of one cycle into output `O`, until SIGTERM or SIGINT.
///
/// Cycle `k` is computed once, as soon as `A(k)` and `B(k)` are there. When `B(k)` is refused
/// by validation, or has not come [`crate::ProcessSettings::input_timeout_s`] after `A(k)`, the
/// stage uses the last good `B` and flags the cycle ([`timing_flags::INPUT_HELD`]): it holds
/// its input rather than stop the vehicle's control. When `A(k + 1)` arrives before cycle `k`
/// was computed (a late stage in real time), cycle `k` is skipped. Every computed cycle
/// publishes `O` and then this process's [`StageTiming`]. The process sleeps between cycles.
pub fn run_stage<A: Topic, B: Topic, O: Topic>(
    node: &Node,
    mut step: impl FnMut(&A, &B) -> O,
) -> Result<(), RuntimeError> {
    let mut a = node.subscriber::<A>()?;
    let mut b = node.subscriber::<B>()?;
    // B's producer announces in its timing when it dropped B of a cycle.
    let producer = match B::PUBLISHER {
        ipc_types::Publisher::One(p) => p,
        ipc_types::Publisher::EachChild => node.process(),
    };
    let mut producer_timing = node.subscriber_of::<StageTiming>(producer)?;
    let mut dropped_cycle: Option<u64> = None;
    let mut control = Control::open(node)?;
    let output = node.publisher::<O>()?;
    let timing = node.publisher::<StageTiming>()?;
    let timeout = node.settings().input_timeout();
    let period = node.settings().cycle_period();
    let mut cycles = StageCycles::default();
    loop {
        if control.refresh()? {
            reconnect(&output, &timing)?;
        }
        a.refresh()?;
        b.refresh()?;
        producer_timing.receive_each(|t| {
            if t.flags & timing_flags::OUTPUT_DROPPED != 0 {
                dropped_cycle = Some(t.header.cycle);
            }
        })?;
        let inputs = StageInputs {
            first: a.latest().map(|x| *x.header()),
            second: b.latest().map(|y| *y.header()),
            second_refused: b.rejected_cycle(),
            second_dropped: dropped_cycle,
        };
        let (wait, wake_on_first) = match cycles.next(&inputs, monotonic_ns(), timeout, period) {
            StageStep::Compute { held } => {
                let (Some(x), Some(y)) = (a.latest().copied(), b.latest().copied()) else {
                    continue;
                };
                let (hx, hy) = (*x.header(), *y.header());
                let received = monotonic_ns();
                let mut sample = step(&x, &y);
                let mut flags = if held { timing_flags::INPUT_HELD } else { 0 };
                if let Some(effect) = node.settings().fault_at(hx.cycle) {
                    flags |= apply_fault(effect, &mut sample);
                }
                let computed = monotonic_ns();
                if flags & timing_flags::OUTPUT_DROPPED == 0 {
                    output.publish(&sample)?;
                }
                let sent = monotonic_ns();
                let skipped = cycles.computed(hx.cycle);
                timing.publish_timing(&StageTiming {
                    header: Header::new(hx.cycle, hx.sim_time_s),
                    process: node.process() as u32,
                    input_received_ns: received,
                    output_sent_ns: sent,
                    exec_ns: computed.saturating_sub(received),
                    input_published_ns: hx.publish_ns.max(hy.publish_ns),
                    flags,
                    skipped: u32::try_from(skipped).unwrap_or(u32::MAX),
                    ..StageTiming::default()
                })?;
                continue;
            }
            StageStep::Wait {
                timeout,
                wake_on_first,
            } => (timeout, wake_on_first),
        };
        let outcome = if wake_on_first {
            wait_any(&[&a, &b, control.input(), &producer_timing], wait)?
        } else {
            wait_any(&[&b, control.input(), &producer_timing], wait)?
        };
        if outcome == WaitOutcome::Stop {
            return Ok(());
        }
    }
}

/// The headers of a two-input stage's newest inputs, and what it knows of the second's cycles.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StageInputs {
    /// The newest first input (the cycle's clock: the navigation state).
    pub first: Option<Header>,
    /// The newest second input (the upstream stage's output).
    pub second: Option<Header>,
    /// The cycle of the newest second input validation refused.
    pub second_refused: Option<u64>,
    /// The newest cycle whose second input its producer said it dropped.
    pub second_dropped: Option<u64>,
}

/// What a two-input stage does next.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StageStep {
    /// Compute the cycle of the newest first input with the newest second input; `held` when
    /// that is not the same cycle's (refused, dropped or late: the last good one).
    Compute { held: bool },
    /// Sleep until an input wakes the stage or `timeout` passes (`None`: no timeout); the first
    /// input wakes it only when `wake_on_first`.
    Wait {
        timeout: Option<Duration>,
        wake_on_first: bool,
    },
}

/// The decisions of [`run_stage`], cycle by cycle, without its topics or its clock.
///
/// Cycle `k` is computed once, as soon as the first and the second input of `k` are there.
/// When the second input of `k` is refused, dropped by its producer, or has not come the input
/// timeout after the first (counted from the first's publish stamp: a stage that did not wake
/// for it may see it late), the last good second input is used and the cycle is held. A first
/// input newer than the cycle in waiting skips that cycle. Between cycles the stage sleeps on
/// the second input (what completes a cycle), with a timeout only when it has a second input to
/// fall back on: in real time until the next first input is due (a period after the last one's
/// publish stamp) plus the input timeout, in lockstep the input timeout.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StageCycles {
    last_done: Option<u64>,
    /// The cycle in waiting and since when, ns of CLOCK_MONOTONIC.
    waiting_since: Option<(u64, u64)>,
}

impl StageCycles {
    /// What to do at `now_ns` with `inputs`, an input timeout of `timeout` and, in real time,
    /// the control `period`.
    pub fn next(
        &mut self,
        inputs: &StageInputs,
        now_ns: u64,
        timeout: Duration,
        period: Option<Duration>,
    ) -> StageStep {
        if let Some(x) = inputs
            .first
            .filter(|x| self.last_done.is_none_or(|done| x.cycle > done))
        {
            let k = x.cycle;
            let since = match self.waiting_since {
                Some((cycle, t)) if cycle == k => t,
                _ => {
                    let t = if x.publish_ns == 0 || x.publish_ns > now_ns {
                        now_ns
                    } else {
                        x.publish_ns
                    };
                    self.waiting_since = Some((k, t));
                    t
                }
            };
            if let Some(y) = inputs.second {
                if y.cycle == k {
                    return StageStep::Compute { held: false };
                }
                if inputs.second_refused == Some(k)
                    || inputs.second_dropped == Some(k)
                    || Duration::from_nanos(now_ns.saturating_sub(since)) >= timeout
                {
                    return StageStep::Compute { held: true };
                }
            }
        }
        let wake_on_first = match (inputs.first, inputs.second) {
            (Some(x), Some(y)) => y.cycle > x.cycle,
            (None, Some(_)) => true,
            _ => false,
        };
        let wait = match self.waiting_since.filter(|_| inputs.second.is_some()) {
            Some((_, since)) => {
                timeout.saturating_sub(Duration::from_nanos(now_ns.saturating_sub(since)))
            }
            None if inputs.second.is_some() => {
                let due = period.zip(inputs.first).map(|(period, x)| {
                    let due_ns = x.publish_ns.saturating_add(period.as_nanos() as u64);
                    Duration::from_nanos(due_ns.saturating_sub(now_ns)).saturating_add(timeout)
                });
                due.unwrap_or(timeout).max(timeout)
            }
            None => Duration::MAX,
        };
        let wait = (wait != Duration::MAX).then_some(wait);
        StageStep::Wait {
            timeout: wait,
            wake_on_first,
        }
    }

    /// Records that cycle `k` was computed; returns the cycles gone past since the last one
    /// computed (a late stage goes on with the newest input; a restarted stage does not know
    /// what its predecessor computed).
    pub fn computed(&mut self, k: u64) -> u64 {
        let skipped = self.last_done.map_or(0, |done| k.saturating_sub(done + 1));
        self.last_done = Some(k);
        self.waiting_since = None;
        skipped
    }
}

/// Applies an injected fault to the output of a cycle; returns the timing flags that say so.
pub fn apply_fault<O: Topic>(effect: crate::FaultEffect, sample: &mut O) -> u32 {
    match effect {
        crate::FaultEffect::Slow { latency_s } => {
            // The injected slowness itself: this process takes longer, on purpose; a stop ends
            // it, as it ends every wait (the loop then sees the stop at its next wait).
            let latency_ns = (latency_s * 1e9) as u64;
            crate::sleep_until(crate::monotonic_ns().saturating_add(latency_ns));
            timing_flags::SLOWED
        }
        crate::FaultEffect::Corrupt { value } => {
            sample.corrupt(value);
            timing_flags::OUTPUT_CORRUPTED
        }
        crate::FaultEffect::Drop => timing_flags::OUTPUT_DROPPED,
    }
}

fn reconnect<O: Topic>(
    output: &Output<O>,
    timing: &Output<StageTiming>,
) -> Result<(), RuntimeError> {
    output.update_connections()?;
    timing.update_connections()
}
