//! Every topic of a run as one observer's inputs: [`Taps`] reads every instance of every topic
//! but the process's own and hands each sample to a [`TapSink`] (the logger's file).

use crate::error::RuntimeError;
use crate::node::{Input, Node};
use crate::wait::Wakeable;
use ipc_types::{ProcessKind, Topic, TopicVisitor};

/// What takes the samples of [`Taps`].
pub trait TapSink {
    type Error: From<RuntimeError>;
    /// The tap of topic `T`'s instance `name` (its service name) is opening; returns the key its
    /// samples come with.
    fn open<T: Topic>(&mut self, name: &str) -> Result<usize, Self::Error>;
    /// A sample of the tap opened with `key`.
    fn sample<T: Topic>(&mut self, key: usize, sample: &T) -> Result<(), Self::Error>;
}

/// One topic instance's input and its key.
trait Tap<S: TapSink> {
    /// Hands every queued sample to `sink`, oldest first; returns how many valid samples
    /// arrived. After a failure the rest are read but not handed on.
    fn drain(&mut self, sink: &mut S) -> Result<usize, S::Error>;
    fn wakeable(&self) -> &dyn Wakeable;
}

struct TopicTap<T: Topic> {
    input: Input<T>,
    key: usize,
}

impl<T: Topic, S: TapSink> Tap<S> for TopicTap<T> {
    fn drain(&mut self, sink: &mut S) -> Result<usize, S::Error> {
        let mut result = Ok(());
        let key = self.key;
        let count = self.input.receive_each(|sample| {
            if result.is_ok() {
                result = sink.sample(key, sample);
            }
        })?;
        result?;
        Ok(count)
    }

    fn wakeable(&self) -> &dyn Wakeable {
        &self.input
    }
}

/// A reader of every instance of every topic of `ipc_types::for_each_topic`, in that order, but
/// the instances this process publishes itself (a process never reads its own samples back).
pub struct Taps<S: TapSink> {
    taps: Vec<Box<dyn Tap<S>>>,
}

impl<S: TapSink> Taps<S> {
    /// Subscribes to every topic instance, telling `sink` of each ([`TapSink::open`]).
    pub fn open(node: &Node, sink: &mut S) -> Result<Taps<S>, S::Error> {
        struct Open<'a, S: TapSink> {
            node: &'a Node,
            sink: &'a mut S,
            taps: Vec<Box<dyn Tap<S>>>,
        }
        impl<S: TapSink> TopicVisitor for Open<'_, S> {
            type Error = S::Error;
            fn visit<T: Topic>(&mut self) -> Result<(), S::Error> {
                let own: ProcessKind = self.node.process();
                for (publisher, _) in T::instances() {
                    if publisher != own {
                        let input = self.node.subscriber_of::<T>(publisher)?;
                        let key = self.sink.open::<T>(input.name())?;
                        self.taps.push(Box::new(TopicTap { input, key }));
                    }
                }
                Ok(())
            }
        }
        let mut open = Open {
            node,
            sink,
            taps: Vec::new(),
        };
        ipc_types::for_each_topic(&mut open)?;
        Ok(Taps { taps: open.taps })
    }

    /// Hands every queued sample to `sink`, one topic instance after the other in the order they
    /// were opened; returns how many valid samples arrived.
    pub fn drain(&mut self, sink: &mut S) -> Result<usize, S::Error> {
        let mut total = 0;
        for tap in &mut self.taps {
            total += tap.drain(sink)?;
        }
        Ok(total)
    }

    /// The inputs, for a wait.
    pub fn wakeables(&self) -> Vec<&dyn Wakeable> {
        self.taps.iter().map(|t| t.wakeable()).collect()
    }
}
