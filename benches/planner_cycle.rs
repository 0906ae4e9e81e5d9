//! One planner cycle with 0, 5 and 20 moving tracks: a 1081-beam scan of
//! two boxes ahead (thesis Fig. 5.8's geometry seen from the start),
//! masking, the free-space function (360 headings), tangent bug, the
//! moving-obstacle policy's rollouts and the collision prediction. Then
//! its stages alone on the same scan, to show where a cycle's time goes:
//! the scan as world points, the free-space function over them, tangent
//! bug's step.
//!
//! Run: `cargo bench --bench planner_cycle`
#![allow(clippy::expect_used)]

use agv_planner::free_space::FreeSpace;
use agv_planner::perception::{field_of_view, static_points};
use agv_planner::tangent_bug::TangentBug;
use agv_planner::{Inputs, Planner, PlannerConfig, Pose};
use agv_shared::msg::{
    FusedPose, Goal, Header, PoseStatus, ScanFrame, Track, TrackClass, TrackList, TrackState,
};
use agv_shared::noise::Noise;
use agv_sim::raycast::Geometry;
use agv_sim::scenario::Shape;
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use std::hint::black_box;

const NOW: u64 = 10_000_000_000;

fn scan() -> ScanFrame {
    let g = Geometry {
        shapes: vec![
            (
                [10.0, 1.0],
                Shape::Box {
                    size: [2.0, 6.0],
                    heading_rad: 0.0,
                },
            ),
            (
                [18.0, -6.0],
                Shape::Box {
                    size: [2.0, 12.0],
                    heading_rad: 0.0,
                },
            ),
        ],
        walls: Some([-20.0, -15.0, 40.0, 15.0]),
    };
    let mut s = g.scan_from_origin(1081, 0.25, 20.0, 0.01, &mut Noise::new(7));
    s.header = Header {
        seq: 1,
        stamp_ns: NOW,
    };
    s.range_max_m = 20.0;
    s
}

fn tracks(n: usize) -> TrackList {
    let mut noise = Noise::new(9);
    let mut list = TrackList {
        header: Header {
            seq: 1,
            stamp_ns: NOW,
        },
        count: n as u32,
        ..TrackList::default()
    };
    for (i, slot) in list.tracks.iter_mut().take(n).enumerate() {
        let r = 3.0 + 12.0 * noise.uniform();
        let a = (noise.uniform() - 0.5) * 3.0;
        let heading = noise.uniform() * core::f64::consts::TAU;
        let mut covariance = [0f32; 16];
        for k in 0..4 {
            covariance[k * 4 + k] = 0.0004;
        }
        *slot = Track {
            id: i as u32 + 1,
            state: TrackState::Confirmed.into(),
            class: TrackClass::Moving.into(),
            position_m: [(r * a.cos()) as f32, (r * a.sin()) as f32],
            velocity_mps: [(0.5 * heading.cos()) as f32, (0.5 * heading.sin()) as f32],
            extent_m: [0.5, 0.5],
            covariance,
            ..Track::default()
        };
    }
    list
}

fn planner_cycle(c: &mut Criterion) {
    let scan = scan();
    let pose = FusedPose {
        header: Header {
            seq: 1,
            stamp_ns: NOW,
        },
        v_mps: 0.25,
        status: PoseStatus::Tracking.into(),
        last_nav_stamp_ns: NOW,
        ..FusedPose::default()
    };
    let goal = Goal {
        x_m: 35.0,
        y_m: -4.0,
        tolerance_m: 0.25,
        ..Goal::default()
    };
    let mut group = c.benchmark_group("planner/cycle_1081_beams");
    for n in [0usize, 5, 20] {
        let list = tracks(n);
        let mut sut = Planner::new(PlannerConfig::default());
        let inputs = Inputs {
            scan: Some(&scan),
            pose: Some(&pose),
            tracks: Some(&list),
            goal: Some(&goal),
            leg: Default::default(),
        };
        let first = sut.step(&inputs, NOW);
        assert!(first.hold.is_none(), "the cycle runs: {first:?}");
        group.bench_with_input(BenchmarkId::from_parameter(n), &inputs, |b, inputs| {
            b.iter(|| black_box(sut.step(black_box(inputs), NOW)))
        });
    }
    group.finish();
}

fn planner_stages(c: &mut Criterion) {
    let scan = scan();
    let config = PlannerConfig::default();
    let pose = Pose::default();
    let mut points = Vec::with_capacity(scan.len());
    let mut group = c.benchmark_group("planner/stages_1081_beams");
    group.bench_function("static_points", |b| {
        b.iter(|| {
            static_points(
                black_box(&scan),
                pose,
                config.range_m,
                &[],
                config.mask_margin_m,
                &mut points,
            )
        })
    });
    let fov = field_of_view(&scan, pose);
    let mut free = FreeSpace::new(config.bins);
    group.bench_function("free_space", |b| {
        b.iter(|| {
            free.compute(
                [0.0, 0.0],
                black_box(&points),
                config.inflation_m,
                config.range_m,
                fov,
            )
        })
    });
    let mut bug = TangentBug::new(config.bug);
    group.bench_function("tangent_bug", |b| {
        b.iter(|| black_box(bug.step([0.0, 0.0], [35.0, -4.0], &free, black_box(&points))))
    });
    group.finish();
}

criterion_group!(benches, planner_cycle, planner_stages);
criterion_main!(benches);
