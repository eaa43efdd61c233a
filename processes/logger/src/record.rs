//! A run's log as the logger process writes it: [`Recorder`] puts every sample it is handed into
//! one [`McapSink`], with the scene, the supervisor's events as log lines and the logger's own
//! timing, and closes chunks on the [`FlushSchedule`]. It reads no topic and no clock: the
//! process hands it the samples and the times.

use crate::observer::{
    event_line, interval_ns, CycleFilter, FlushSchedule, IntervalError, OwnTiming,
};
use crate::scene::{Scene, SceneError};
use crate::time::{LogClock, TimeBase, TIME_METADATA};
use crate::{foxglove, ChannelId, LogError, LogSummary, LoggerProcessConfig, McapSink};
use crate::{SceneLog, SinkOptions};
use ipc_types::{Header, NavState, ProcessKind, StageTiming, SupervisorEvent, Topic, TopicVisitor};
use std::any::{Any, TypeId};
use std::fs::File;
use std::io::{BufWriter, Seek, Write};
use std::path::PathBuf;
use std::time::Duration;

/// The topic of the human-readable log lines of the supervisor's events.
pub const LOG_TOPIC: &str = "auv/log";

/// Why a log could not be started or written.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    #[error(transparent)]
    Interval(#[from] IntervalError),
    #[error("creating {}", path.display())]
    Create {
        path: PathBuf,
        #[source]
        source: LogError,
    },
    #[error(transparent)]
    Log(#[from] LogError),
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// A topic instance the log has no channel for (one of `ipc_types::for_each_topic` has).
    #[error("the log has no channel for topic {0}")]
    UnknownTopic(String),
    /// A key [`Recorder::key`] did not hand out.
    #[error("the log has no topic of key {0}")]
    UnknownKey(usize),
}

/// One topic instance's channel.
#[derive(Debug)]
struct TopicChannel {
    /// Its service name, the topic's name in the file.
    name: String,
    channel: ChannelId,
    sequence: u32,
    /// On a topic with one sample per cycle ([`Topic::ONE_PER_CYCLE`]), each cycle once.
    cycles: CycleFilter,
}

/// The log of one run, in the file of the logger's configuration (or any sink): a channel for
/// every instance of every topic of `ipc_types::for_each_topic` but the logger's own timing
/// (which it writes itself, see [`Recorder::end_pass`]), in that order, each sample at the log
/// time of its [`TimeBase`]; the supervisor's events also as `foxglove.Log` lines on
/// [`LOG_TOPIC`]; the scene's channels when the configuration asks for them.
///
/// The process hands it the samples of a pass over its inputs ([`Recorder::write`]), then ends
/// the pass ([`Recorder::end_pass`]): the scene's updates, a flush when one is due, and one
/// timing sample of the logger's for each navigation state written.
pub struct Recorder<W: Write + Seek> {
    sink: McapSink<W>,
    time: TimeBase,
    topics: Vec<TopicChannel>,
    /// The channel of the events' log lines.
    log_lines: Option<ChannelId>,
    scene: Option<SceneLog>,
    timing_channel: ChannelId,
    timing_sequence: u32,
    timing: OwnTiming,
    flushing: FlushSchedule,
    /// The headers of the navigation samples written in this pass.
    nav: Vec<Header>,
    /// The simulation time of the newest navigation sample written in this pass, ns: the
    /// cycles the logger reports written are the navigation cycles, so the flush by simulation
    /// time follows them (another topic's newer sample, read after the navigation state while
    /// the loop ran on, would claim a flush that the navigation states have not had).
    newest_nav_sim_ns: Option<u64>,
}

/// The flush intervals of `config`, ns: wall time and simulation time.
fn intervals(config: &LoggerProcessConfig) -> Result<(u64, u64), IntervalError> {
    Ok((
        interval_ns("flush_interval_s", config.flush_interval_s)?,
        interval_ns("flush_interval_sim_s", config.flush_interval_sim_s)?,
    ))
}

impl Recorder<BufWriter<File>> {
    /// Creates the file of `config` (it must not exist yet) and starts its log; see
    /// [`Recorder::new`]. The configuration's intervals are checked before the file is made.
    pub fn create(
        config: &LoggerProcessConfig,
        realtime_minus_monotonic_ns: i64,
        now_ns: u64,
    ) -> Result<Recorder<BufWriter<File>>, RecordError> {
        intervals(config)?;
        let sink = McapSink::create(&config.path, SinkOptions::default()).map_err(|source| {
            RecordError::Create {
                path: config.path.clone(),
                source,
            }
        })?;
        Recorder::new(sink, config, realtime_minus_monotonic_ns, now_ns)
    }
}

impl<W: Write + Seek> Recorder<W> {
    /// Starts the log of `config` in `sink` at `now_ns` (ns of CLOCK_MONOTONIC, the start of
    /// the flush schedule): the `run` and time metadata (a wall-clock log's times are its
    /// samples' publish stamps moved by `realtime_minus_monotonic_ns`), then every channel.
    pub fn new(
        mut sink: McapSink<W>,
        config: &LoggerProcessConfig,
        realtime_minus_monotonic_ns: i64,
        now_ns: u64,
    ) -> Result<Recorder<W>, RecordError> {
        let (flush_ns, flush_sim_ns) = intervals(config)?;
        sink.add_metadata(auv_vocabulary::log_metadata::RUN, config.metadata.clone())?;
        let time = match config.log_clock {
            LogClock::Simulation => TimeBase::Simulation,
            LogClock::Wall => TimeBase::Wall {
                realtime_minus_monotonic_ns,
            },
        };
        sink.add_metadata(TIME_METADATA, time.metadata())?;
        let mut channels = Channels {
            sink: &mut sink,
            topics: Vec::new(),
            log_lines: None,
        };
        ipc_types::for_each_topic(&mut channels)?;
        let (topics, log_lines) = (channels.topics, channels.log_lines);
        let scene = match config.scene.clone() {
            Some(c) => Some(SceneLog::open(&mut sink, Scene::new(c, time)?)?),
            None => None,
        };
        let own = StageTiming::service_name(ProcessKind::Logger);
        let timing_channel = sink.add_json_topic_for::<StageTiming>(&own)?;
        Ok(Recorder {
            sink,
            time,
            topics,
            log_lines,
            scene,
            timing_channel,
            timing_sequence: 0,
            timing: OwnTiming::default(),
            flushing: FlushSchedule::new(flush_ns, flush_sim_ns, now_ns),
            nav: Vec::new(),
            newest_nav_sim_ns: None,
        })
    }

    /// The key of the samples of topic instance `name` (its service name).
    pub fn key(&self, name: &str) -> Result<usize, RecordError> {
        self.topics
            .iter()
            .position(|t| t.name == name)
            .ok_or_else(|| RecordError::UnknownTopic(name.to_string()))
    }

    /// Writes `sample` of the topic of `key` and hands it to the scene. A cycle already
    /// written on a topic with one sample per cycle is left out (a process restarted where the
    /// run stood publishes it again); an event is written with its log line.
    pub fn write<T: Topic>(&mut self, key: usize, sample: &T) -> Result<(), RecordError> {
        let topic = self
            .topics
            .get_mut(key)
            .ok_or(RecordError::UnknownKey(key))?;
        let any: &dyn Any = sample;
        if let Some(event) = any.downcast_ref::<SupervisorEvent>() {
            let log_lines = self.log_lines.ok_or(RecordError::UnknownKey(key))?;
            let time = self.time.log_time_ns(&event.header);
            let line = event_line(event, time);
            let sequence = topic.sequence;
            topic.sequence = sequence.wrapping_add(1);
            self.sink
                .write_json(topic.channel, sequence, time, time, event)?;
            self.sink
                .write_json(log_lines, sequence, time, time, &line)?;
            return Ok(());
        }
        let header = sample.header();
        if T::ONE_PER_CYCLE && !topic.cycles.admit(header.cycle) {
            return Ok(());
        }
        let time = self.time.log_time_ns(header);
        let sequence = topic.sequence;
        topic.sequence = sequence.wrapping_add(1);
        self.sink
            .write_json(topic.channel, sequence, time, time, sample)?;
        if T::NAME == NavState::NAME {
            self.nav.push(*header);
            let sim_ns = TimeBase::Simulation.log_time_ns(header);
            self.newest_nav_sim_ns = self.newest_nav_sim_ns.max(Some(sim_ns));
        }
        if let Some(scene) = self.scene.as_mut() {
            scene.scene.feed(sample);
        }
        Ok(())
    }

    /// Ends a pass whose samples were received at `received_ns`: writes the scene updates they
    /// complete, flushes when a flush is due, and writes (and returns, for the process to
    /// publish) one timing sample of the logger's for each navigation state written, each
    /// charged its share of the pass's time. `clock` reads CLOCK_MONOTONIC, ns: when the flush
    /// is judged and when the samples are in the file (or its open chunk). A cycle the logger
    /// reports written is in the file (up to the flush interval), so a logger killed right
    /// after it loses no more than that.
    pub fn end_pass(
        &mut self,
        received_ns: u64,
        mut clock: impl FnMut() -> u64,
    ) -> Result<Vec<StageTiming>, RecordError> {
        if let Some(scene) = self.scene.as_mut() {
            scene.write_ready(&mut self.sink)?;
        }
        if self.flushing.due(clock(), self.newest_nav_sim_ns.take()) {
            self.sink.flush()?;
        }
        let sent_ns = clock();
        let nav = std::mem::take(&mut self.nav);
        let samples = self.timing.samples(&nav, received_ns, sent_ns);
        for sample in &samples {
            let time = self.time.log_time_ns(&sample.header);
            self.sink.write_json(
                self.timing_channel,
                self.timing_sequence,
                time,
                time,
                sample,
            )?;
            self.timing_sequence = self.timing_sequence.wrapping_add(1);
        }
        Ok(samples)
    }

    /// Wall time from `now_ns` until the next flush is due (at least 1 ns).
    pub fn until_flush(&self, now_ns: u64) -> Duration {
        self.flushing.until_due(now_ns)
    }

    /// Writes the scene's last updates and finishes the file.
    pub fn finish(mut self) -> Result<LogSummary, RecordError> {
        if let Some(scene) = self.scene.as_mut() {
            scene.write_finished(&mut self.sink)?;
        }
        Ok(self.sink.finish()?)
    }

    /// [`Recorder::finish`] that hands back the sink's writer too.
    pub fn finish_into_inner(mut self) -> Result<(LogSummary, W), RecordError> {
        if let Some(scene) = self.scene.as_mut() {
            scene.write_finished(&mut self.sink)?;
        }
        Ok(self.sink.finish_into_inner()?)
    }
}

/// Adds a channel for every instance of every topic but the logger's own, in the order of
/// `ipc_types::for_each_topic`, and the log lines' channel after the events'.
struct Channels<'a, W: Write + Seek> {
    sink: &'a mut McapSink<W>,
    topics: Vec<TopicChannel>,
    log_lines: Option<ChannelId>,
}

impl<W: Write + Seek> TopicVisitor for Channels<'_, W> {
    type Error = LogError;
    fn visit<T: Topic>(&mut self) -> Result<(), LogError> {
        for (publisher, name) in T::instances() {
            if publisher == ProcessKind::Logger {
                continue;
            }
            let channel = self.sink.add_json_topic_for::<T>(&name)?;
            if TypeId::of::<T>() == TypeId::of::<SupervisorEvent>() {
                self.log_lines = Some(self.sink.add_json_topic(
                    LOG_TOPIC,
                    foxglove::LOG_SCHEMA_NAME,
                    &foxglove::log_schema(),
                )?);
            }
            self.topics.push(TopicChannel {
                name,
                channel,
                sequence: 0,
                cycles: CycleFilter::default(),
            });
        }
        Ok(())
    }
}
