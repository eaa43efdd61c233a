//! The cycle loop of a pipeline stage.

use crate::clock::monotonic_ns;
use crate::node::{wait_any, Node, RuntimeError, WaitOutcome};
use ipc_types::{Header, StageTiming, Topic};

/// Runs a stage that turns inputs `A` and `B` of one cycle into output `O`, until SIGTERM or
/// SIGINT.
///
/// Each cycle `k` is computed once, as soon as both inputs of cycle `k` are there; when a newer
/// cycle arrives before an older one was complete (a late stage in real time), the older one is
/// skipped. Every computed cycle publishes `O` and then this process's [`StageTiming`]. The
/// process sleeps between cycles.
pub fn run_stage<A: Topic, B: Topic, O: Topic>(
    node: &Node,
    mut step: impl FnMut(&A, &B) -> O,
) -> Result<(), RuntimeError> {
    let mut a = node.subscriber::<A>()?;
    let mut b = node.subscriber::<B>()?;
    let output = node.publisher::<O>()?;
    let timing = node.publisher::<StageTiming>()?;
    let mut last_done: Option<u64> = None;
    loop {
        a.refresh()?;
        b.refresh()?;
        if let (Some(x), Some(y)) = (a.latest(), b.latest()) {
            let (hx, hy) = (*x.header(), *y.header());
            let fresh = last_done.is_none_or(|done| hx.cycle > done);
            if hx.cycle == hy.cycle && fresh {
                let received = monotonic_ns();
                let sample = step(x, y);
                let ready = monotonic_ns();
                output.publish(&sample)?;
                let sent = monotonic_ns();
                timing.publish(&StageTiming {
                    header: Header::new(hx.cycle, hx.sim_time_s),
                    process: node.process() as u32,
                    input_received_ns: received,
                    output_sent_ns: sent,
                    exec_ns: ready.saturating_sub(received),
                    input_published_ns: hx.publish_ns.max(hy.publish_ns),
                    ..StageTiming::default()
                })?;
                last_done = Some(hx.cycle);
                continue;
            }
        }
        if wait_any(&[&a, &b], None)? == WaitOutcome::Stop {
            return Ok(());
        }
    }
}
