//! One wheel-loop control cycle (`WheelController::update`): pose fusion
//! prediction, safety checks, rate limits, two servo steps. With the same
//! scan as last cycle (999 of 1000 cycles at 25 Hz scans) and with a new
//! 541-beam scan to check against the protective field; the wheel-loop
//! node around it (what the process's cycle runs, transport aside); and
//! the servo step alone.
//!
//! Run: `cargo bench --bench wheels_step`
#![allow(clippy::expect_used)]

use agv_shared::msg::{BeamStatus, DriveCommand, DriveMode, Header, MotorFeedback, ScanFrame};
use agv_shared::params::Params;
use agv_wheels::controller::{Inputs, LoopConfig, WheelController};
use agv_wheels::model::MotorModel;
use agv_wheels::node::{LoopTiming, PUBLISH_EVERY, WheelsNode};
use agv_wheels::servo::{ServoReference, ServoWeights, WheelServo, design};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

fn scan(stamp_ns: u64, seq: u64) -> ScanFrame {
    let mut s = ScanFrame {
        header: Header { seq, stamp_ns },
        start_angle_rad: -135f32.to_radians(),
        angle_step_rad: 0.5f32.to_radians(),
        count: 541,
        mount_x_m: 0.45,
        ..ScanFrame::default()
    };
    for i in 0..541 {
        s.ranges_m[i] = 3.0 + (i % 7) as f32;
        s.beam_status[i] = BeamStatus::Valid.into();
    }
    s
}

/// Encoder speeds at cruise, stamped `now`.
fn feedback_at(now: u64) -> MotorFeedback {
    MotorFeedback {
        header: Header {
            seq: 0,
            stamp_ns: now,
        },
        left_radps: 3.3,
        right_radps: 3.3,
        ..MotorFeedback::default()
    }
}

fn cycle(c: &mut Criterion) {
    let params = Params::default();
    // The fixed scan keeps its stamp: never let it count as stale here.
    let config = LoopConfig {
        scan_timeout_ns: u64::MAX,
        ..LoopConfig::default()
    };
    let mut sut = WheelController::new(&params, config).expect("design");
    sut.set_pose(0, 0.0, 0.0, 0.0);
    // A new command every 40 ms, as the planner sends them: one command
    // re-read for ever would expire at the loop's validity cap, and the
    // bench would time the stop path instead.
    let command_at = |now: u64| {
        let sent = now - now % 40_000_000;
        DriveCommand {
            header: Header {
                seq: sent / 40_000_000,
                stamp_ns: sent,
            },
            valid_until_ns: sent + 300_000_000,
            speed_mps: 0.25,
            mode: DriveMode::Drive.into(),
            ..DriveCommand::default()
        }
    };
    let mut now = 1_000_000u64;
    let fixed_scan = scan(now, 0);
    // What is timed is the driving path: check it drives.
    let mut check = sut.clone();
    for _ in 0..2000 {
        now += 1_000_000;
        let feedback = feedback_at(now);
        let command = command_at(now);
        let out = check.update(
            now,
            &Inputs {
                command: Some(&command),
                feedback: Some(&feedback),
                scan: Some(&fixed_scan),
                nav: None,
            },
        );
        assert_eq!(out.stop_reason, None, "the bench must time driving");
    }
    let mut group = c.benchmark_group("wheels/cycle");
    group.bench_function("same_scan", |b| {
        b.iter(|| {
            now += 1_000_000;
            let feedback = feedback_at(now);
            let command = command_at(now);
            let inputs = Inputs {
                command: Some(&command),
                feedback: Some(&feedback),
                scan: Some(&fixed_scan),
                nav: None,
            };
            black_box(sut.update(now, black_box(&inputs)))
        })
    });
    let mut seq = 1;
    group.bench_function("new_scan_541_beams", |b| {
        b.iter(|| {
            now += 1_000_000;
            seq += 1;
            let feedback = feedback_at(now);
            let mut s = fixed_scan;
            s.header = Header { seq, stamp_ns: now };
            let command = command_at(now);
            let inputs = Inputs {
                command: Some(&command),
                feedback: Some(&feedback),
                scan: Some(&s),
                nav: None,
            };
            black_box(sut.update(now, black_box(&inputs)))
        })
    });
    // What the process's cycle runs (transport aside): the node takes the
    // cycle's new samples, ticks, and every tenth cycle makes its state
    // and fused pose.
    let mut node = WheelsNode::new(sut.clone());
    let timing = LoopTiming::default();
    node.on_scan(&fixed_scan);
    node.on_command(&command_at(now));
    group.bench_function("node_same_scan", |b| {
        b.iter(|| {
            now += 1_000_000;
            node.on_feedback(&feedback_at(now));
            if now.is_multiple_of(40_000_000) {
                node.on_command(&command_at(now));
            }
            let motor = node.tick(now, true);
            if (now / 1_000_000).is_multiple_of(PUBLISH_EVERY) {
                black_box((node.state(now, &timing), node.fused_pose(now)));
            }
            black_box(motor)
        })
    });
    group.finish();
    assert_eq!(
        node.output().stop_reason,
        None,
        "the node bench timed driving"
    );

    let motor = MotorModel::from_params(&params.motor);
    let mut servo = WheelServo::new(
        design(&motor, 1e-3, &ServoWeights::default()).expect("design"),
        motor,
    );
    c.bench_function("wheels/servo_step", |b| {
        b.iter(|| {
            black_box(servo.step(
                black_box(3.3),
                ServoReference {
                    speed: 3.333,
                    accel: 0.0,
                },
            ))
        })
    });
    c.bench_function("wheels/servo_design_1khz", |b| {
        b.iter(|| black_box(design(&motor, 1e-3, &ServoWeights::default())))
    });
}

criterion_group!(benches, cycle);
criterion_main!(benches);
