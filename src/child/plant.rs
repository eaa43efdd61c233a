//! `auv-plant`: the plant process, the clock of a run. It waits for the supervisor's start,
//! then each cycle `k` publishes [`NavState`], [`ObstacleTruth`] and [`Actuators`], waits for the
//! [`FinCommand`] of cycle `k`, advances [`auv_plant::PlantStage`] (the vehicle and the world)
//! by one control period and reports its [`StageTiming`]. In lockstep it waits for the fin command
//! however long it takes; in real time it publishes at absolute ticks of the wall clock and
//! waits at most the end-to-end deadline, then applies the last good command (and centred fins
//! once that is older than the hold timeout), flagging the cycle. It ends the run (the timing sample's
//! `end_reason`) when the fin command says the mission is complete or the time limit is
//! reached, then waits for SIGTERM. Its configuration
//! ([`auv_plant::PlantProcessConfig`]) comes on standard input.

use auv_plant::{ClockMode, PlantProcessConfig, PlantStage};
use auv_runtime::{
    monotonic_ns, sleep_until, wait_any, wait_any_until, Control, Input, Output, WaitOutcome,
};
use ipc_types::{
    end_reason, timing_flags, Actuators, FinCommand, NavState, ObstacleTruth, ProcessKind,
    RunControl, StageTiming, Topic,
};
use std::process::ExitCode;

/// How a wait for the fin command ended.
enum Waited<T> {
    Got(T),
    TimedOut,
    Stopped,
    Aborted,
}

fn run(node: &auv_runtime::Node, config: PlantProcessConfig) -> anyhow::Result<()> {
    let mut stage = PlantStage::new(&config)?;
    let period_s = config.control_period_s;
    let nav_out = node.publisher::<NavState>()?;
    let truth_out = node.publisher::<ObstacleTruth>()?;
    let actuators_out = node.publisher::<Actuators>()?;
    let timing = node.publisher::<StageTiming>()?;
    let mut control = Control::open(node)?;
    let mut fins = node.subscriber::<FinCommand>()?;
    // The autopilot announces there when it dropped a fin command.
    let mut autopilot_timing = node.subscriber_of::<StageTiming>(ProcessKind::Autopilot)?;
    let outputs: [&dyn Reconnect; 4] = [&nav_out, &truth_out, &actuators_out, &timing];
    let period_ns = (period_s * 1e9).round() as u64;
    let deadline_ns = (config.fin_deadline_s * 1e9).round() as u64;
    let first = stage.first_cycle();
    let mut start_ns: Option<u64> = None;
    for k in first..stage.end_cycle() {
        // Wait until the supervisor lets cycle k go (started, and not parked before it).
        let Some(order) = wait_order(&mut control, &outputs, |c| {
            c.aborted != 0 || (c.started != 0 && c.run_until_cycle >= k)
        })?
        else {
            return Ok(());
        };
        if order.aborted != 0 {
            safe_state(&mut stage, k, &nav_out, &actuators_out, &timing)?;
            break;
        }
        let start = *start_ns.get_or_insert_with(|| monotonic_ns() - (k - first) * period_ns);
        let tick_ns = start + (k - first) * period_ns;
        if config.clock == ClockMode::Realtime && !sleep_until(tick_ns) {
            return Ok(());
        }
        // Injected faults of the plant act on the truth it publishes (and on its own pace).
        let mut truth = stage.truth(k);
        let fault_flags = node
            .settings()
            .fault_at(k)
            .map_or(0, |effect| auv_runtime::apply_fault(effect, &mut truth));
        nav_out.publish(&stage.nav(k))?;
        actuators_out.publish(&stage.actuators(k))?;
        if fault_flags & timing_flags::OUTPUT_DROPPED == 0 {
            truth_out.publish(&truth)?;
        }
        let until = match config.clock {
            ClockMode::Lockstep => None,
            ClockMode::Realtime => Some(tick_ns + deadline_ns),
        };
        let fin = match wait_fin(
            &mut fins,
            &mut autopilot_timing,
            &mut control,
            &outputs,
            k,
            until,
        )? {
            Waited::Got(f) => Some(f),
            Waited::TimedOut => None,
            Waited::Stopped => return Ok(()),
            Waited::Aborted => {
                safe_state(&mut stage, k, &nav_out, &actuators_out, &timing)?;
                break;
            }
        };
        let received = fin.map_or(0, |_| monotonic_ns());
        let started = monotonic_ns();
        let cycle = stage.advance(k, fin.as_ref())?;
        let done = monotonic_ns();
        timing.publish_timing(&StageTiming {
            header: stage.header(k),
            process: ProcessKind::Plant as u32,
            end_reason: cycle.end_reason,
            input_received_ns: received,
            output_sent_ns: done,
            exec_ns: done.saturating_sub(started),
            input_published_ns: fin.map_or(0, |f| f.header.publish_ns),
            flags: cycle.flags | fault_flags,
            ..StageTiming::default()
        })?;
        if cycle.end_reason != end_reason::NONE {
            break;
        }
    }
    // The run is over; stay until the supervisor has collected everything and says stop.
    loop {
        if control.refresh()? {
            reconnect(&outputs)?;
        }
        if wait_any(&[control.input()], None)? == WaitOutcome::Stop {
            return Ok(());
        }
    }
}

