//! The receiving end of a topic, and what its sequence numbers tell.
use super::error::{TransportError, open_err};
use super::service::{RECORDER_BUFFER, open_event, open_pubsub};
use super::wait::Input;
use crate::msg::Sample;
use crate::topics::Topic;
use core::cell::Cell;
use iceoryx2::identifiers::UniquePublisherId;
use iceoryx2::port::listener::Listener;
use iceoryx2::prelude::*;

/// What a subscriber has seen, from sequence numbers.
#[derive(Debug, Default, Clone, Copy, PartialEq, Eq)]
pub struct ReceiveStats {
    /// Samples received.
    pub received: u64,
    /// Samples missing between received ones (overwritten or never sent).
    pub lost: u64,
    /// Publishers seen after the first: a restarted one, or a second one
    /// (the launcher's stop on `drive/command`).
    pub publisher_restarts: u64,
    /// The last sequence number seen.
    pub last_seq: Option<u64>,
}

/// Subscribes to one topic. Receiving is zero-copy (`drain` hands out
/// references into shared memory); the newest sample is also kept as a copy
/// for callers that only want the latest value.
pub struct Subscriber<T: Sample> {
    topic: &'static Topic<T>,
    subscriber: iceoryx2::port::subscriber::Subscriber<ipc::Service, T, ()>,
    listener: Option<Listener<ipc::Service>>,
    latest: Cell<Option<T>>,
    stats: Cell<ReceiveStats>,
    // Sequence numbers count per publisher: gaps are measured against the
    // same publisher's last sample, so two publishers interleaving are no
    // loss. Fixed slots: accounting runs in the wheel loop's cycle.
    last_by_publisher: Cell<[Option<(UniquePublisherId, u64)>; PUBLISHER_SLOTS]>,
    next_slot: Cell<usize>,
}

const PUBLISHER_SLOTS: usize = 4;

impl<T: Sample> Subscriber<T> {
    /// A subscriber on `topic` for `node` that can sleep in a [`wait_loop`](super::wait_loop)
    /// (it listens for the topic's events, if the topic has them).
    pub fn new(
        node: &Node<ipc::Service>,
        topic: &'static Topic<T>,
    ) -> Result<Self, TransportError> {
        Self::open(node, topic, topic.qos.notify)
    }

    /// A subscriber that only polls. It registers no listener, so
    /// publishers send it no wake-ups and draining it is shared memory
    /// only: what the 1 kHz loop and every fixed-rate poller want.
    pub fn polling(
        node: &Node<ipc::Service>,
        topic: &'static Topic<T>,
    ) -> Result<Self, TransportError> {
        Self::open(node, topic, false)
    }

    /// A polling subscriber with a [`RECORDER_BUFFER`]-deep queue, for a
    /// recorder that must miss nothing while it writes.
    pub fn recording(
        node: &Node<ipc::Service>,
        topic: &'static Topic<T>,
    ) -> Result<Self, TransportError> {
        Self::open_with(node, topic, false, RECORDER_BUFFER)
    }

    fn open(
        node: &Node<ipc::Service>,
        topic: &'static Topic<T>,
        listen: bool,
    ) -> Result<Self, TransportError> {
        Self::open_with(node, topic, listen, topic.qos.subscriber_buffer)
    }

    fn open_with(
        node: &Node<ipc::Service>,
        topic: &'static Topic<T>,
        listen: bool,
        buffer: usize,
    ) -> Result<Self, TransportError> {
        let err = open_err(topic.name);
        let service = open_pubsub(node, topic)?;
        let subscriber = service
            .subscriber_builder()
            .buffer_size(buffer)
            .create()
            .map_err(|e| err(&e))?;
        let listener = if listen {
            let event = open_event(node, topic)?;
            Some(event.listener_builder().create().map_err(|e| err(&e))?)
        } else {
            None
        };
        Ok(Self {
            topic,
            subscriber,
            listener,
            latest: Cell::new(None),
            stats: Cell::new(ReceiveStats::default()),
            last_by_publisher: Cell::new([None; PUBLISHER_SLOTS]),
            next_slot: Cell::new(0),
        })
    }

    /// Visits every pending sample in order, zero-copy; returns how many.
    pub fn drain(&self, mut visit: impl FnMut(&T)) -> Result<usize, TransportError> {
        if let Some(listener) = &self.listener {
            // Events coalesce, so they only say "look"; the samples are
            // what counts. Clearing them keeps the wait loop from spinning.
            let _ = listener.try_wait(|_| {});
        }
        let mut n = 0;
        loop {
            let sample = self
                .subscriber
                .receive()
                .map_err(|e| TransportError::Receive {
                    topic: self.topic.name,
                    cause: format!("{e:?}"),
                })?;
            let Some(sample) = sample else { break };
            let payload: &T = sample.payload();
            self.account(sample.header().publisher_id(), payload.header().seq);
            visit(payload);
            self.latest.set(Some(*payload));
            n += 1;
        }
        Ok(n)
    }

    /// Drains and returns the newest sample seen so far (possibly an older
    /// one when nothing new arrived). Check its age with [`freshness`](crate::clock::freshness).
    pub fn poll_latest(&self) -> Result<Option<T>, TransportError> {
        self.drain(|_| {})?;
        Ok(self.latest.get())
    }

    /// The newest sample seen so far, without receiving.
    pub fn latest(&self) -> Option<T> {
        self.latest.get()
    }

    /// Counters derived from sequence numbers (meaningful for topics with
    /// one publisher at a time).
    pub fn stats(&self) -> ReceiveStats {
        self.stats.get()
    }

    /// The topic.
    pub fn topic(&self) -> &'static Topic<T> {
        self.topic
    }

    fn account(&self, publisher: UniquePublisherId, seq: u64) {
        let mut stats = self.stats.get();
        stats.received += 1;
        let mut slots = self.last_by_publisher.get();
        match slots.iter_mut().flatten().find(|(id, _)| *id == publisher) {
            Some((_, last)) => {
                if seq > *last {
                    stats.lost += seq - *last - 1;
                } else {
                    stats.publisher_restarts += 1;
                }
                *last = seq;
            }
            None => {
                if slots.iter().any(Option::is_some) {
                    stats.publisher_restarts += 1;
                }
                // A free slot, else the one taken longest ago.
                let i = slots.iter().position(Option::is_none).unwrap_or_else(|| {
                    let i = self.next_slot.get();
                    self.next_slot.set((i + 1) % PUBLISHER_SLOTS);
                    i
                });
                slots[i] = Some((publisher, seq));
            }
        }
        self.last_by_publisher.set(slots);
        stats.last_seq = Some(seq);
        self.stats.set(stats);
    }
}

impl<T: Sample> Input for Subscriber<T> {
    fn topic_name(&self) -> &'static str {
        self.topic.name
    }
    fn listener(&self) -> Option<&Listener<ipc::Service>> {
        self.listener.as_ref()
    }
    fn drain_rest(&self) -> Result<usize, TransportError> {
        self.drain(|_| {})
    }
}
