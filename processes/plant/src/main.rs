//! `auv-plant`: the plant process, the clock of a run. It waits for the supervisor's start,
//! then each cycle `k` publishes [`NavState`] and [`ObstacleTruth`], waits for the
//! [`FinCommand`] of cycle `k`, advances [`auv_plant::Plant`] and the [`auv_plant::World`] by
//! one control period and reports its [`StageTiming`]. In lockstep it waits for the fin command
//! however long it takes; in real time it publishes at absolute ticks of the wall clock and
//! waits at most the end-to-end deadline, then applies the last good command (and centred fins
//! once that is older than the hold timeout), flagging the cycle. It ends the run (the timing sample's
//! `end_reason`) when the fin command says the mission is complete or the time limit is
//! reached, then waits for SIGTERM. Its configuration
//! ([`auv_plant::PlantProcessConfig`]) comes on standard input.

use auv_plant::{ClockMode, FinDemand, Plant, PlantProcessConfig, VehicleState, World};
use auv_runtime::{monotonic_ns, sleep_until, wait_any, wait_any_until, Input, WaitOutcome};
use ipc_types::{
    end_reason, mission_status, run_command, timing_flags, FinCommand, Header, NavState, Obstacle,
    ObstacleTruth, ProcessKind, RunControl, StageTiming, Topic, MAX_OBSTACLES,
};
use std::process::ExitCode;

fn nav_sample(header: Header, s: &VehicleState) -> NavState {
    NavState {
        header,
        position_m: s.position_m.into(),
        euler_rad: s.euler_rad.into(),
        velocity_body_mps: s.velocity_body_mps.into(),
        velocity_ned_mps: s.velocity_ned_mps().into(),
        rates_body_radps: s.rates_body_radps.into(),
        rudder_rad: s.rudder_rad,
        stern_rad: s.stern_rad,
        propeller_radps: s.propeller_radps,
    }
}

fn truth_sample(header: Header, world: &World) -> ObstacleTruth {
    let mut truth = ObstacleTruth {
        header,
        count: world.obstacles().len().min(MAX_OBSTACLES) as u32,
        ..ObstacleTruth::default()
    };
    for (slot, o) in truth.obstacles.iter_mut().zip(world.obstacles()) {
        *slot = Obstacle {
            id: o.id,
            position_m: o.position_m.into(),
            velocity_mps: o.velocity_mps.into(),
            radius_m: o.radius_m,
            ..Obstacle::default()
        };
    }
    truth
}

/// How a wait for a sample ended.
enum Waited<T> {
    Got(T),
    TimedOut,
    Stopped,
}

impl<T> Waited<T> {
    fn is_none(&self) -> bool {
        !matches!(self, Waited::Got(_))
    }
}

/// Sleeps until `input` holds a sample that `accept` takes, until `deadline_ns` (ns of
/// CLOCK_MONOTONIC; `None`: no deadline), or until SIGTERM/SIGINT.
fn wait_for<T: Topic>(
    input: &mut Input<T>,
    accept: impl Fn(&T) -> bool,
    deadline_ns: Option<u64>,
) -> anyhow::Result<Waited<T>> {
    loop {
        input.refresh()?;
        if let Some(sample) = input.latest().filter(|s| accept(s)) {
            return Ok(Waited::Got(*sample));
        }
        let outcome = match deadline_ns {
            None => wait_any(&[&*input], None)?,
            Some(deadline) => wait_any_until(&[&*input], deadline)?,
        };
        match outcome {
            WaitOutcome::Stop => return Ok(Waited::Stopped),
            WaitOutcome::Timeout => {
                input.refresh()?;
                return Ok(match input.latest().filter(|s| accept(s)) {
                    Some(sample) => Waited::Got(*sample),
                    None => Waited::TimedOut,
                });
            }
            WaitOutcome::Woken => {}
        }
    }
}

/// What the plant applies in a cycle: the fin command of the cycle, or, when it missed its
/// deadline, the last good one, or centred fins once that is older than the hold timeout.
struct FinHold {
    last_good: FinDemand,
    last_good_cycle: Option<u64>,
    hold_cycles: u64,
}