/// Applies the safe state of an abort in cycle `k` and publishes where it leaves the vehicle
/// and the end of the run.
fn safe_state(
    stage: &mut PlantStage,
    k: u64,
    nav_out: &Output<NavState>,
    actuators_out: &Output<Actuators>,
    timing: &Output<StageTiming>,
) -> anyhow::Result<()> {
    let end = stage.safe_state(k)?;
    nav_out.publish(&end.nav)?;
    actuators_out.publish(&end.actuators)?;
    timing.publish_timing(&end.timing)?;
    Ok(())
}

/// Anything that publishes: connected to late joiners on the supervisor's word.
trait Reconnect {
    fn reconnect(&self) -> anyhow::Result<()>;
}

impl<T: Topic> Reconnect for Output<T> {
    fn reconnect(&self) -> anyhow::Result<()> {
        Ok(self.update_connections()?)
    }
}

fn reconnect(outputs: &[&dyn Reconnect]) -> anyhow::Result<()> {
    outputs.iter().try_for_each(|o| o.reconnect())
}

/// Waits for an order of the supervisor that `accept` takes; `None` on SIGTERM/SIGINT.
fn wait_order(
    control: &mut Control,
    outputs: &[&dyn Reconnect],
    accept: impl Fn(&RunControl) -> bool,
) -> anyhow::Result<Option<RunControl>> {
    loop {
        if control.refresh()? {
            reconnect(outputs)?;
        }
        if let Some(order) = control.latest().filter(|c| accept(c)) {
            return Ok(Some(*order));
        }
        if wait_any(&[control.input()], None)? == WaitOutcome::Stop {
            return Ok(None);
        }
    }
}

/// Waits for the fin command of cycle `k`, until `deadline_ns` (ns of CLOCK_MONOTONIC; `None`:
/// no deadline), an abort, or SIGTERM/SIGINT. Connects the publishers to late joiners meanwhile.
fn wait_fin(
    fins: &mut Input<FinCommand>,
    autopilot_timing: &mut Input<StageTiming>,
    control: &mut Control,
    outputs: &[&dyn Reconnect],
    k: u64,
    deadline_ns: Option<u64>,
) -> anyhow::Result<Waited<FinCommand>> {
    loop {
        if control.refresh()? {
            reconnect(outputs)?;
        }
        if control.latest().is_some_and(|c| c.aborted != 0) {
            return Ok(Waited::Aborted);
        }
        fins.refresh()?;
        if let Some(fin) = fins.latest().filter(|f| f.header.cycle == k) {
            return Ok(Waited::Got(*fin));
        }
        let mut dropped = false;
        autopilot_timing.receive_each(|t| {
            dropped |= t.header.cycle == k && t.flags & timing_flags::OUTPUT_DROPPED != 0;
        })?;
        if fins.rejected_cycle() == Some(k) || dropped {
            return Ok(Waited::TimedOut);
        }
        let inputs: [&dyn auv_runtime::Wakeable; 3] = [&*fins, control.input(), &*autopilot_timing];
        let outcome = match deadline_ns {
            None => wait_any(&inputs, None)?,
            Some(deadline) => wait_any_until(&inputs, deadline)?,
        };
        match outcome {
            WaitOutcome::Stop => return Ok(Waited::Stopped),
            WaitOutcome::Timeout => {
                fins.refresh()?;
                return Ok(match fins.latest().filter(|f| f.header.cycle == k) {
                    Some(fin) => Waited::Got(*fin),
                    None => Waited::TimedOut,
                });
            }
            WaitOutcome::Woken => {}
        }
    }
}

pub fn main() -> ExitCode {
    auv_runtime::child_main(ProcessKind::Plant, run)
}
