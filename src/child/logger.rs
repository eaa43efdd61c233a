//! `auv-logger`: the logger process. Subscribes to every topic of `ipc-types`, writes each sample
//! into one MCAP file ([`auv_logger::McapSink`]) under its topic name, with the 3D scene that
//! [`auv_logger::scene::Scene`] draws from them, closes a chunk at least every
//! [`LoggerProcessConfig::flush_interval_s`] of wall time and every
//! [`LoggerProcessConfig::flush_interval_sim_s`] of simulation time (of the navigation states,
//! the cycles it reports written), and on SIGTERM reads what
//! is still queued and finishes the file. Its configuration ([`LoggerProcessConfig`]) comes on
//! standard input.

use anyhow::Context;
use auv_logger::observer::{event_line, interval_ns, CycleFilter, FlushSchedule, OwnTiming};
use auv_logger::scene::Scene;
use auv_logger::time::{LogClock, TimeBase, TIME_METADATA};
use auv_logger::{foxglove, ChannelId, LoggerProcessConfig, McapSink, SceneLog, SinkOptions};
use auv_runtime::{
    monotonic_ns, observer_behind, realtime_minus_monotonic_ns, stop_requested, wait_any, Input,
    Node, Output, WaitOutcome, Wakeable,
};
use ipc_types::{Header, NavState, ProcessKind, StageTiming, SupervisorEvent, Topic, TopicVisitor};
use std::any::TypeId;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::process::ExitCode;

type Sink = McapSink<BufWriter<File>>;

/// What one drain of every topic wrote.
#[derive(Default)]
struct Batch {
    /// The headers of the navigation samples written.
    nav_cycles: Vec<Header>,
    /// The simulation time of the newest navigation sample written, ns: the cycles the logger
    /// reports written are the navigation cycles, so the flush by simulation time follows them
    /// (another topic's newer sample, drained after the navigation state while the loop ran on,
    /// would claim a flush that the navigation states have not had).
    newest_nav_sim_ns: Option<u64>,
    /// Samples written.
    total: usize,
    /// Navigation cycles written.
    cycles: usize,
}

/// One subscribed topic and its channel in the file.
trait Tap {
    /// Writes every queued sample and hands it to the scene; returns how many.
    fn drain(
        &mut self,
        sink: &mut Sink,
        batch: &mut Batch,
        scene: Option<&mut Scene>,
    ) -> anyhow::Result<usize>;
    fn wakeable(&self) -> &dyn Wakeable;
}

struct TopicTap<T: Topic> {
    input: Input<T>,
    channel: ChannelId,
    sequence: u32,
    time: TimeBase,
    /// On a topic with one sample per cycle ([`Topic::ONE_PER_CYCLE`]), each cycle once.
    cycles: CycleFilter,
}

/// The simulation time of a sample, ns.
fn sim_ns(header: &Header) -> u64 {
    TimeBase::Simulation.log_time_ns(header)
}

impl<T: Topic> TopicTap<T> {
    fn open(
        node: &Node,
        sink: &mut Sink,
        from: ProcessKind,
        time: TimeBase,
    ) -> anyhow::Result<Box<dyn Tap>> {
        let input = node.subscriber_of::<T>(from)?;
        let channel = sink.add_json_topic_for::<T>(input.name())?;
        Ok(Box::new(TopicTap {
            input,
            channel,
            sequence: 0,
            time,
            cycles: CycleFilter::default(),
        }))
    }
}

impl<T: Topic> Tap for TopicTap<T> {
    fn drain(
        &mut self,
        sink: &mut Sink,
        batch: &mut Batch,
        mut scene: Option<&mut Scene>,
    ) -> anyhow::Result<usize> {
        let mut result = Ok(());
        let (channel, sequence, base) = (self.channel, &mut self.sequence, self.time);
        let cycles = &mut self.cycles;
        let count = self.input.receive_each(|sample| {
            if result.is_err() {
                return;
            }
            let header = sample.header();
            if T::ONE_PER_CYCLE && !cycles.admit(header.cycle) {
                return;
            }
            let time = base.log_time_ns(header);
            result = sink.write_json(channel, *sequence, time, time, sample);
            *sequence = sequence.wrapping_add(1);
            if T::NAME == NavState::NAME {
                batch.nav_cycles.push(*header);
                batch.newest_nav_sim_ns = batch.newest_nav_sim_ns.max(Some(sim_ns(header)));
            }
            if let Some(scene) = scene.as_deref_mut() {
                scene.feed(sample);
            }
        })?;
        result?;
        Ok(count)
    }

