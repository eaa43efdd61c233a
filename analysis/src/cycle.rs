//! The samples of one control cycle, as the metrics read them: [`Cycle`].

use ipc_types::{FinCommand, Guidance, NavState, ObstacleTracks, ObstacleTruth};

/// The samples of one control cycle the metrics read, as the supervisor gathers them live and
/// the report reads them from a log; a sample the cycle lacks (a stage skipped it, was down or
/// the log lost it) is `None`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Cycle {
    pub nav: Option<NavState>,
    pub truth: Option<ObstacleTruth>,
    pub tracks: Option<ObstacleTracks>,
    pub guidance: Option<Guidance>,
    pub fin: Option<FinCommand>,
}

impl Cycle {
    /// Whether the five samples the loop produces every cycle are there. The tracks count: a
    /// reader that takes the topics one after the other (the supervisor, live) can find a
    /// cycle's guidance and fin command, published after its tracks, before it reads the
    /// tracks, and a cycle closed then would lose its estimation sample.
    pub fn complete(&self) -> bool {
        self.nav.is_some()
            && self.truth.is_some()
            && self.tracks.is_some()
            && self.guidance.is_some()
            && self.fin.is_some()
    }

    /// Whether samples of topic `T` belong to a cycle (see [`Cycle::feed`]).
    pub fn takes<T: ipc_types::Topic>() -> bool {
        let t = std::any::TypeId::of::<T>();
        [
            std::any::TypeId::of::<NavState>(),
            std::any::TypeId::of::<ObstacleTruth>(),
            std::any::TypeId::of::<ObstacleTracks>(),
            std::any::TypeId::of::<Guidance>(),
            std::any::TypeId::of::<FinCommand>(),
        ]
        .contains(&t)
    }

    /// Takes any topic's sample into the cycle if it is one of the cycle's (true), so a reader
    /// can hand it every topic it reads without knowing which the metrics use.
    pub fn feed<T: ipc_types::Topic>(&mut self, sample: &T) -> bool {
        let sample: &dyn std::any::Any = sample;
        if let Some(s) = sample.downcast_ref::<NavState>() {
            self.nav = Some(*s);
        } else if let Some(s) = sample.downcast_ref::<ObstacleTruth>() {
            self.truth = Some(*s);
        } else if let Some(s) = sample.downcast_ref::<ObstacleTracks>() {
            self.tracks = Some(*s);
        } else if let Some(s) = sample.downcast_ref::<Guidance>() {
            self.guidance = Some(*s);
        } else if let Some(s) = sample.downcast_ref::<FinCommand>() {
            self.fin = Some(*s);
        } else {
            return false;
        }
        true
    }
}
