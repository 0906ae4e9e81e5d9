//! The two iceoryx2 services a topic is made of (publish-subscribe and
//! event), opened with the topic's QoS, and who is attached to them.
use super::error::{TransportError, open_err};
use crate::msg::Sample;
use crate::topics::{MAX_NODES, Topic};
use iceoryx2::prelude::*;
use iceoryx2::service::port_factory::PortFactory as _;
use iceoryx2::service::port_factory::publish_subscribe::PortFactory;

/// Event id sent with every sample.
pub(super) const EVENT_SAMPLE: usize = 0;
/// Event id iceoryx2 sends when a dead publisher's resources are reclaimed.
pub(super) const EVENT_PUBLISHER_DEAD: usize = 1;

pub(super) type PubSubService<T> = PortFactory<ipc::Service, T, ()>;

/// Opens (or creates) the publish-subscribe service of `topic` with its QoS.
pub(super) fn open_pubsub<T: Sample>(
    node: &Node<ipc::Service>,
    topic: &'static Topic<T>,
) -> Result<PubSubService<T>, TransportError> {
    pubsub_builder(node, topic, true)
}

/// The only place the publish-subscribe builder chain is written; `create`
/// false only opens an existing service.
fn pubsub_builder<T: Sample>(
    node: &Node<ipc::Service>,
    topic: &'static Topic<T>,
    create: bool,
) -> Result<PubSubService<T>, TransportError> {
    let err = open_err(topic.name);
    let name = ServiceName::new(topic.name).map_err(|e| err(&e))?;
    let q = topic.qos;
    let builder = node
        .service_builder(&name)
        .publish_subscribe::<T>()
        .max_publishers(q.max_publishers)
        .max_subscribers(q.max_subscribers)
        .max_nodes(MAX_NODES)
        .history_size(q.history)
        .subscriber_max_buffer_size(q.subscriber_buffer.max(RECORDER_BUFFER))
        // A subscriber holds one sample at a time while draining.
        .subscriber_max_borrowed_samples(2)
        // Never block the publisher: the newest data matters most.
        .enable_safe_overflow(true);
    if create {
        builder.open_or_create().map_err(|e| err(&e))
    } else {
        builder.open().map_err(|e| err(&e))
    }
}

/// Queue depth of a recorder's subscription ([`Subscriber::recording`](super::Subscriber::recording)):
/// 32 samples ride out a recorder held up for 30 ms with a 1 kHz topic at a
/// time-scale of 1, or a 25 Hz one at 40x. It costs each publisher shared
/// memory for 32 samples per possible subscriber.
pub const RECORDER_BUFFER: usize = 32;

/// Who is attached to a topic right now.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Presence {
    /// Publishers (dead ones count until their node is cleaned up).
    pub publishers: usize,
    /// Subscribers.
    pub subscribers: usize,
}

/// Who is attached to `topic` in `node`'s domain; `None` when the topic does
/// not exist. Creates nothing.
pub fn presence<T: Sample>(
    node: &Node<ipc::Service>,
    topic: &'static Topic<T>,
) -> Result<Option<Presence>, TransportError> {
    let err = open_err(topic.name);
    let name = ServiceName::new(topic.name).map_err(|e| err(&e))?;
    let exists = <ipc::Service as iceoryx2::service::Service>::does_exist(
        &name,
        node.config(),
        MessagingPattern::PublishSubscribe,
    )
    .map_err(|e| err(&e))?;
    if !exists {
        return Ok(None);
    }
    let service = pubsub_builder(node, topic, false)?;
    let dynamic = service.dynamic_config();
    Ok(Some(Presence {
        publishers: dynamic.number_of_publishers(),
        subscribers: dynamic.number_of_subscribers(),
    }))
}

pub(super) fn open_event<T>(
    node: &Node<ipc::Service>,
    topic: &'static Topic<T>,
) -> Result<iceoryx2::service::port_factory::event::PortFactory<ipc::Service>, TransportError> {
    let err = open_err(topic.name);
    let name = ServiceName::new(topic.name).map_err(|e| err(&e))?;
    let q = topic.qos;
    node.service_builder(&name)
        .event()
        .max_notifiers(q.max_publishers)
        .max_listeners(q.max_subscribers)
        .max_nodes(MAX_NODES)
        .event_id_max_value(EVENT_PUBLISHER_DEAD)
        // Wakes subscribers when a crashed publisher is reaped, so they can
        // report it at once instead of waiting for a deadline.
        .notifier_dead_event(EventId::new(EVENT_PUBLISHER_DEAD))
        .open_or_create()
        .map_err(|e| err(&e))
}