    fn wakeable(&self) -> &dyn Wakeable {
        &self.input
    }
}

/// The supervisor's events: written as they are and, for people, as `foxglove.Log` lines.
struct EventTap {
    input: Input<SupervisorEvent>,
    channel: ChannelId,
    log_channel: ChannelId,
    sequence: u32,
    time: TimeBase,
}

/// The topic of the human-readable log lines.
const LOG_TOPIC: &str = "auv/log";

impl EventTap {
    fn open(node: &Node, sink: &mut Sink, time: TimeBase) -> anyhow::Result<Box<dyn Tap>> {
        let input = node.subscriber::<SupervisorEvent>()?;
        let channel = sink.add_json_topic_for::<SupervisorEvent>(input.name())?;
        let log_channel = sink.add_json_topic(
            LOG_TOPIC,
            foxglove::LOG_SCHEMA_NAME,
            &foxglove::log_schema(),
        )?;
        Ok(Box::new(EventTap {
            input,
            channel,
            log_channel,
            sequence: 0,
            time,
        }))
    }
}

impl Tap for EventTap {
    /// Events hold no navigation cycle: they leave the batch as it is.
    fn drain(
        &mut self,
        sink: &mut Sink,
        _batch: &mut Batch,
        _scene: Option<&mut Scene>,
    ) -> anyhow::Result<usize> {
        let mut result = Ok(());
        let (channel, log_channel, sequence, base) = (
            self.channel,
            self.log_channel,
            &mut self.sequence,
            self.time,
        );
        let count = self.input.receive_each(|event| {
            if result.is_err() {
                return;
            }
            let time = base.log_time_ns(&event.header);
            let line = event_line(event, time);
            result = sink
                .write_json(channel, *sequence, time, time, event)
                .and_then(|()| sink.write_json(log_channel, *sequence, time, time, &line));
            *sequence = sequence.wrapping_add(1);
        })?;
        result?;
        Ok(count)
    }

    fn wakeable(&self) -> &dyn Wakeable {
        &self.input
    }
}

/// A tap for every instance of every topic of `ipc_types::for_each_topic` but the logger's own
/// timing, which it writes directly (see `drain_all`).
fn open_taps(node: &Node, sink: &mut Sink, time: TimeBase) -> anyhow::Result<Vec<Box<dyn Tap>>> {
    struct Open<'a> {
        node: &'a Node,
        sink: &'a mut Sink,
        time: TimeBase,
        taps: Vec<Box<dyn Tap>>,
    }
    impl TopicVisitor for Open<'_> {
        type Error = anyhow::Error;
        fn visit<T: Topic>(&mut self) -> anyhow::Result<()> {
            if TypeId::of::<T>() == TypeId::of::<SupervisorEvent>() {
                self.taps
                    .push(EventTap::open(self.node, self.sink, self.time)?);
                return Ok(());
            }
            for (publisher, _) in T::instances() {
                if publisher != ProcessKind::Logger {
                    let tap = TopicTap::<T>::open(self.node, self.sink, publisher, self.time)?;
                    self.taps.push(tap);
                }
            }
            Ok(())
        }
    }
    let mut open = Open {
        node,
        sink,
        time,
        taps: Vec::new(),
    };
    ipc_types::for_each_topic(&mut open)?;
    Ok(open.taps)
}

/// The logger's own timing: published for the supervisor and written to the file directly.
struct Timing {
    output: Output<StageTiming>,
    channel: ChannelId,
    sequence: u32,
    time: TimeBase,
    samples: OwnTiming,
}

