//! The transport floor: one sample bounced between two processes over raw iceoryx2, with the
//! defaults of iceoryx2 and nothing of the stack's own (no validation, no timing, no history),
//! so a benchmark can put the stack's latencies beside what shared memory itself costs.

use crate::{iceoryx_config, stop_requested, RunId, RuntimeError};
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;
use iceoryx2::service::port_factory::publish_subscribe;
use ipc_types::NavState;

/// The service a ping travels on; the pong comes back on [`PONG_SERVICE`]. Benchmark-only: no
/// process of a run opens them.
pub const PING_SERVICE: &str = "auv/bench/ping";
/// The service a pong travels on.
pub const PONG_SERVICE: &str = "auv/bench/pong";

/// How an end waits for the other's sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FloorWait {
    /// Polls the subscriber, yielding the CPU between polls (on a core of its own a yield
    /// returns at once: a busy poll).
    Poll,
    /// Sleeps on the event service until the other end notifies.
    Event,
}

/// Which end of the ping-pong this is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FloorRole {
    /// Sends pings and times the round trips.
    Ping,
    /// Sends every ping back.
    Pong,
}

/// One end of the floor ping-pong. The payload is a [`NavState`], the stack's most frequent
/// sample.
pub struct FloorEnd {
    _node: iceoryx2::node::Node<ipc::Service>,
    send_service: publish_subscribe::PortFactory<ipc::Service, NavState, ()>,
    receive_service: publish_subscribe::PortFactory<ipc::Service, NavState, ()>,
    publisher: Publisher<ipc::Service, NavState, ()>,
    subscriber: Subscriber<ipc::Service, NavState, ()>,
    notifier: Notifier<ipc::Service>,
    listener: Listener<ipc::Service>,
    wait: FloorWait,
}

fn floor_error(what: &str, e: impl std::fmt::Debug) -> RuntimeError {
    RuntimeError::Setup(format!("floor {what}: {e:?}"))
}

impl FloorEnd {
    /// Joins the ping-pong of `run` as `role`.
    pub fn open(run: &RunId, role: FloorRole, wait: FloorWait) -> Result<FloorEnd, RuntimeError> {
        let config = iceoryx_config(run)?;
        let node = NodeBuilder::new()
            .config(&config)
            .create::<ipc::Service>()
            .map_err(|e| floor_error("node", e))?;
        let (send, receive) = match role {
            FloorRole::Ping => (PING_SERVICE, PONG_SERVICE),
            FloorRole::Pong => (PONG_SERVICE, PING_SERVICE),
        };
        let service = |name: &str| -> Result<_, RuntimeError> {
            let name = ServiceName::new(name).map_err(|e| floor_error(name, e))?;
            let data = node
                .service_builder(&name)
                .publish_subscribe::<NavState>()
                .open_or_create()
                .map_err(|e| floor_error("service", e))?;
            let event = node
                .service_builder(&name)
                .event()
                .event_id_max_value(crate::node::EVENT_ID_MAX)
                .open_or_create()
                .map_err(|e| floor_error("event", e))?;
            Ok((data, event))
        };
        let (send_data, send_event) = service(send)?;
        let (receive_data, receive_event) = service(receive)?;
        Ok(FloorEnd {
            publisher: send_data
                .publisher_builder()
                .create()
                .map_err(|e| floor_error("publisher", e))?,
            subscriber: receive_data
                .subscriber_builder()
                .create()
                .map_err(|e| floor_error("subscriber", e))?,
            notifier: send_event
                .notifier_builder()
                .create()
                .map_err(|e| floor_error("notifier", e))?,
            listener: receive_event
                .listener_builder()
                .create()
                .map_err(|e| floor_error("listener", e))?,
            _node: node,
            send_service: send_data,
            receive_service: receive_data,
            wait,
        })
    }

    /// Whether the other end has joined both services.
    pub fn connected(&self) -> bool {
        use iceoryx2::port::update_connections::UpdateConnections;
        let joined = self.send_service.dynamic_config().number_of_subscribers() > 0
            && self.receive_service.dynamic_config().number_of_publishers() > 0;
        joined && self.publisher.update_connections().is_ok()
    }

    /// Sends `sample` (and, when waiting on events, wakes the other end).
    pub fn send(&self, sample: &NavState) -> Result<(), RuntimeError> {
        self.publisher
            .send_copy(*sample)
            .map_err(|e| floor_error("send", e))?;
        if self.wait == FloorWait::Event {
            self.notifier
                .notify()
                .map_err(|e| floor_error("notify", e))?;
        }
        Ok(())
    }

    /// Waits for the other end's next sample; `None` when a stop was requested.
    pub fn receive(&self) -> Result<Option<NavState>, RuntimeError> {
        loop {
            if let Some(sample) = self
                .subscriber
                .receive()
                .map_err(|e| floor_error("receive", e))?
            {
                return Ok(Some(*sample.payload()));
            }
            if stop_requested() {
                return Ok(None);
            }
            match self.wait {
                FloorWait::Poll => std::thread::yield_now(),
                FloorWait::Event => {
                    self.listener
                        .timed_wait(|_| {}, std::time::Duration::from_millis(100))
                        .map_err(|e| floor_error("wait", e))?;
                }
            }
        }
    }
}
