//! Cost of the transport helpers themselves: publish one sample and drain it
//! again in the same process (no wake-up, no second CPU), for the smallest
//! and the largest sample. The cross-process and wake-up numbers are a
//! separate benchmark; this one isolates what the helpers add per sample.
//!
//! Run: `cargo bench --bench transport_in_process`
#![allow(clippy::expect_used)]

use agv_shared::clock::Stamp;
use agv_shared::domain::Domain;
use agv_shared::msg::{MotorFeedback, NavPose, Sample, ScanFrame};
use agv_shared::topics::{self, Topic};
use agv_shared::transport::{Publisher, Subscriber};
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use std::hint::black_box;

fn round_trip<T: Sample + Default>(c: &mut Criterion, domain: &Domain, topic: &'static Topic<T>) {
    let node = domain.node("bench").expect("node");
    let mut publisher = Publisher::new(&node, topic).expect("publisher");
    let subscriber = Subscriber::new(&node, topic).expect("subscriber");
    let sample = T::default();
    let mut group = c.benchmark_group("transport/publish_then_drain");
    group.throughput(criterion::Throughput::Bytes(size_of::<T>() as u64));
    group.bench_function(BenchmarkId::from_parameter(T::TYPE_NAME), |b| {
        let mut stamp = 0;
        b.iter(|| {
            stamp += 1;
            publisher
                .publish(black_box(sample), Stamp(stamp))
                .expect("publish");
            let mut got = 0;
            subscriber
                .drain(|s| got += black_box(s).header().seq)
                .expect("drain");
            got
        })
    });
    group.finish();
}

fn transport(c: &mut Criterion) {
    let domain = Domain::new(&format!("bench-{}", std::process::id())).expect("domain");
    // A topic without events: shared memory only, what the 1 kHz loop pays.
    round_trip::<MotorFeedback>(c, &domain, &topics::MOTOR_FEEDBACK);
    // Topics with events add a notify (sendto) and its consumption (recv).
    round_trip::<NavPose>(c, &domain, &topics::POSE_NAV);
    round_trip::<ScanFrame>(c, &domain, &topics::SCAN_FRONT);
    let _ = domain.clean(true);
}

criterion_group!(benches, transport);
criterion_main!(benches);
