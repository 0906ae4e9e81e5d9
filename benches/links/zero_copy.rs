//! The two iceoryx2 links: through the project's helpers
//! (`agv_shared::transport`, as the services use them) and through
//! iceoryx2's API directly, to show what the helpers cost.
use super::payload::Payload;
use super::{Kind, Link, Mode};
use agv_shared::clock::Stamp;
use agv_shared::domain::Domain;
use agv_shared::topics::{Qos, Topic};
use agv_shared::transport::{Input, Publisher, Subscriber};
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::prelude::*;
use std::time::Duration;

/// Removes the benchmark's domain when dropped.
pub struct DomainGuard(Domain);

impl DomainGuard {
    /// A fresh domain called `name`.
    pub fn new(name: &str) -> Self {
        let domain = Domain::new(name).expect("benchmark domain name");
        let _ = domain.clean(true);
        Self(domain)
    }
}

impl Drop for DomainGuard {
    fn drop(&mut self) {
        // The peer was SIGKILLed: reap its node first.
        let _ = agv_shared::transport::cleanup_dead_nodes(&self.0);
        let _ = self.0.clean(true);
    }
}

const fn qos(notify: bool) -> Qos {
    Qos {
        history: 0,
        subscriber_buffer: 2,
        max_publishers: 1,
        max_subscribers: 1,
        notify,
    }
}

/// The helpers' topics for a payload: (ping, pong) per mode.
pub trait BenchTopics: Payload {
    /// The two topics.
    fn topics(mode: Mode) -> (&'static Topic<Self>, &'static Topic<Self>);
}

macro_rules! bench_topics {
    ($ty:ty, $name:literal) => {
        impl BenchTopics for $ty {
            fn topics(mode: Mode) -> (&'static Topic<Self>, &'static Topic<Self>) {
                static BUSY_PING: Topic<$ty> =
                    Topic::new(concat!("bench/", $name, "/busy/ping"), qos(false));
                static BUSY_PONG: Topic<$ty> =
                    Topic::new(concat!("bench/", $name, "/busy/pong"), qos(false));
                static EVENT_PING: Topic<$ty> =
                    Topic::new(concat!("bench/", $name, "/event/ping"), qos(true));
                static EVENT_PONG: Topic<$ty> =
                    Topic::new(concat!("bench/", $name, "/event/pong"), qos(true));
                match mode {
                    Mode::Busy => (&BUSY_PING, &BUSY_PONG),
                    Mode::Event => (&EVENT_PING, &EVENT_PONG),
                }
            }
        }
    };
}
bench_topics!(agv_shared::msg::NavPose, "pose");
bench_topics!(agv_shared::msg::ScanFrame, "scan");

/// Opens the link in `domain`: as the benchmark (`peer` false: sends on
/// ping, receives on pong) or as the echo peer (the other way round).
pub fn open<T: BenchTopics>(kind: Kind, mode: Mode, domain: &str, peer: bool) -> Box<dyn Link<T>> {
    let domain = Domain::new(domain).expect("benchmark domain");
    let node = domain
        .node(if peer { "bench-peer" } else { "bench" })
        .expect("node");
    let (ping, pong) = T::topics(mode);
    let (out, inp) = if peer { (pong, ping) } else { (ping, pong) };
    match kind {
        Kind::Helpers => {
            let publisher = Publisher::new(&node, out).expect("publisher");
            let subscriber = Subscriber::new(&node, inp).expect("subscriber");
            Box::new(Helpers {
                _node: node,
                publisher,
                subscriber,
                mode,
            })
        }
        Kind::Raw => Box::new(Raw::open(node, out.name, inp.name, mode)),
        _ => unreachable!("not an iceoryx2 link"),
    }
}

struct Helpers<T: Payload> {
    publisher: Publisher<T>,
    subscriber: Subscriber<T>,
    mode: Mode,
    // Ports first, node last.
    _node: Node<ipc::Service>,
}

impl<T: Payload> Link<T> for Helpers<T> {
    fn send(&mut self, value: &mut T, stamp_ns: u64) {
        self.publisher
            .publish(*value, Stamp(stamp_ns))
            .expect("publish");
    }

    fn recv(&mut self) -> T {
        loop {
            if let Some(v) = self.try_recv() {
                return v;
            }
            match (self.mode, self.subscriber.listener()) {
                (Mode::Event, Some(listener)) => {
                    let _ = listener.timed_wait(|_| {}, Duration::from_secs(1));
                }
                _ => std::hint::spin_loop(),
            }
        }
    }

    fn try_recv(&mut self) -> Option<T> {
        // Only what is new (`poll_latest` would repeat the last sample).
        let mut got = None;
        self.subscriber.drain(|v| got = Some(*v)).expect("receive");
        got
    }
}

struct Raw<T: Payload> {
    publisher: iceoryx2::port::publisher::Publisher<ipc::Service, T, ()>,
    subscriber: iceoryx2::port::subscriber::Subscriber<ipc::Service, T, ()>,
    notifier: Option<Notifier<ipc::Service>>,
    listener: Option<Listener<ipc::Service>>,
    _node: Node<ipc::Service>,
}

impl<T: Payload> Raw<T> {
    fn open(node: Node<ipc::Service>, out: &str, inp: &str, mode: Mode) -> Self {
        let service = |name: &str| {
            node.service_builder(&ServiceName::new(&format!("raw/{name}")).expect("name"))
                .publish_subscribe::<T>()
                .history_size(0)
                .subscriber_max_buffer_size(2)
                .enable_safe_overflow(true)
                .open_or_create()
                .expect("service")
        };
        let event = |name: &str| {
            node.service_builder(&ServiceName::new(&format!("raw/{name}/event")).expect("name"))
                .event()
                .open_or_create()
                .expect("event service")
        };
        let publisher = service(out)
            .publisher_builder()
            .create()
            .expect("publisher");
        let subscriber = service(inp)
            .subscriber_builder()
            .buffer_size(2)
            .create()
            .expect("subscriber");
        let (notifier, listener) = match mode {
            Mode::Busy => (None, None),
            Mode::Event => (
                Some(event(out).notifier_builder().create().expect("notifier")),
                Some(event(inp).listener_builder().create().expect("listener")),
            ),
        };
        Self {
            publisher,
            subscriber,
            notifier,
            listener,
            _node: node,
        }
    }
}

impl<T: Payload> Link<T> for Raw<T> {
    fn send(&mut self, value: &mut T, stamp_ns: u64) {
        value.header_mut().stamp_ns = stamp_ns;
        let sample = self.publisher.loan_uninit().expect("loan");
        sample.write_payload(*value).send().expect("send");
        if let Some(n) = &self.notifier {
            n.notify().expect("notify");
        }
    }

    fn recv(&mut self) -> T {
        loop {
            if let Some(v) = self.try_recv() {
                return v;
            }
            match &self.listener {
                Some(l) => {
                    let _ = l.timed_wait(|_| {}, Duration::from_secs(1));
                }
                None => std::hint::spin_loop(),
            }
        }
    }

    fn try_recv(&mut self) -> Option<T> {
        self.subscriber
            .receive()
            .expect("receive")
            .map(|s| *s.payload())
    }
}
