//! Topics as ports: the one place where an iceoryx2 service is built.

use crate::run::{iceoryx_config, RunId};
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;
use iceoryx2::service::port_factory::{event, publish_subscribe};
use ipc_types::{ProcessKind, StageTiming, Topic};

use crate::wait::Wakeable;

type Ipc = iceoryx2::service::ipc::Service;
/// A topic's data service and its wake-up (event) service.
type TopicServices<T> = (
    publish_subscribe::PortFactory<Ipc, T, ()>,
    event::PortFactory<Ipc>,
);

/// Readers a topic accepts beyond its declared subscribers: tools that attach to a live run (a
/// replay, a probe) and a restarted process whose dead predecessor is not yet cleaned up.
const SPARE_SUBSCRIBERS: usize = 2;
/// Samples a reader may hold unread before the publisher waits for it. The pipeline stages read
/// every cycle; the buffer is for the logger, which writes in bursts.
const SUBSCRIBER_BUFFER: usize = 64;
/// Samples of one topic an observer may find in one poll and still go back to sleep: a quarter
/// of its buffer. More, and the loop outruns the poll; the observer reads again at once, so
/// the loop rarely finds its buffer full and waits (see [`observer_behind`]).
const OBSERVER_BACKLOG: usize = SUBSCRIBER_BUFFER / 4;

/// Whether an observer (a reader on a poll, not woken by samples) that just read `samples` of
/// one topic in one poll has fallen behind its publisher and should read again without
/// sleeping. An observer that keeps up finds a cycle or two a poll and sleeps as before; one
/// that is behind keeps reading while there is a backlog, never polling an empty queue.
pub fn observer_behind(samples: usize) -> bool {
    samples >= OBSERVER_BACKLOG
}
/// Nodes that may use one service: the run's six processes, the spares, and slack for a
/// restarted process's predecessor.
const MAX_NODES: usize = 12;
/// The largest event id of a topic's wake-up service. Every wake-up uses the default id 0, and a
/// listener's drain visits every id up to this one (iceoryx2's default is 255: 256 atomic swaps
/// per drain, a few microseconds on every read of every input).
pub(crate) const EVENT_ID_MAX: usize = 0;

use crate::error::RuntimeError;

fn topic_error(topic: &str, what: impl std::fmt::Debug) -> RuntimeError {
    RuntimeError::Topic {
        topic: topic.to_string(),
        what: format!("{what:?}"),
    }
}

/// One process's membership in a run.
pub struct Node {
    node: iceoryx2::node::Node<Ipc>,
    process: ProcessKind,
    run: RunId,
    settings: crate::ProcessSettings,
}

impl Node {
    /// Joins `run` as `process` with default [`crate::ProcessSettings`].
    pub fn new(process: ProcessKind, run: &RunId) -> Result<Node, RuntimeError> {
        Node::with_settings(process, run, crate::ProcessSettings::default())
    }

    /// Joins `run` as `process`. Signal handling stays with [`crate::install_stop_handlers`].
    pub fn with_settings(
        process: ProcessKind,
        run: &RunId,
        settings: crate::ProcessSettings,
    ) -> Result<Node, RuntimeError> {
        let config = iceoryx_config(run)?;
        let name = NodeName::new(process.name())
            .map_err(|e| RuntimeError::Setup(format!("node name: {e:?}")))?;
        let node = NodeBuilder::new()
            .name(&name)
            .config(&config)
            .signal_handling_mode(SignalHandlingMode::Disabled)
            .create::<Ipc>()
            .map_err(|e| RuntimeError::Setup(format!("node {}: {e:?}", process.name())))?;
        Ok(Node {
            node,
            process,
            run: run.clone(),
            settings,
        })
    }

    pub fn process(&self) -> ProcessKind {
        self.process
    }

    pub fn run(&self) -> &RunId {
        &self.run
    }

    pub fn settings(&self) -> &crate::ProcessSettings {
        &self.settings
    }

