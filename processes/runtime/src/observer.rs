//! The loop of an observer, a process that reads what a run publishes on a poll instead of
//! being woken by it ([`run_observer`]), its decisions the pure [`ObserverPasses`].

use crate::clock::monotonic_ns;
use crate::error::RuntimeError;
use crate::node::observer_behind;
use crate::signals::stop_requested;
use crate::wait::{wait_any, WaitOutcome, Wakeable};
use std::ops::ControlFlow;
use std::time::Duration;

/// What one pass of an observer over its inputs read.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct ObserverPass {
    /// Every sample it read.
    pub samples: usize,
    /// The samples of the topic that counts the cycles (the navigation state) it read: more
    /// than [`observer_behind`] allows, and the observer is behind the loop.
    pub cycles: usize,
}

/// The part of an observer that is its own: what a pass over its inputs does, how long it may
/// sleep, what wakes it. [`run_observer`] does the rest.
pub trait Observer {
    type Error: From<RuntimeError>;
    /// What a pass that ends the observation ends it with.
    type End;
    /// Whether a stop first reads what is still queued (passes until one reads nothing) or
    /// ends the observation at once.
    const DRAIN_ON_STOP: bool;
    /// Reads everything queued at `now_ns` (ns of CLOCK_MONOTONIC) and acts on it; `Break`
    /// ends the observation.
    fn pass(&mut self, now_ns: u64) -> Result<ControlFlow<Self::End, ObserverPass>, Self::Error>;
    /// The longest sleep after a pass at `now_ns` (until its next flush, or its next check of
    /// other processes, is due); the poll interval shortens it.
    fn sleep_limit(&self, now_ns: u64) -> Duration;
    /// What may end its sleep early beside a stop (an observer's inputs wake no one; a child's
    /// pidfd does).
    fn wakeables(&self) -> Vec<&dyn Wakeable>;
}

/// Runs `observer` pass after pass until a pass ends it (`Some` of what it ended with) or a
/// stop does (`None`, after the drain when the observer asks for one,
/// [`Observer::DRAIN_ON_STOP`]). Between passes it sleeps for the poll interval of its
/// [`crate::ProcessSettings`] or less ([`Observer::sleep_limit`]), unless a pass found it
/// behind ([`observer_behind`]): then it reads on at once. The decisions are
/// [`ObserverPasses`]'. `poll`: the poll interval of the observer's settings
/// ([`crate::ProcessSettings::poll_interval`]).
pub fn run_observer<O: Observer>(
    poll: Option<Duration>,
    observer: &mut O,
) -> Result<Option<O::End>, O::Error> {
    let mut passes = ObserverPasses::new(poll, O::DRAIN_ON_STOP);
    let mut observed = Observed::Pass(match observer.pass(monotonic_ns())? {
        ControlFlow::Break(end) => return Ok(Some(end)),
        ControlFlow::Continue(pass) => pass,
    });
    loop {
        let limit = observer.sleep_limit(monotonic_ns());
        match passes.next(observed, stop_requested(), limit) {
            ObserverStep::Read => {}
            ObserverStep::Sleep(timeout) => {
                if wait_any(&observer.wakeables(), Some(timeout))? == WaitOutcome::Stop {
                    observed = Observed::Stop;
                    continue;
                }
            }
            ObserverStep::Finish => return Ok(None),
        }
        observed = Observed::Pass(match observer.pass(monotonic_ns())? {
            ControlFlow::Break(end) => return Ok(Some(end)),
            ControlFlow::Continue(pass) => pass,
        });
    }
}

/// What an observer saw since its last decision.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Observed {
    /// A pass over its inputs read this.
    Pass(ObserverPass),
    /// Its sleep ended with a stop.
    Stop,
}

/// What an observer does next.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ObserverStep {
    /// Pass over the inputs again at once.
    Read,
    /// Sleep this long (or until woken or stopped), then pass over the inputs.
    Sleep(Duration),
    /// Stopped, and drained if it drains: the observation is over.
    Finish,
}

/// The decisions of [`run_observer`], pass by pass, without its inputs or its clock.
///
/// An observer that keeps up sleeps between passes, for its sleep limit or its poll interval,
/// whichever is shorter; one whose pass found a backlog ([`observer_behind`]) reads again at
/// once, unless a stop has come. A stop, seen after a pass or ending a sleep, ends the
/// observation, or first starts the drain: passes until one reads nothing.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ObserverPasses {
    poll: Option<Duration>,
    drain_on_stop: bool,
    draining: bool,
}

impl ObserverPasses {
    /// The passes of an observer that polls every `poll` (`None`: its inputs wake it) and, when
    /// `drain_on_stop`, reads what is queued before a stop ends it.
    pub fn new(poll: Option<Duration>, drain_on_stop: bool) -> ObserverPasses {
        ObserverPasses {
            poll,
            drain_on_stop,
            draining: false,
        }
    }

    /// What to do after `observed`, with a stop requested or not, when the observer may sleep
    /// `sleep_limit` at most.
    pub fn next(
        &mut self,
        observed: Observed,
        stop_requested: bool,
        sleep_limit: Duration,
    ) -> ObserverStep {
        let pass = match observed {
            Observed::Pass(pass) if self.draining => {
                return if pass.samples > 0 {
                    ObserverStep::Read
                } else {
                    ObserverStep::Finish
                };
            }
            Observed::Pass(pass) if !stop_requested => pass,
            _ if self.drain_on_stop => {
                self.draining = true;
                return ObserverStep::Read;
            }
            _ => return ObserverStep::Finish,
        };
        if observer_behind(pass.cycles) {
            return ObserverStep::Read;
        }
        ObserverStep::Sleep(self.poll.map_or(sleep_limit, |poll| sleep_limit.min(poll)))
    }
}
