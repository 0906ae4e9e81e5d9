//! One link per transport between this benchmark process and an echo peer:
//! the project's iceoryx2 helpers, raw iceoryx2, a Unix stream socket and
//! TCP on loopback (both with postcard), and an in-process crossbeam
//! channel as the floor. Each in two modes: busy-polling receivers, or
//! receivers that sleep until woken (iceoryx2 events, blocking reads).
//!
//! The peer is this same executable started again with `AGV_BENCH_PEER`
//! set (see [`peer`]); it stamps the ping with its receive time
//! (CLOCK_MONOTONIC, one clock on one host) and sends it straight back, so
//! one exchange gives both the round trip and the one-way latency.
pub mod payload;
pub mod peer;
mod sockets;
pub mod zero_copy;

use agv_shared::clock::MonotonicClock;
use payload::Payload;
use std::process::{Child, Command};
use std::time::{Duration, Instant};

/// Pins this thread to `cpu` (busy-polling sides on separate vCPUs: two
/// spinners sharing one would measure the scheduler, not the transport).
pub fn pin(cpu: usize) {
    let mut setup = agv::rt::RtSetup::default();
    agv::rt::pin_cpu(cpu, &mut setup);
    for w in setup.warnings {
        eprintln!("benchmark: {w}");
    }
}

/// How a receiver waits.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// Spins on a non-blocking receive.
    Busy,
    /// Sleeps until the sender wakes it.
    Event,
}

impl Mode {
    /// For ids and the peer's command line.
    pub fn name(self) -> &'static str {
        match self {
            Mode::Busy => "busy_poll",
            Mode::Event => "event",
        }
    }

    fn parse(s: &str) -> Option<Self> {
        [Mode::Busy, Mode::Event]
            .into_iter()
            .find(|m| m.name() == s)
    }
}

/// The transports.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// `agv_shared::transport` (what the services use).
    Helpers,
    /// iceoryx2's API directly.
    Raw,
    /// Unix domain stream socket, postcard.
    Unix,
    /// TCP on 127.0.0.1, postcard, TCP_NODELAY.
    Tcp,
    /// crossbeam channel between two threads of this process.
    Crossbeam,
}

impl Kind {
    /// Every transport, in the order the tables show them.
    pub const ALL: [Kind; 5] = [
        Kind::Helpers,
        Kind::Raw,
        Kind::Unix,
        Kind::Tcp,
        Kind::Crossbeam,
    ];

    /// For ids and the peer's command line.
    pub fn name(self) -> &'static str {
        match self {
            Kind::Helpers => "iceoryx2_helpers",
            Kind::Raw => "iceoryx2_raw",
            Kind::Unix => "unix_postcard",
            Kind::Tcp => "tcp_postcard",
            Kind::Crossbeam => "crossbeam_in_process",
        }
    }

    fn parse(s: &str) -> Option<Self> {
        Kind::ALL.into_iter().find(|k| k.name() == s)
    }
}

/// One direction pair of a transport.
pub trait Link<T: Payload> {
    /// Sends `value` stamped `stamp_ns`.
    fn send(&mut self, value: &mut T, stamp_ns: u64);
    /// The next sample, waiting as the mode says.
    fn recv(&mut self) -> T;
    /// The next sample if one is there.
    fn try_recv(&mut self) -> Option<T>;
}

/// A link to a peer, and the peer (a process, or a thread).
pub struct Connection<T: zero_copy::BenchTopics> {
    // Fields drop in this order: the link's ports before the domain they
    // live in is cleaned.
    link: Box<dyn Link<T>>,
    peer: Option<Child>,
    _domain: Option<zero_copy::DomainGuard>,
    next: u64,
    value: T,
}

impl<T: zero_copy::BenchTopics> Connection<T> {
    /// Starts the peer and connects to it.
    pub fn open(kind: Kind, mode: Mode) -> Self {
        let spawn = |address: &str| -> Child {
            let exe = std::env::current_exe().expect("benchmark executable");
            Command::new(exe)
                .env(
                    "AGV_BENCH_PEER",
                    format!("{}/{}/{}/{address}", kind.name(), T::NAME, mode.name()),
                )
                .spawn()
                .expect("peer process")
        };
        let (link, peer, guard): (
            Box<dyn Link<T>>,
            Option<Child>,
            Option<zero_copy::DomainGuard>,
        ) = match kind {
            Kind::Helpers | Kind::Raw => {
                let domain = format!("bench{}", std::process::id());
                let guard = zero_copy::DomainGuard::new(&domain);
                let link = zero_copy::open::<T>(kind, mode, &domain, false);
                (link, Some(spawn(&domain)), Some(guard))
            }
            Kind::Unix => {
                let (link, peer) = sockets::unix_main::<T>(mode, spawn);
                (link, Some(peer), None)
            }
            Kind::Tcp => {
                let (link, peer) = sockets::tcp_main::<T>(mode, spawn);
                (link, Some(peer), None)
            }
            Kind::Crossbeam => (sockets::crossbeam_pair::<T>(mode), None, None),
        };
        let mut c = Self {
            link,
            peer,
            _domain: guard,
            next: 1,
            value: T::default(),
        };
        c.handshake();
        c
    }

    /// Pings until the peer answers: samples sent before it listens are
    /// lost (iceoryx2 keeps no history here).
    fn handshake(&mut self) {
        let deadline = Instant::now() + Duration::from_secs(20);
        loop {
            self.value.write(0);
            self.link.send(&mut self.value, 0);
            let wait = Instant::now() + Duration::from_millis(20);
            while Instant::now() < wait {
                if let Some(pong) = self.link.try_recv()
                    && pong.carries(0)
                {
                    // Drain stragglers of earlier handshake pings.
                    std::thread::sleep(Duration::from_millis(50));
                    while self.link.try_recv().is_some() {}
                    return;
                }
                std::hint::spin_loop();
            }
            assert!(Instant::now() < deadline, "the peer never answered");
        }
    }

    /// One exchange: (round trip, one way), checked.
    pub fn exchange(&mut self) -> (Duration, Duration) {
        let n = self.next;
        self.next += 1;
        self.value.write(n);
        let sent = MonotonicClock::now_ns();
        let started = Instant::now();
        self.link.send(&mut self.value, sent);
        let pong = self.link.recv();
        let round_trip = started.elapsed();
        assert!(pong.carries(n), "payload of ping {n} damaged");
        let one_way = Duration::from_nanos(pong.header().stamp_ns.saturating_sub(sent));
        (round_trip, one_way)
    }
}

impl<T: zero_copy::BenchTopics> Drop for Connection<T> {
    fn drop(&mut self) {
        if let Some(mut peer) = self.peer.take() {
            let _ = peer.kill();
            let _ = peer.wait();
        }
    }
}