    fn services<T: Topic>(&self, name: &str) -> Result<TopicServices<T>, RuntimeError> {
        let service_name = ServiceName::new(name).map_err(|e| topic_error(name, e))?;
        let readers = T::SUBSCRIBERS.len() + SPARE_SUBSCRIBERS;
        let data = self
            .node
            .service_builder(&service_name)
            .publish_subscribe::<T>()
            .max_publishers(1)
            .max_subscribers(readers)
            .max_nodes(MAX_NODES)
            .subscriber_max_buffer_size(SUBSCRIBER_BUFFER)
            // The newest samples wait for a reader that joins late: a restarted process picks
            // up the cycle in progress.
            .history_size(T::HISTORY)
            .enable_safe_overflow(false)
            .open_or_create()
            .map_err(|e| topic_error(name, e))?;
        let wake = self
            .node
            .service_builder(&service_name)
            .event()
            .max_notifiers(1)
            .max_listeners(readers)
            .max_nodes(MAX_NODES)
            .event_id_max_value(EVENT_ID_MAX)
            .open_or_create()
            .map_err(|e| topic_error(name, e))?;
        Ok((data, wake))
    }

    /// Opens this process's instance of topic `T` as its only publisher. A second publisher on
    /// the same topic is refused by iceoryx2.
    pub fn publisher<T: Topic>(&self) -> Result<Output<T>, RuntimeError> {
        let name = T::service_name(self.process);
        let (data, wake) = self.services::<T>(&name)?;
        let builder = data.publisher_builder();
        let builder = match self.settings.delivery {
            crate::Delivery::Drop => {
                builder.backpressure_strategy(BackpressureStrategy::DiscardData)
            }
            // iceoryx2 retries while the reader is connected (a dead reader's port is removed
            // by the supervisor's clean-up, which ends the wait); a stop ends it too, so a
            // publisher blocked by a hung reader still exits when told to.
            crate::Delivery::Wait => builder
                .backpressure_strategy(BackpressureStrategy::RetryUntilDelivered)
                .set_backpressure_handler(|_: &iceoryx2::port::BackpressureInfo| {
                    if crate::stop_requested() {
                        iceoryx2::port::BackpressureAction::DiscardData
                    } else {
                        iceoryx2::port::BackpressureAction::Retry
                    }
                }),
        };
        let publisher = builder.create().map_err(|e| topic_error(&name, e))?;
        let notifier = wake
            .notifier_builder()
            .create()
            .map_err(|e| topic_error(&name, e))?;
        Ok(Output {
            publisher,
            notifier,
            name,
        })
    }

    /// Opens topic `T` for reading (the instance published by `T::PUBLISHER`, or by `from` for a
    /// topic every child publishes).
    pub fn subscriber<T: Topic>(&self) -> Result<Input<T>, RuntimeError> {
        let from = match T::PUBLISHER {
            ipc_types::Publisher::One(p) => p,
            ipc_types::Publisher::EachChild => {
                return Err(topic_error(
                    T::NAME,
                    "every child publishes it: use subscriber_of",
                ))
            }
        };
        self.subscriber_of::<T>(from)
    }

    /// Opens the instance of topic `T` that `from` publishes.
    pub fn subscriber_of<T: Topic>(&self, from: ProcessKind) -> Result<Input<T>, RuntimeError> {
        let name = T::service_name(from);
        let (data, wake) = self.services::<T>(&name)?;
        let subscriber = data
            .subscriber_builder()
            .create()
            .map_err(|e| topic_error(&name, e))?;
        // An observer is never woken: it reads on its own schedule.
        let listener = match self.settings.poll_interval() {
            Some(_) => None,
            None => Some(
                wake.listener_builder()
                    .create()
                    .map_err(|e| topic_error(&name, e))?,
            ),
        };
        Ok(Input {
            subscriber,
            listener,
            wake_pending: core::cell::Cell::new(true),
            name,
            latest: None,
            received: 0,
            rejected: 0,
            rejected_cycle: None,
        })
    }

    /// Creates every service of topic `T` and keeps it open, so the settings are fixed before any
    /// child starts and [`Services::missing`] can say who has not joined yet.
    pub fn create_topic<T: Topic>(&self, services: &mut Services) -> Result<(), RuntimeError> {
        for (publisher, name) in T::instances() {
            let (data, wake) = self.services::<T>(&name)?;
            let expected_subscribers = T::subscribers_of(publisher).len();
            services.entries.push(ServiceEntry {
                name,
                publisher,
                expected_subscribers,
                counts: Box::new(move || {
                    let dynamic = data.dynamic_config();
                    let _ = &wake;
                    (
                        dynamic.number_of_publishers(),
                        dynamic.number_of_subscribers(),
                    )
                }),
            });
        }
        Ok(())
    }

