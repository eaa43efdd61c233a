//! The vocabulary of the control stack: every sample that crosses a process boundary and every
//! topic it travels on, defined once.
//!
//! Each sample type ([`NavState`], [`ObstacleTruth`], [`ObstacleTracks`], [`Guidance`],
//! [`FinCommand`], [`StageTiming`], [`SupervisorEvent`], [`RunControl`]) is a fixed-size
//! `#[repr(C)]` struct that iceoryx2 can share without copying (`ZeroCopySend`, with an explicit
//! type name so that two builds agree on it; the derive comes with the default feature `shm`,
//! which a library that only computes on samples leaves off). Each implements [`Topic`], which
//! names the one topic it travels on, the one process that publishes it and the processes that
//! read it; [`for_each_topic`] hands every topic's type to a [`TopicVisitor`]. Every
//! sample starts with a [`Header`] carrying the control cycle `k` and the simulation time.
//!
//! Frames and units: positions are metres in a local NED frame (x north, y east, z down; depth is
//! `z`), angles are radians, Euler angles are zyx (roll, pitch, yaw), body velocities are
//! surge/sway/heave (m/s) and body rates p/q/r (rad/s). Wall-clock stamps are nanoseconds of
//! `CLOCK_MONOTONIC`, which every process on one machine shares.

#[cfg(feature = "shm")]
use iceoryx2::prelude::ZeroCopySend;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

mod check;
mod json;
mod logged;
mod process;
mod samples;
mod topics;

pub use check::{
    SampleError, Validate, FIN_ANGLE_SANITY_LIMIT_RAD, MAX_COORDINATE_M, MAX_RATE_RADPS,
    MAX_SPEED_MPS,
};
pub use json::StampText;
pub use process::ProcessKind;
pub use samples::*;

/// Capacity of every obstacle and track array (stated in `auv-vocabulary`, which the planner's
/// input shares).
pub use auv_vocabulary::MAX_OBSTACLES;

/// Who publishes a topic.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Publisher {
    /// This process alone.
    One(ProcessKind),
    /// Every child process publishes its own instance of the topic, named
    /// `NAME/<process name>` (see [`Topic::service_name`]), so each instance still has a single
    /// publisher.
    EachChild,
}

/// How an injected fault spoils a sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Corruption {
    /// A number of the payload becomes NaN.
    Nan,
    /// A value leaves its range (an angle beyond any fin, a count beyond capacity).
    OutOfRange,
}

/// A layout iceoryx2 can share without copying: `ZeroCopySend` with the feature `shm` (the
/// default, which the runtime enables), nothing without it. A library that only computes on
/// samples (the planner, the sonar, the plant, the autopilot) turns the feature off and so
/// does not build iceoryx2.
#[cfg(feature = "shm")]
pub trait Shareable: ZeroCopySend {}
#[cfg(feature = "shm")]
impl<T: ZeroCopySend> Shareable for T {}
/// A layout iceoryx2 can share without copying: `ZeroCopySend` with the feature `shm` (the
/// default, which the runtime enables), nothing without it.
#[cfg(not(feature = "shm"))]
pub trait Shareable {}
#[cfg(not(feature = "shm"))]
impl<T> Shareable for T {}

/// A sample type and the one topic it travels on.
///
/// The runtime opens services only through this trait, so a topic's name, type, publisher and
/// readers are stated here and nowhere else.
pub trait Topic:
    Shareable
    + Copy
    + Default
    + core::fmt::Debug
    + Serialize
    + serde::de::DeserializeOwned
    + JsonSchema
    + Validate
    + 'static
{
    /// Service name, also the MCAP topic name.
    const NAME: &'static str;
    /// Who publishes it.
    const PUBLISHER: Publisher;
    /// The processes that subscribe to it.
    const SUBSCRIBERS: &'static [ProcessKind];
    /// Samples a reader that joins late (a restarted process) still receives.
    const HISTORY: usize = 1;
    /// Whether the topic carries one sample per control cycle (a reader keeps one per cycle);
    /// the supervisor's orders and events come when they come.
    const ONE_PER_CYCLE: bool = true;
    /// The header of this sample.
    fn header(&self) -> &Header;
    fn header_mut(&mut self) -> &mut Header;

    /// The service name of the instance published by `publisher`: [`Topic::NAME`] for a topic
    /// with one publisher, `NAME/<process>` for one that every child publishes.
    fn service_name(publisher: ProcessKind) -> String {
        match Self::PUBLISHER {
            Publisher::One(_) => Self::NAME.to_string(),
            Publisher::EachChild => format!("{}/{}", Self::NAME, publisher.name()),
        }
    }

    /// The readers of the instance `publisher` publishes: [`Topic::SUBSCRIBERS`] less the
    /// publisher itself (a process never reads its own samples back).
    fn subscribers_of(publisher: ProcessKind) -> Vec<ProcessKind> {
        Self::SUBSCRIBERS
            .iter()
            .copied()
            .filter(|p| *p != publisher)
            .collect()
    }

    /// Spoils the sample the way `how` says (fault injection): a payload number becomes NaN,
    /// or a value leaves its valid range. The header stays readable, so a reader can tell which
    /// cycle it lost.
    fn corrupt(&mut self, how: Corruption);

    /// Every instance of the topic with its publisher.
    fn instances() -> Vec<(ProcessKind, String)> {
        match Self::PUBLISHER {
            Publisher::One(p) => vec![(p, Self::NAME.to_string())],
            Publisher::EachChild => ProcessKind::CHILDREN
                .iter()
                .map(|p| (*p, Self::service_name(*p)))
                .collect(),
        }
    }
}

/// Work done once for each topic's type: see [`for_each_topic`].
pub trait TopicVisitor {
    type Error;
    fn visit<T: Topic>(&mut self) -> Result<(), Self::Error>;
}

/// Hands every topic of a run to `visitor`, one type after the other in a fixed order (the
/// control loop's topics in the loop's order, then the supervisor's, then the timing). This is
/// the list of topics: the supervisor creates, and the logger writes, whatever it holds, so a
/// new topic is its type, its [`Topic`] implementation and a line here.
pub fn for_each_topic<V: TopicVisitor + ?Sized>(visitor: &mut V) -> Result<(), V::Error> {
    visitor.visit::<NavState>()?;
    visitor.visit::<ObstacleTruth>()?;
    visitor.visit::<ObstacleTracks>()?;
    visitor.visit::<Guidance>()?;
    visitor.visit::<FinCommand>()?;
    visitor.visit::<Actuators>()?;
    visitor.visit::<SupervisorEvent>()?;
    visitor.visit::<RunControl>()?;
    visitor.visit::<StageTiming>()?;
    Ok(())
}

#[cfg(test)]
mod properties;
#[cfg(test)]
mod tests;
