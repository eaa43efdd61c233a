//! `auv-logger`: the logger process. It reads every topic of `ipc-types` ([`auv_runtime::Taps`])
//! and hands each sample to [`auv_logger::Recorder`], which writes it into one MCAP file under
//! its topic name, with the 3D scene [`auv_logger::scene::Scene`] draws from them, and closes a
//! chunk at least every [`LoggerProcessConfig::flush_interval_s`] of wall time and every
//! [`LoggerProcessConfig::flush_interval_sim_s`] of simulation time (of the navigation states,
//! the cycles it reports written in its timing). It is an observer
//! ([`auv_runtime::run_observer`]): on SIGTERM it reads what is still queued and finishes the
//! file. Its configuration ([`LoggerProcessConfig`]) comes on standard input.

use auv_logger::{LoggerProcessConfig, Recorder};
use auv_runtime::{Node, Observer, ObserverPass, Output, TapSink, Taps, Wakeable};
use ipc_types::{ProcessKind, StageTiming, Topic};
use std::io::BufWriter;
use std::ops::ControlFlow;
use std::process::ExitCode;
use std::time::Duration;

/// The log, as the taps hand it their samples.
struct Log(Recorder<BufWriter<std::fs::File>>);

impl TapSink for Log {
    type Error = anyhow::Error;

    fn open<T: Topic>(&mut self, name: &str) -> anyhow::Result<usize> {
        Ok(self.0.key(name)?)
    }

    fn sample<T: Topic>(&mut self, key: usize, sample: &T) -> anyhow::Result<()> {
        Ok(self.0.write(key, sample)?)
    }
}

/// The logger: every topic's tap, the log, and its own timing for the supervisor.
struct Logger {
    taps: Taps<Log>,
    log: Log,
    timing: Output<StageTiming>,
}

impl Observer for Logger {
    type Error = anyhow::Error;
    type End = ();
    const DRAIN_ON_STOP: bool = true;

    fn pass(&mut self, now_ns: u64) -> anyhow::Result<ControlFlow<(), ObserverPass>> {
        let samples = self.taps.drain(&mut self.log)?;
        let timing = self.log.0.end_pass(now_ns, auv_runtime::monotonic_ns)?;
        for sample in &timing {
            self.timing.publish_timing(sample)?;
        }
        let cycles = timing.len();
        Ok(ControlFlow::Continue(ObserverPass { samples, cycles }))
    }

    fn sleep_limit(&self, now_ns: u64) -> Duration {
        self.log.0.until_flush(now_ns)
    }

    fn wakeables(&self) -> Vec<&dyn Wakeable> {
        self.taps.wakeables()
    }
}

fn log(node: &Node, config: &LoggerProcessConfig) -> anyhow::Result<()> {
    let offset = auv_runtime::realtime_minus_monotonic_ns();
    let now = auv_runtime::monotonic_ns();
    let mut log = Log(Recorder::create(config, offset, now)?);
    let taps = Taps::open(node, &mut log)?;
    let timing = node.publisher::<StageTiming>()?;
    let mut logger = Logger { taps, log, timing };
    auv_runtime::run_observer(node.settings().poll_interval(), &mut logger)?;
    let summary = logger.log.0.finish()?;
    tracing::info!(messages = summary.message_count, path = %config.path.display(), "log finished");
    Ok(())
}

pub fn main() -> ExitCode {
    auv_runtime::child_main(ProcessKind::Logger, |node, config: LoggerProcessConfig| {
        let result = log(node, &config);
        // A log that failed before a byte of it was written (a full disk) is not left behind.
        let empty = || std::fs::metadata(&config.path).is_ok_and(|m| m.is_file() && m.len() == 0);
        if result.is_err() && empty() {
            let _ = std::fs::remove_file(&config.path);
        }
        result
    })
}