impl FinHold {
    fn new(hold_timeout_s: f64, period_s: f64) -> FinHold {
        FinHold {
            last_good: FinDemand::default(),
            last_good_cycle: None,
            hold_cycles: (hold_timeout_s / period_s).ceil() as u64,
        }
    }

    /// The demand for cycle `k` and the timing flags that say how it was chosen.
    fn demand(&mut self, k: u64, fin: Option<&FinCommand>) -> (FinDemand, u32) {
        if let Some(f) = fin {
            self.last_good = FinDemand {
                rudder_rad: f.rudder_cmd_rad,
                stern_rad: f.stern_cmd_rad,
            };
            self.last_good_cycle = Some(k);
            return (self.last_good, 0);
        }
        let since = self.last_good_cycle.map_or(u64::MAX, |c| k - c);
        if since > self.hold_cycles {
            (
                FinDemand::default(),
                timing_flags::FIN_MISSED | timing_flags::FINS_CENTRED,
            )
        } else {
            (self.last_good, timing_flags::FIN_MISSED)
        }
    }
}

fn run(node: &auv_runtime::Node, config: PlantProcessConfig) -> anyhow::Result<()> {
    config.validate()?;
    let mut plant = Plant::new(config.plant.clone(), config.initial)?;
    let mut world = config.world()?;
    let nav_out = node.publisher::<NavState>()?;
    let truth_out = node.publisher::<ObstacleTruth>()?;
    let timing = node.publisher::<StageTiming>()?;
    let mut control = node.subscriber::<RunControl>()?;
    let mut fins = node.subscriber::<FinCommand>()?;
    if wait_for(&mut control, |c| c.command == run_command::START, None)?.is_none() {
        return Ok(());
    }
    let period = config.control_period_s;
    let period_ns = (period * 1e9).round() as u64;
    let deadline_ns = (config.fin_deadline_s * 1e9).round() as u64;
    let mut hold = FinHold::new(config.fin_hold_timeout_s, period);
    let start_ns = monotonic_ns();
    let max_cycles = config.max_cycles();
    for k in 0..max_cycles {
        let header = Header::new(k, k as f64 * period);
        let tick_ns = start_ns + k * period_ns;
        if config.clock == ClockMode::Realtime && !sleep_until(tick_ns) {
            return Ok(());
        }
        nav_out.publish(&nav_sample(header, plant.state()))?;
        truth_out.publish(&truth_sample(header, &world))?;
        let until = match config.clock {
            ClockMode::Lockstep => None,
            ClockMode::Realtime => Some(tick_ns + deadline_ns),
        };
        let fin = match wait_for(&mut fins, |f| f.header.cycle == k, until)? {
            Waited::Got(f) => Some(f),
            Waited::TimedOut => None,
            Waited::Stopped => return Ok(()),
        };
        let received = fin.map_or(0, |_| monotonic_ns());
        let (demand, flags) = hold.demand(k, fin.as_ref());
        let end = if fin.is_some_and(|f| f.status == mission_status::COMPLETE) {
            end_reason::MISSION_COMPLETE
        } else if k + 1 == max_cycles {
            end_reason::TIME_LIMIT
        } else {
            end_reason::NONE
        };
        let started = monotonic_ns();
        if end == end_reason::NONE {
            plant.step(demand, period)?;
            world.step(period)?;
        }
        let done = monotonic_ns();
        timing.publish(&StageTiming {
            header,
            process: ProcessKind::Plant as u32,
            end_reason: end,
            input_received_ns: received,
            output_sent_ns: done,
            exec_ns: done.saturating_sub(started),
            input_published_ns: fin.map_or(0, |f| f.header.publish_ns),
            flags,
            ..StageTiming::default()
        })?;
        if end != end_reason::NONE {
            break;
        }
    }
    // The run is over; stay until the supervisor has collected everything and says stop.
    while wait_any(&[&control], None)? != WaitOutcome::Stop {
        control.refresh()?;
    }
    Ok(())
}

pub fn main() -> ExitCode {
    auv_runtime::child_main(ProcessKind::Plant, run)
}
