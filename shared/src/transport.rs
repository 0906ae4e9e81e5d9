//! iceoryx2 publish-subscribe plus events with the project's defaults.
//!
//! Each topic is a publish-subscribe service and an event service of the same
//! name: a publisher writes the sample into shared memory and (if the topic's
//! QoS says so) notifies, so a subscriber can sleep in a [`wait_loop`]
//! instead of polling. QoS comes from [`crate::topics`] only. Safe overflow
//! is always on: a full subscriber queue loses its oldest sample, a publisher
//! never blocks on a slow or dead subscriber.
use crate::clock::Stamp;
use crate::domain::Domain;
use crate::msg::{Header, Sample};
use crate::topics::{MAX_NODES, Topic};
use core::cell::Cell;
use core::ops::ControlFlow;
use core::time::Duration;
use iceoryx2::identifiers::UniquePublisherId;
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::prelude::*;
use iceoryx2::service::port_factory::PortFactory as _;
use iceoryx2::service::port_factory::publish_subscribe::PortFactory;

/// Event id sent with every sample.
const EVENT_SAMPLE: usize = 0;
/// Event id iceoryx2 sends when a dead publisher's resources are reclaimed.
const EVENT_PUBLISHER_DEAD: usize = 1;

/// A transport failure, naming the topic and what iceoryx2 said.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum TransportError {
    /// The process could not join the domain.
    #[error("cannot create a node in domain {domain}: {cause}")]
    Node {
        /// The domain.
        domain: String,
        /// iceoryx2's error.
        cause: String,
    },
    /// A service or port could not be opened.
    #[error("cannot open topic {topic}: {cause}")]
    Open {
        /// The topic.
        topic: &'static str,
        /// iceoryx2's error.
        cause: String,
    },
    /// Sending failed.
    #[error("cannot publish on {topic}: {cause}")]
    Publish {
        /// The topic.
        topic: &'static str,
        /// iceoryx2's error.
        cause: String,
    },
    /// Receiving failed.
    #[error("cannot receive on {topic}: {cause}")]
    Receive {
        /// The topic.
        topic: &'static str,
        /// iceoryx2's error.
        cause: String,
    },
    /// The wait loop failed.
    #[error("wait loop failed: {cause}")]
    Wait {
        /// iceoryx2's error.
        cause: String,
    },
}

fn open_err(topic: &'static str) -> impl Fn(&dyn core::fmt::Debug) -> TransportError {
    move |e| TransportError::Open {
        topic,
        cause: format!("{e:?}"),
    }
}

type PubSubService<T> = PortFactory<ipc::Service, T, ()>;

