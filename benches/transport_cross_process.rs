//! Transport latency between two real processes (issue #8): the pose
//! sample and a full scan, busy-polled and event-driven, through the
//! project's iceoryx2 helpers, raw iceoryx2, a Unix socket and TCP with
//! postcard, and an in-process crossbeam channel as the floor. Round trip
//! and one way (the peer stamps its receive time; one clock, one host).
//!
//! Run: `cargo bench --bench transport_cross_process` (about 3 minutes;
//! `-- --quick` for a quick look, a name filter for one transport, e.g.
//! `-- iceoryx2_helpers`).
#![allow(clippy::expect_used, clippy::panic, clippy::unwrap_used)]

#[path = "links/mod.rs"]
mod links;

use criterion::Criterion;
use links::zero_copy::BenchTopics;
use links::{Connection, Kind, Mode};
use std::time::Duration;

fn bench_payload<T: BenchTopics>(c: &mut Criterion, mode: Mode) {
    let mut group = c.benchmark_group(format!("transport/{}/{}", T::NAME, mode.name()));
    group
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2))
        .sample_size(30);
    for kind in Kind::ALL {
        let mut link = Connection::<T>::open(kind, mode);
        group.bench_function(format!("{}/round_trip", kind.name()), |b| {
            b.iter_custom(|iters| (0..iters).map(|_| link.exchange().0).sum())
        });
        group.bench_function(format!("{}/one_way", kind.name()), |b| {
            b.iter_custom(|iters| (0..iters).map(|_| link.exchange().1).sum())
        });
    }
    group.finish();
}

fn main() {
    if let Ok(spec) = std::env::var("AGV_BENCH_PEER") {
        links::peer::run(&spec);
        return;
    }
    links::pin(0);
    let mut c = Criterion::default().configure_from_args();
    for mode in [Mode::Busy, Mode::Event] {
        bench_payload::<agv_shared::msg::NavPose>(&mut c, mode);
        bench_payload::<agv_shared::msg::ScanFrame>(&mut c, mode);
    }
    c.final_summary();
}
