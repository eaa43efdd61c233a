//! `auv-plant`: the plant process, the clock of a lockstep run. It waits for the supervisor's
//! start, then each cycle `k` publishes [`NavState`] and [`ObstacleTruth`], waits for the
//! [`FinCommand`] of cycle `k`, advances [`auv_plant::Plant`] and the [`auv_plant::World`] by
//! one control period and reports its [`StageTiming`]. It ends the run (the timing sample's
//! `end_reason`) when the fin command says the mission is complete or the time limit is
//! reached, then waits for SIGTERM. Its configuration
//! ([`auv_plant::PlantProcessConfig`]) comes on standard input.

use auv_plant::{FinDemand, Plant, PlantProcessConfig, VehicleState, World};
use auv_runtime::{monotonic_ns, wait_any, Input, WaitOutcome};
use ipc_types::{
    end_reason, mission_status, run_command, FinCommand, Header, NavState, Obstacle, ObstacleTruth,
    ProcessKind, RunControl, StageTiming, Topic, MAX_OBSTACLES,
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

/// Sleeps until `input` holds a sample that `accept` takes; `None` on SIGTERM/SIGINT.
fn wait_for<T: Topic>(
    input: &mut Input<T>,
    accept: impl Fn(&T) -> bool,
) -> anyhow::Result<Option<T>> {
    loop {
        input.refresh()?;
        if let Some(sample) = input.latest().filter(|s| accept(s)) {
            return Ok(Some(*sample));
        }
        if wait_any(&[&*input], None)? == WaitOutcome::Stop {
            return Ok(None);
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
    if wait_for(&mut control, |c| c.command == run_command::START)?.is_none() {
        return Ok(());
    }
    let period = config.control_period_s;
    let max_cycles = config.max_cycles();
    for k in 0..max_cycles {
        let header = Header::new(k, k as f64 * period);
        nav_out.publish(&nav_sample(header, plant.state()))?;
        truth_out.publish(&truth_sample(header, &world))?;
        let Some(fin) = wait_for(&mut fins, |f| f.header.cycle == k)? else {
            return Ok(());
        };
        let received = monotonic_ns();
        let end = if fin.status == mission_status::COMPLETE {
            end_reason::MISSION_COMPLETE
        } else if k + 1 == max_cycles {
            end_reason::TIME_LIMIT
        } else {
            end_reason::NONE
        };
        if end == end_reason::NONE {
            plant.step(
                FinDemand {
                    rudder_rad: fin.rudder_cmd_rad,
                    stern_rad: fin.stern_cmd_rad,
                },
                period,
            )?;
            world.step(period)?;
        }
        let done = monotonic_ns();
        timing.publish(&StageTiming {
            header,
            process: ProcessKind::Plant as u32,
            end_reason: end,
            input_received_ns: received,
            output_sent_ns: done,
            exec_ns: done.saturating_sub(received),
            input_published_ns: fin.header.publish_ns,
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