/// Opens (or creates) the publish-subscribe service of `topic` with its QoS.
fn open_pubsub<T: Sample>(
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

/// Queue depth of a recorder's subscription ([`Subscriber::recording`]):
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

fn open_event<T>(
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
    /// A subscriber on `topic` for `node` that can sleep in a [`wait_loop`]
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
    /// one when nothing new arrived). Check its age with [`freshness`].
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

/// Something a [`wait_loop`] can sleep on.
pub trait Input {
    /// The topic's name, for logs.
    fn topic_name(&self) -> &'static str;
    /// The event listener, if the topic notifies.
    fn listener(&self) -> Option<&Listener<ipc::Service>>;
    /// Drains what the callback left, keeping the newest as `latest`.
    fn drain_rest(&self) -> Result<usize, TransportError>;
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

/// Why the wait loop called back.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Wake {
    /// Input `i` has new samples: drain them (what is left is drained after
    /// the callback, so the next wake-up only reports new data).
    Data(usize),
    /// Input `i`'s publisher died and was reaped.
    PublisherGone(usize),
    /// Input `i` had no sample within its deadline.
    Missed(usize),
    /// The periodic tick.
    Tick,
}

/// How a wait loop ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LoopExit {
    /// SIGINT or SIGTERM.
    Signal,
    /// The callback returned `ControlFlow::Break`.
    Stopped,
}

/// Sleeps until any input has data, misses its deadline, or the tick is due,
/// and calls `on_wake` for each reason. `inputs` pairs each input with an
/// optional deadline. Returns on a termination signal or when `on_wake`
/// breaks. Deadlines and the tick have millisecond resolution (epoll): fine
/// for supervision and 25 Hz work, not for the 1 kHz wheel loop.
pub fn wait_loop(
    inputs: &[(&dyn Input, Option<Duration>)],
    tick: Option<Duration>,
    mut on_wake: impl FnMut(Wake) -> ControlFlow<()>,
) -> Result<LoopExit, TransportError> {
    let wait_err = |e: &dyn core::fmt::Debug| TransportError::Wait {
        cause: format!("{e:?}"),
    };
    let waitset = WaitSetBuilder::new()
        .signal_handling_mode(SignalHandlingMode::HandleTerminationRequests)
        .create::<ipc::Service>()
        .map_err(|e| wait_err(&e))?;
    let mut guards = Vec::with_capacity(inputs.len());
    for (input, deadline) in inputs {
        let listener = input.listener().ok_or_else(|| TransportError::Wait {
            cause: format!(
                "topic {} does not notify; poll it instead",
                input.topic_name()
            ),
        })?;
        let guard = match deadline {
            Some(d) => waitset.attach_deadline(listener, *d),
            None => waitset.attach_notification(listener),
        }
        .map_err(|e| wait_err(&e))?;
        guards.push(guard);
    }
    let tick_guard = match tick {
        Some(period) => Some(waitset.attach_interval(period).map_err(|e| wait_err(&e))?),
        None => None,
    };

    let mut failure = None;
    let mut stopped = false;
    let result = waitset.wait_and_process(|id| {
        let mut wakes: [Option<Wake>; 2] = [None, None];
        if tick_guard.as_ref().is_some_and(|g| id.has_event_from(g)) {
            wakes[0] = Some(Wake::Tick);
        }
        for (i, guard) in guards.iter().enumerate() {
            let input = inputs[i].0;
            if id.has_event_from(guard) {
                let mut gone = false;
                if let Some(listener) = input.listener() {
                    let _ = listener.try_wait(|ev| {
                        if ev.id == EventId::new(EVENT_PUBLISHER_DEAD) {
                            gone = true;
                        }
                    });
                }
                wakes = [gone.then_some(Wake::PublisherGone(i)), Some(Wake::Data(i))];
            } else if id.has_missed_deadline(guard) {
                wakes[0] = Some(Wake::Missed(i));
            } else {
                continue;
            }
            break;
        }
        for wake in wakes.into_iter().flatten() {
            if on_wake(wake).is_break() {
                stopped = true;
                return CallbackProgression::Stop;
            }
            if let Wake::Data(i) = wake
                && let Err(e) = inputs[i].0.drain_rest()
            {
                failure = Some(e);
                return CallbackProgression::Stop;
            }
        }
        CallbackProgression::Continue
    });
    if let Some(e) = failure {
        return Err(e);
    }
    if stopped {
        return Ok(LoopExit::Stopped);
    }
    match result {
        Ok(_) => Ok(LoopExit::Signal),
        Err(e) => Err(wait_err(&e)),
    }
}

/// How old a sample is against its deadline.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Freshness {
    /// Younger than the deadline.
    Fresh {
        /// Its age.
        age: Duration,
    },
    /// Older than the deadline: treat as missing.
    Stale {
        /// Its age.
        age: Duration,
    },
    /// Never received.
    Missing,
}

impl Freshness {
    /// True only for [`Freshness::Fresh`].
    pub fn is_fresh(self) -> bool {
        matches!(self, Freshness::Fresh { .. })
    }
}

/// Judges a sample stamped `stamp` at `now` against `max_age`. A stamp a
/// little ahead of `now` (another process read the clock later) counts as
/// age zero.
pub fn freshness(stamp: Option<Stamp>, now: Stamp, max_age: Duration) -> Freshness {
    match stamp {
        None => Freshness::Missing,
        Some(stamp) => {
            let age = now.since(stamp);
            if age <= max_age {
                Freshness::Fresh { age }
            } else {
                Freshness::Stale { age }
            }
        }
    }
}

