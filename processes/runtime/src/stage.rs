//! The cycle loop of a pipeline stage.

use crate::clock::monotonic_ns;
use crate::node::{wait_any, Input, Node, Output, RuntimeError, WaitOutcome};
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
    let mut last_done: Option<u64> = None;
    // When A of the cycle in waiting arrived, ns of CLOCK_MONOTONIC.
    let mut waiting_since: Option<(u64, u64)> = None;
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
        let now = monotonic_ns();
        let ready = match (a.latest(), b.latest()) {
            (Some(x), y) if last_done.is_none_or(|done| x.header().cycle > done) => {
                let k = x.header().cycle;
                // The wait for the second input counts from when the first was published: a
                // stage that did not wake for it may see it late.
                let since = match waiting_since {
                    Some((cycle, t)) if cycle == k => t,
                    _ => {
                        let published = x.header().publish_ns;
                        let t = if published == 0 || published > now {
                            now
                        } else {
                            published
                        };
                        waiting_since = Some((k, t));
                        t
                    }
                };
                match y {
                    Some(y) if y.header().cycle == k => Some((*x, *y, 0)),
                    Some(y)
                        if b.rejected_cycle() == Some(k)
                            || dropped_cycle == Some(k)
                            || Duration::from_nanos(now.saturating_sub(since)) >= timeout =>
                    {
                        Some((*x, *y, timing_flags::INPUT_HELD))
                    }
                    _ => None,
                }
            }
            _ => None,
        };
        if let Some((x, y, flags)) = ready {
            let (hx, hy) = (*x.header(), *y.header());
            let received = monotonic_ns();
            let mut sample = step(&x, &y);
            let mut flags = flags;
            let fault = node.settings().fault_at(hx.cycle);
            if let Some(effect) = fault {
                flags |= apply_fault(effect, &mut sample);
            }
            let computed = monotonic_ns();
            if flags & timing_flags::OUTPUT_DROPPED == 0 {
                output.publish(&sample)?;
            }
            let sent = monotonic_ns();
            // Cycles gone past since the last computed one (a late stage goes on with the
            // newest input); a restarted stage does not know what its predecessor computed.
            let skipped = last_done.map_or(0, |done| hx.cycle.saturating_sub(done + 1));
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
            last_done = Some(hx.cycle);
            waiting_since = None;
            continue;
        }
        // With a last good B to fall back on, wake when the timeout runs out; without one
        // there is nothing to do but wait for B.
        // The second input (the upstream stage's output) is what completes a cycle, so that is
        // what wakes the stage; the first (the navigation state) was published before it and
        // is read then. Only a second input ahead of the first makes the first worth a
        // wake-up. Until a cycle's first input is seen the wait still ends after the input
        // timeout, so a stage whose upstream died notices the new cycle and goes on without it.
        let b_ahead = match (a.latest(), b.latest()) {
            (Some(x), Some(y)) => y.header().cycle > x.header().cycle,
            (None, Some(_)) => true,
            _ => false,
        };
        let wait = match waiting_since.filter(|_| b.latest().is_some()) {
            Some((_, since)) => {
                timeout.saturating_sub(Duration::from_nanos(now.saturating_sub(since)))
            }
            // Between cycles: in real time the next first input is due a period after the
            // last one was published, and only a first input that is later than that by the
            // input timeout needs a look; in lockstep, look every input timeout.
            None if b.latest().is_some() => {
                let due = node
                    .settings()
                    .cycle_period()
                    .zip(a.latest())
                    .map(|(period, x)| {
                        let due_ns = x
                            .header()
                            .publish_ns
                            .saturating_add(period.as_nanos() as u64);
                        Duration::from_nanos(due_ns.saturating_sub(now)) + timeout
                    });
                due.unwrap_or(timeout).max(timeout)
            }
            None => Duration::MAX,
        };
        let wait = (wait != Duration::MAX).then_some(wait);
        let outcome = if b_ahead {
            wait_any(&[&a, &b, control.input(), &producer_timing], wait)?
        } else {
            wait_any(&[&b, control.input(), &producer_timing], wait)?
        };
        if outcome == WaitOutcome::Stop {
            return Ok(());
        }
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