    /// Creates every service of every topic of `ipc_types::for_each_topic`: the supervisor's
    /// set-up of a run.
    pub fn create_every_topic(&self, services: &mut Services) -> Result<(), RuntimeError> {
        struct Create<'a> {
            node: &'a Node,
            services: &'a mut Services,
        }
        impl ipc_types::TopicVisitor for Create<'_> {
            type Error = RuntimeError;
            fn visit<T: Topic>(&mut self) -> Result<(), RuntimeError> {
                self.node.create_topic::<T>(self.services)
            }
        }
        ipc_types::for_each_topic(&mut Create {
            node: self,
            services,
        })
    }

    /// The names of the nodes of this run that iceoryx2 sees as dead (their process is gone but
    /// their resources are not yet cleaned up).
    pub fn dead_nodes(&self) -> Vec<String> {
        use iceoryx2::node::NodeView;
        let mut dead = Vec::new();
        let _ = iceoryx2::node::Node::<Ipc>::list(self.node.config(), |state| {
            if let NodeState::Dead(view) = state {
                let name = view
                    .details()
                    .as_ref()
                    .map_or_else(|| "unnamed".to_string(), |d| d.name().to_string());
                dead.push(name);
            }
            CallbackProgression::Continue
        });
        dead
    }

    /// Removes the resources that processes of this run left when they died.
    pub fn cleanup_dead_nodes(&self) -> usize {
        let state = self.node.try_cleanup_dead_nodes();
        state.cleanups as usize
    }
}

struct ServiceEntry {
    name: String,
    publisher: ProcessKind,
    expected_subscribers: usize,
    counts: Box<dyn Fn() -> (usize, usize)>,
}

/// Every service of a run, held open by the supervisor.
#[derive(Default)]
pub struct Services {
    entries: Vec<ServiceEntry>,
}

impl Services {
    /// The services whose publisher or subscribers have not all joined yet, with what is
    /// missing; empty when the run can start.
    pub fn missing(&self) -> Vec<String> {
        self.entries
            .iter()
            .filter_map(|e| {
                let (publishers, subscribers) = (e.counts)();
                (publishers < 1 || subscribers < e.expected_subscribers).then(|| {
                    format!(
                        "{} (publisher {}: {publishers}/1, subscribers {subscribers}/{})",
                        e.name,
                        e.publisher.name(),
                        e.expected_subscribers
                    )
                })
            })
            .collect()
    }

    /// The publishers and subscribers that have joined service `name` (a topic instance's
    /// service name), or `None` when the service is not one of these.
    pub fn joined(&self, name: &str) -> Option<(usize, usize)> {
        self.entries
            .iter()
            .find(|e| e.name == name)
            .map(|e| (e.counts)())
    }
}

/// The publishing end of a topic.
pub struct Output<T: Topic> {
    publisher: Publisher<Ipc, T, ()>,
    notifier: Notifier<Ipc>,
    name: String,
}

impl Output<StageTiming> {
    /// Publishes a timing sample. It wakes its readers only when it reports a dropped output:
    /// that is the one thing a downstream stage must learn at once (it then goes on without
    /// the output instead of waiting for it); everything else in it is read when the reader
    /// next runs, so a cycle costs one wake-up per stage and not two.
    pub fn publish_timing(&self, timing: &StageTiming) -> Result<(), RuntimeError> {
        self.publish_waking(
            timing,
            timing.flags & ipc_types::timing_flags::OUTPUT_DROPPED != 0,
        )
    }
}

impl<T: Topic> Output<T> {
    /// Sends a copy of `sample` with its publish stamp set, then wakes the readers.
    pub fn publish(&self, sample: &T) -> Result<(), RuntimeError> {
        self.publish_waking(sample, true)
    }

    /// [`Output::publish`] that wakes the readers only when `wake` is set: for a sample that is
    /// telemetry, read when the reader next looks, rather than a reason to run.
    pub fn publish_waking(&self, sample: &T, wake: bool) -> Result<(), RuntimeError> {
        let mut value = *sample;
        value.header_mut().publish_ns = crate::clock::monotonic_ns();
        let slot = self
            .publisher
            .loan_uninit()
            .map_err(|e| topic_error(&self.name, e))?;
        slot.write_payload(value)
            .send()
            .map_err(|e| topic_error(&self.name, e))?;
        if wake {
            self.notifier
                .notify()
                .map_err(|e| topic_error(&self.name, e))?;
        }
        Ok(())
    }