/// Writes everything queued and the scene updates it completes, flushes when a flush is due,
/// and then, for each navigation sample written, publishes one timing sample of the logger's:
/// a cycle the logger reports written is in the file (up to the flush interval), so a logger
/// killed right after it loses no more than that.
fn drain_all(
    taps: &mut [Box<dyn Tap>],
    sink: &mut Sink,
    scene: &mut Option<SceneLog>,
    timing: &mut Timing,
    flushing: &mut FlushSchedule,
    received_ns: u64,
) -> anyhow::Result<Batch> {
    let mut batch = Batch::default();
    let mut total = 0;
    for tap in taps.iter_mut() {
        total += tap.drain(sink, &mut batch, scene.as_mut().map(|s| &mut s.scene))?;
    }
    if let Some(scene) = scene.as_mut() {
        scene.write_ready(sink)?;
    }
    if flushing.due(monotonic_ns(), batch.newest_nav_sim_ns) {
        sink.flush()?;
    }
    let sent = monotonic_ns();
    // One batch may hold many cycles: each is charged its share of the batch's time.
    batch.cycles = batch.nav_cycles.len();
    let nav_cycles = std::mem::take(&mut batch.nav_cycles);
    for sample in timing.samples.samples(&nav_cycles, received_ns, sent) {
        let time = timing.time.log_time_ns(&sample.header);
        sink.write_json(timing.channel, timing.sequence, time, time, &sample)?;
        timing.sequence = timing.sequence.wrapping_add(1);
        timing.output.publish_timing(&sample)?;
    }
    batch.total = total;
    Ok(batch)
}

fn run(node: &Node, config: LoggerProcessConfig) -> anyhow::Result<()> {
    let path = config.path.clone();
    let result = log(node, config);
    // A log that failed before a byte of it was written (a full disk) is not left behind.
    if result.is_err() && std::fs::metadata(&path).is_ok_and(|m| m.is_file() && m.len() == 0) {
        let _ = std::fs::remove_file(&path);
    }
    result
}

fn log(node: &Node, config: LoggerProcessConfig) -> anyhow::Result<()> {
    let flush_ns = interval_ns("flush_interval_s", config.flush_interval_s)?;
    let flush_sim_ns = interval_ns("flush_interval_sim_s", config.flush_interval_sim_s)?;
    let mut sink = McapSink::create(&config.path, SinkOptions::default())
        .with_context(|| format!("creating {}", config.path.display()))?;
    let metadata: BTreeMap<String, String> = config.metadata.clone();
    sink.add_metadata(auv_vocabulary::log_metadata::RUN, metadata)?;
    let time = match config.log_clock {
        LogClock::Simulation => TimeBase::Simulation,
        LogClock::Wall => TimeBase::Wall {
            realtime_minus_monotonic_ns: realtime_minus_monotonic_ns(),
        },
    };
    sink.add_metadata(TIME_METADATA, time.metadata())?;
    let mut taps = open_taps(node, &mut sink, time)?;
    let mut scene = match config.scene.clone() {
        Some(c) => Some(SceneLog::open(&mut sink, Scene::new(c, time)?)?),
        None => None,
    };
    let output = node.publisher::<StageTiming>()?;
    let channel = sink.add_json_topic_for::<StageTiming>(output.name())?;
    let mut timing = Timing {
        output,
        channel,
        sequence: 0,
        time,
        samples: OwnTiming::default(),
    };
    let mut flushing = FlushSchedule::new(flush_ns, flush_sim_ns, monotonic_ns());
    loop {
        let received = monotonic_ns();
        let batch = drain_all(
            &mut taps,
            &mut sink,
            &mut scene,
            &mut timing,
            &mut flushing,
            received,
        )?;
        if observer_behind(batch.cycles) && !stop_requested() {
            // Behind the loop: read on rather than sleep while it fills the buffers.
            continue;
        }
        let mut wait = flushing.until_due(monotonic_ns());
        if let Some(poll) = node.settings().poll_interval() {
            wait = wait.min(poll);
        }
        let wakeables: Vec<&dyn Wakeable> = taps.iter().map(|t| t.wakeable()).collect();
        if wait_any(&wakeables, Some(wait))? == WaitOutcome::Stop {
            break;
        }
    }
    // Stopped: everything published before the stop is still queued; write it, then close.
    while drain_all(
        &mut taps,
        &mut sink,
        &mut scene,
        &mut timing,
        &mut flushing,
        monotonic_ns(),
    )?
    .total
        > 0
    {}
    if let Some(scene) = scene.as_mut() {
        scene.write_finished(&mut sink)?;
    }
    let summary = sink.finish()?;
    tracing::info!(messages = summary.message_count, path = %config.path.display(), "log finished");
    Ok(())
}

pub fn main() -> ExitCode {
    auv_runtime::child_main(ProcessKind::Logger, run)
}
