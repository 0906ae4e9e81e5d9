//! One tracker update for a 541-beam scan with 0, 5, 20 and 50 people
//! (discs, r = 0.3 m) scattered 3-15 m ahead: segmentation, prediction,
//! association (Hungarian), updates, lifecycle and the output sample.
//!
//! Run: `cargo bench --bench tracker_update`
#![allow(clippy::expect_used)]

use agv_shared::msg::{ScanFrame, TrackList};
use agv_shared::noise::Noise;
use agv_sim::raycast::Geometry;
use agv_sim::scenario::Shape;
use agv_tracker::segment::Pose;
use agv_tracker::tracker::{Tracker, TrackerConfig};
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use std::hint::black_box;

fn scan_with(people: usize, seed: u64) -> ScanFrame {
    let mut noise = Noise::new(seed);
    let shapes = (0..people)
        .map(|_| {
            let r = 3.0 + 12.0 * noise.uniform();
            let a = (noise.uniform() - 0.5) * 3.0;
            ([r * a.cos(), r * a.sin()], Shape::Disc { radius: 0.3 })
        })
        .collect();
    let g = Geometry {
        shapes,
        walls: None,
    };
    g.scan_from_origin(541, 0.5, 20.0, 0.01, &mut noise)
}

fn tracker_update(c: &mut Criterion) {
    let mut group = c.benchmark_group("tracker/update_541_beams");
    for people in [0usize, 5, 20, 50] {
        let scan = scan_with(people, 42);
        let mut sut = Tracker::new(TrackerConfig::default());
        let mut out = Box::<TrackList>::default();
        // Warm up so the tracks exist and are confirmed.
        let mut t = 0.0;
        for _ in 0..10 {
            sut.step(&scan, Pose::default(), t, &mut out);
            t += 0.04;
        }
        group.bench_with_input(BenchmarkId::from_parameter(people), &scan, |b, scan| {
            b.iter(|| {
                t += 0.04;
                sut.step(black_box(scan), Pose::default(), t, &mut out);
                black_box(out.count)
            })
        });
    }
    group.finish();
}

criterion_group!(benches, tracker_update);
criterion_main!(benches);