/// What a dead-node sweep did.
#[derive(Debug, Default, Clone, Copy, PartialEq, Eq)]
pub struct CleanupReport {
    /// Dead nodes whose resources were removed.
    pub cleaned: usize,
    /// Dead nodes that could not be cleaned (permissions, or being cleaned
    /// by someone else).
    pub failed: usize,
    /// Live nodes seen.
    pub alive: usize,
}

/// Removes the resources of every dead node in the domain (iceoryx2 has no
/// background thread: someone must do this after a crash, and the launcher
/// does it after every child exit).
pub fn cleanup_dead_nodes(domain: &Domain) -> CleanupReport {
    let mut report = CleanupReport::default();
    let listed = Node::<ipc::Service>::list(domain.config(), |state| {
        match state {
            NodeState::Alive(_) => report.alive += 1,
            NodeState::Dead(view) => match view.try_remove_stale_resources() {
                Ok(()) => report.cleaned += 1,
                Err(_) => report.failed += 1,
            },
            NodeState::Inaccessible(_) | NodeState::Undefined(_) => report.failed += 1,
        }
        CallbackProgression::Continue
    });
    if let Err(e) = listed {
        tracing::warn!(domain = domain.name(), "cannot list nodes: {e:?}");
    }
    report
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::msg::NavPose;
    use crate::topics::POSE_NAV;

    /// A domain private to one test, cleaned on drop.
    struct TestDomain(Domain);
    impl TestDomain {
        fn new(test: &str) -> Self {
            Self(Domain::new(&format!("u{}-{test}", std::process::id())).expect("name"))
        }
    }
    impl Drop for TestDomain {
        fn drop(&mut self) {
            let _ = self.0.clean(true);
        }
    }

    #[test]
    fn wait_loop_wakes_on_data_then_reports_a_missed_deadline() {
        let domain = TestDomain::new("waitloop");
        let node = domain.0.node("sut").expect("node");
        let mut publisher = Publisher::new(&node, &POSE_NAV).expect("publisher");
        let sut = Subscriber::new(&node, &POSE_NAV).expect("subscriber");
        for i in 0..3 {
            let pose = NavPose {
                x_m: f64::from(i),
                ..NavPose::default()
            };
            assert_eq!(publisher.publish(pose, Stamp(100 + i as u64)), Ok(i as u64));
        }
        let mut seen = Vec::new();
        let mut wakes = Vec::new();
        let exit = wait_loop(
            &[(&sut as &dyn Input, Some(Duration::from_millis(20)))],
            None,
            |wake| {
                wakes.push(wake);
                match wake {
                    Wake::Data(0) => {
                        sut.drain(|p| seen.push((p.header.seq, p.header.stamp_ns, p.x_m)))
                            .expect("drain");
                        ControlFlow::Continue(())
                    }
                    Wake::Missed(0) => ControlFlow::Break(()),
                    _ => ControlFlow::Continue(()),
                }
            },
        )
        .expect("wait loop");
        assert_eq!(exit, LoopExit::Stopped);
        assert_eq!(seen, vec![(0, 100, 0.0), (1, 101, 1.0), (2, 102, 2.0)]);
        assert_eq!(wakes.first(), Some(&Wake::Data(0)));
        assert_eq!(wakes.last(), Some(&Wake::Missed(0)));
        assert_eq!(sut.stats().received, 3);
        assert_eq!(sut.stats().lost, 0);
        assert_eq!(sut.latest().map(|p| p.x_m), Some(2.0));
    }

    #[test]
    fn overflowing_subscriber_loses_oldest_and_counts_the_gap() {
        let domain = TestDomain::new("overflow");
        let node = domain.0.node("sut").expect("node");
        let mut publisher = Publisher::new(&node, &POSE_NAV).expect("publisher");
        let sut = Subscriber::new(&node, &POSE_NAV).expect("subscriber");
        let sent = POSE_NAV.qos.subscriber_buffer as u64 + 3;
        for i in 0..sent {
            publisher
                .publish(NavPose::default(), Stamp(i))
                .expect("publish never blocks");
        }
        let mut seqs = Vec::new();
        sut.drain(|p| seqs.push(p.header.seq)).expect("drain");
        assert_eq!(seqs.len(), POSE_NAV.qos.subscriber_buffer);
        assert_eq!(seqs.last(), Some(&(sent - 1)), "newest kept");
        // The first sample received sets the baseline; from then on every
        // overwritten sample shows as a gap in the sequence.
        assert_eq!(sut.stats().lost, 0);
        let more = POSE_NAV.qos.subscriber_buffer as u64 + 2;
        for i in 0..more {
            publisher
                .publish(NavPose::default(), Stamp(100 + i))
                .expect("publish");
        }
        sut.drain(|_| {}).expect("drain");
        assert_eq!(sut.stats().lost, 2);
        assert_eq!(sut.stats().last_seq, Some(sent + more - 1));
    }

    #[test]
    fn two_publishers_interleaving_are_no_loss() {
        let domain = TestDomain::new("twopub");
        let node = domain.0.node("sut").expect("node");
        let mut planner = Publisher::new(&node, &POSE_NAV).expect("publisher");
        let mut launcher = Publisher::new(&node, &POSE_NAV).expect("second publisher");
        let sut = Subscriber::recording(&node, &POSE_NAV).expect("subscriber");
        for i in 0..10 {
            planner
                .publish(NavPose::default(), Stamp(i))
                .expect("publish");
            if i % 3 == 0 {
                launcher
                    .publish(NavPose::default(), Stamp(i))
                    .expect("publish");
            }
        }
        assert_eq!(sut.drain(|_| {}).expect("drain"), 14);
        assert_eq!(sut.stats().lost, 0, "{:?}", sut.stats());
        assert_eq!(sut.stats().publisher_restarts, 1, "one more publisher");
        // A real gap in one publisher's sequence still counts.
        planner
            .publish(NavPose::default(), Stamp(20))
            .expect("publish");
        sut.drain(|_| {}).expect("drain");
        for i in 0..(RECORDER_BUFFER as u64 + 3) {
            planner
                .publish(NavPose::default(), Stamp(30 + i))
                .expect("publish");
        }
        sut.drain(|_| {}).expect("drain");
        assert_eq!(sut.stats().lost, 3, "{:?}", sut.stats());
    }

    #[test]
    fn a_polling_subscriber_gets_samples_without_a_listener() {
        let domain = TestDomain::new("polling");
        let node = domain.0.node("sut").expect("node");
        let mut publisher = Publisher::new(&node, &POSE_NAV).expect("publisher");
        let sut = Subscriber::polling(&node, &POSE_NAV).expect("subscriber");
        assert!(sut.listener().is_none());
        publisher
            .publish(NavPose::default(), Stamp(7))
            .expect("publish");
        let latest = sut.poll_latest().expect("poll");
        assert_eq!(latest.map(|p| p.header.stamp_ns), Some(7));
    }

    #[test]
    fn polling_a_topic_without_events_is_refused_by_the_wait_loop() {
        let domain = TestDomain::new("noevents");
        let node = domain.0.node("sut").expect("node");
        let sut = Subscriber::new(&node, &crate::topics::WHEELS_STATE).expect("subscriber");
        let result = wait_loop(&[(&sut as &dyn Input, None)], None, |_| {
            ControlFlow::Break(())
        });
        assert!(
            matches!(result, Err(TransportError::Wait { .. })),
            "{result:?}"
        );
    }

    #[test]
    fn freshness_compares_age_with_deadline() {
        let deadline = Duration::from_millis(100);
        assert_eq!(freshness(None, Stamp(0), deadline), Freshness::Missing);
        assert_eq!(
            freshness(Some(Stamp(0)), Stamp(100_000_000), deadline),
            Freshness::Fresh { age: deadline }
        );
        assert_eq!(
            freshness(Some(Stamp(0)), Stamp(100_000_001), deadline),
            Freshness::Stale {
                age: Duration::from_nanos(100_000_001)
            }
        );
        assert!(freshness(Some(Stamp(5)), Stamp(1), deadline).is_fresh());
    }
}
