//! The echo peer: `AGV_BENCH_PEER=kind/payload/mode/address` makes the
//! benchmark executable this instead. It dies with its parent
//! (PR_SET_PDEATHSIG) and otherwise runs until killed.
use super::payload::Payload;
use super::zero_copy::BenchTopics;
use super::{Kind, Link, Mode, sockets, zero_copy};
use agv_shared::clock::MonotonicClock;
use agv_shared::msg::{NavPose, ScanFrame};

/// Runs the peer described by `spec`; never returns normally.
pub fn run(spec: &str) {
    // SAFETY: prctl(PR_SET_PDEATHSIG) only sets this process's own
    // parent-death signal.
    unsafe {
        libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGKILL);
    }
    super::pin(1);
    let mut parts = spec.splitn(4, '/');
    let (Some(kind), Some(payload), Some(mode), Some(address)) =
        (parts.next(), parts.next(), parts.next(), parts.next())
    else {
        panic!("AGV_BENCH_PEER={spec:?} is not kind/payload/mode/address");
    };
    let kind = Kind::parse(kind).expect("transport");
    let mode = Mode::parse(mode).expect("mode");
    match payload {
        p if p == NavPose::NAME => echo::<NavPose>(kind, mode, address),
        p if p == ScanFrame::NAME => echo::<ScanFrame>(kind, mode, address),
        other => panic!("unknown payload {other:?}"),
    }
}

fn echo<T: BenchTopics>(kind: Kind, mode: Mode, address: &str) {
    let mut link: Box<dyn Link<T>> = match kind {
        Kind::Helpers | Kind::Raw => zero_copy::open::<T>(kind, mode, address, true),
        Kind::Unix => Box::new(sockets::unix_peer::<T>(address, mode)),
        Kind::Tcp => Box::new(sockets::tcp_peer::<T>(address, mode)),
        Kind::Crossbeam => panic!("the crossbeam peer is a thread"),
    };
    loop {
        let mut v = link.recv();
        let now = MonotonicClock::now_ns();
        link.send(&mut v, now);
    }
}