    pub fn name(&self) -> &str {
        &self.name
    }

    /// Connects readers that joined since the last publish, hands them the newest sample and
    /// wakes them (a history sample comes with no wake-up of its own).
    pub fn update_connections(&self) -> Result<(), RuntimeError> {
        use iceoryx2::port::update_connections::UpdateConnections;
        self.publisher
            .update_connections()
            .map_err(|e| topic_error(&self.name, e))?;
        self.notifier
            .notify()
            .map_err(|e| topic_error(&self.name, e))?;
        Ok(())
    }
}

/// The reading end of a topic. Samples that fail [`ipc_types::Validate`] are counted and dropped.
pub struct Input<T: Topic> {
    subscriber: Subscriber<Ipc, T, ()>,
    /// `None` for an observer's input, which no publisher wakes.
    listener: Option<Listener<Ipc>>,
    /// A wake-up may be pending: set by [`wait_any`] and at the start, cleared by the drain.
    /// An input drains its listener only then, as a drain costs system calls.
    wake_pending: core::cell::Cell<bool>,
    name: String,
    latest: Option<T>,
    received: u64,
    rejected: u64,
    rejected_cycle: Option<u64>,
}

impl<T: Topic> Wakeable for Input<T> {
    fn wake_fd(&self) -> Option<std::os::fd::BorrowedFd<'_>> {
        use iceoryx2::prelude::FileDescriptorBased;
        let listener = self.listener.as_ref()?;
        // SAFETY: the listener owns the descriptor and keeps it open while it lives, which is
        // longer than this borrow of the input that holds it.
        Some(unsafe {
            std::os::fd::BorrowedFd::borrow_raw(listener.file_descriptor().native_handle())
        })
    }

    fn woken(&self) {
        self.wake_pending.set(true);
    }
}

impl<T: Topic> Input<T> {
    /// Hands every sample that arrived since the last call to `each`, oldest first, and keeps
    /// the newest as [`Input::latest`]. Returns how many valid samples arrived.
    pub fn receive_each(&mut self, mut each: impl FnMut(&T)) -> Result<usize, RuntimeError> {
        // Drain the wake-ups before reading, so a sample that lands after the read leaves its
        // wake-up pending and the next wait returns at once. A wake-up that came without a
        // sample (the sample was read before it) is drained when the wait reports it, at the
        // cost of one wait that returns at once.
        if let Some(listener) = self.listener.as_ref().filter(|_| self.wake_pending.take()) {
            listener
                .try_wait(|_| {})
                .map_err(|e| topic_error(&self.name, e))?;
        }
        let mut count = 0;
        while let Some(sample) = self
            .subscriber
            .receive()
            .map_err(|e| topic_error(&self.name, e))?
        {
            let value = *sample.payload();
            drop(sample);
            match ipc_types::Validate::validate(&value) {
                Ok(()) => {
                    self.received += 1;
                    count += 1;
                    each(&value);
                    self.latest = Some(value);
                }
                Err(error) => {
                    self.rejected += 1;
                    if ipc_types::Validate::validate(value.header()).is_ok() {
                        self.rejected_cycle = Some(value.header().cycle);
                    }
                    tracing::warn!(topic = %self.name, %error, "sample rejected");
                }
            }
        }
        Ok(count)
    }

    /// Reads what arrived, keeping only the newest.
    pub fn refresh(&mut self) -> Result<usize, RuntimeError> {
        self.receive_each(|_| {})
    }

    /// The newest valid sample received.
    pub fn latest(&self) -> Option<&T> {
        self.latest.as_ref()
    }

    pub fn name(&self) -> &str {
        &self.name
    }

    /// Valid samples received so far.
    pub fn received(&self) -> u64 {
        self.received
    }

    /// Samples refused by validation so far.
    pub fn rejected(&self) -> u64 {
        self.rejected
    }

    /// The cycle of the newest refused sample whose header was readable.
    pub fn rejected_cycle(&self) -> Option<u64> {
        self.rejected_cycle
    }
}
