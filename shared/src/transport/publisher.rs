//! The publishing end of a topic.
use super::error::{TransportError, open_err};
use super::service::{EVENT_SAMPLE, open_event, open_pubsub};
use crate::clock::stamp::Stamp;
use crate::msg::{Header, Sample};
use crate::topics::Topic;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::prelude::*;

/// Publishes one topic; stamps every sample with a sequence number.
pub struct Publisher<T: Sample> {
    topic: &'static Topic<T>,
    publisher: iceoryx2::port::publisher::Publisher<ipc::Service, T, ()>,
    notifier: Option<Notifier<ipc::Service>>,
    next_seq: u64,
}

impl<T: Sample> Publisher<T> {
    /// A publisher on `topic` for `node`.
    pub fn new(
        node: &Node<ipc::Service>,
        topic: &'static Topic<T>,
    ) -> Result<Self, TransportError> {
        let err = open_err(topic.name);
        let service = open_pubsub(node, topic)?;
        let publisher = service
            .publisher_builder()
            .max_loaned_samples(1)
            .create()
            .map_err(|e| err(&e))?;
        let notifier = if topic.qos.notify {
            let event = open_event(node, topic)?;
            Some(
                event
                    .notifier_builder()
                    .default_event_id(EventId::new(EVENT_SAMPLE))
                    .create()
                    .map_err(|e| err(&e))?,
            )
        } else {
            None
        };
        Ok(Self {
            topic,
            publisher,
            notifier,
            next_seq: 0,
        })
    }

    /// Sets `value`'s header (next sequence number, `stamp`), sends it and
    /// wakes the listeners. Returns the sequence number used.
    pub fn publish(&mut self, mut value: T, stamp: Stamp) -> Result<u64, TransportError> {
        let seq = self.next_seq;
        *value.header_mut() = Header {
            seq,
            stamp_ns: stamp.ns(),
        };
        let err = |e: &dyn core::fmt::Debug| TransportError::Publish {
            topic: self.topic.name,
            cause: format!("{e:?}"),
        };
        let sample = self.publisher.loan_uninit().map_err(|e| err(&e))?;
        sample.write_payload(value).send().map_err(|e| err(&e))?;
        self.next_seq += 1;
        if let Some(notifier) = &self.notifier {
            notifier.notify().map_err(|e| err(&e))?;
        }
        Ok(seq)
    }

    /// The sequence number the next sample will carry.
    pub fn next_seq(&self) -> u64 {
        self.next_seq
    }

    /// The topic.
    pub fn topic(&self) -> &'static Topic<T> {
        self.topic
    }
}
