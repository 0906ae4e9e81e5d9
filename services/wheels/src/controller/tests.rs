use super::*;
use crate::kinematics::Pose2;
use crate::plant::Plant;
use agv_shared::msg::{BeamStatus, Header};

const MS: u64 = 1_000_000;

struct Rig {
    sut: WheelController,
    plant: Plant,
    now: u64,
    seq: u64,
    latest_cmd: Option<DriveCommand>,
}

fn clear_scan(now: u64, obstacle_x: Option<f32>) -> ScanFrame {
    let mut scan = ScanFrame {
        header: Header {
            seq: 0,
            stamp_ns: now,
        },
        start_angle_rad: -135f32.to_radians(),
        angle_step_rad: 0.5f32.to_radians(),
        count: 541,
        mount_x_m: 0.45,
        ..ScanFrame::default()
    };
    for i in 0..541 {
        let cos = scan.angle_rad(i).cos();
        match obstacle_x {
            Some(x) if cos > 0.05 => {
                scan.ranges_m[i] = (x - 0.45) / cos;
                scan.beam_status[i] = BeamStatus::Valid.into();
            }
            _ => scan.beam_status[i] = BeamStatus::NoEcho.into(),
        }
    }
    scan
}

impl Rig {
    fn new() -> Self {
        let params = Params::default();
        let sut = WheelController::new(&params, LoopConfig::default()).expect("design");
        let plant = Plant::new(
            MotorModel::from_params(&params.motor),
            DiffDrive::from_params(&params.vehicle),
            Pose2::default(),
        );
        Self {
            sut,
            plant,
            now: 0,
            seq: 0,
            latest_cmd: None,
        }
    }

    /// Runs `ms` cycles; `command` decides the drive command each
    /// cycle (None: nothing new); returns the last output.
    fn run(
        &mut self,
        ms: u64,
        command: &mut dyn FnMut(u64) -> Option<DriveCommand>,
        obstacle_x: Option<f32>,
        feedback_ok: bool,
    ) -> Output {
        let mut out = Output::default();
        for _ in 0..ms {
            self.now += MS;
            if let Some(c) = command(self.now) {
                self.latest_cmd = Some(c);
            }
            let w = self.plant.wheels();
            let feedback = MotorFeedback {
                header: Header {
                    seq: self.seq,
                    stamp_ns: self.now,
                },
                left_radps: w.left as f32,
                right_radps: w.right as f32,
                ..MotorFeedback::default()
            };
            self.seq += 1;
            let scan = clear_scan(self.now, obstacle_x);
            out = self.sut.update(
                self.now,
                &Inputs {
                    command: self.latest_cmd.as_ref(),
                    feedback: feedback_ok.then_some(&feedback),
                    scan: Some(&scan),
                    nav: None,
                },
            );
            let (l, r) = if out.enabled {
                (out.voltages.left, out.voltages.right)
            } else {
                (0.0, 0.0)
            };
            self.plant.step(l, r, 1e-3);
        }
        out
    }
}

fn drive(now: u64, speed: f32, seq: u64) -> DriveCommand {
    DriveCommand {
        header: Header { seq, stamp_ns: now },
        valid_until_ns: now + 100 * MS,
        speed_mps: speed,
        heading_rad: 0.0,
        mode: DriveMode::Drive.into(),
        ..DriveCommand::default()
    }
}

/// Commands at 25 Hz for `until_ns`, then none.
fn planner(until_ns: u64) -> impl FnMut(u64) -> Option<DriveCommand> {
    let mut seq = 0;
    move |now| {
        (now <= until_ns && now % (40 * MS) == 0).then(|| {
            seq += 1;
            drive(now, 0.25, seq)
        })
    }
}

#[test]
fn loop_defaults_are_the_figures_the_loop_was_tuned_with() {
    let c = LoopConfig::default();
    assert_eq!(c.period_s, 1e-3);
    assert_eq!(
        (c.feedback_timeout_ns, c.scan_timeout_ns),
        (20 * MS, 200 * MS)
    );
    assert_eq!((c.heading_gain, c.turn_ramp_s), (1.5, 0.5));
    assert_eq!(c.emergency_decel_mps2, 1.5);
    assert!(c.protective_field);
    assert_eq!(c.max_command_validity_ns, 500 * MS);
    assert_eq!((c.weights.q_integral, c.weights.r_voltage), (100.0, 1.0));
    assert_eq!((c.field_margin_m, c.field_side_margin_m), (0.3, 0.1));
    assert_eq!(c.field_min_points, 2);
    assert_eq!(c.fusion, FusionConfig::default());
}

#[test]
fn fresh_commands_drive_and_stale_ones_stop_the_vehicle() {
    let mut rig = Rig::new();
    let out = rig.run(4000, &mut planner(10_000 * MS), None, true);
    assert_eq!(out.stop_reason, None);
    assert!((out.v - 0.25).abs() < 0.01, "{}", out.v);

    // The planner goes silent at 5 s: the last command expires 100 ms
    // after it was sent and the stop starts in the next cycle.
    let mut rig = Rig::new();
    rig.run(5000, &mut planner(5000 * MS), None, true);
    let out = rig.run(150, &mut |_| None, None, true);
    assert_eq!(out.stop_reason, Some(StopReason::StaleCommand));
    // 0.25 m/s at 0.5 m/s^2 takes 0.5 s; give it a second.
    let out = rig.run(1000, &mut |_| None, None, true);
    assert!(out.v.abs() < 1e-3, "{}", out.v);
    assert!(out.wheels.left.abs() < 0.02 && out.wheels.right.abs() < 0.02);
    assert_eq!(out.stop_reason, Some(StopReason::StaleCommand));

    // A fresh command drives again.
    let mut seq = 100;
    let out = rig.run(
        3000,
        &mut |now| {
            seq += 1;
            (now % (40 * MS) == 0).then(|| drive(now, 0.25, seq))
        },
        None,
        true,
    );
    assert_eq!(out.stop_reason, None);
    assert!(out.v > 0.2, "{}", out.v);
}

#[test]
fn an_object_in_the_protective_field_stops_despite_fresh_commands() {
    let mut rig = Rig::new();
    rig.run(3000, &mut planner(u64::MAX), None, true);
    // A wall 0.35 m ahead of the front: inside the field for 0.25 m/s
    // (0.0625 m stopping distance + 0.3 m margin).
    let out = rig.run(1500, &mut planner(u64::MAX), Some(0.5 + 0.35), true);
    assert_eq!(out.stop_reason, Some(StopReason::ProtectiveField));
    assert!(out.v.abs() < 1e-3, "{}", out.v);
    // Cleared: drives again.
    let out = rig.run(3000, &mut planner(u64::MAX), None, true);
    assert_eq!(out.stop_reason, None);
    assert!(out.v > 0.2);
}

#[test]
fn missing_feedback_disables_the_motors_and_says_why() {
    let mut rig = Rig::new();
    rig.run(1000, &mut planner(u64::MAX), None, true);
    let out = rig.run(30, &mut planner(u64::MAX), None, false);
    assert!(!out.enabled);
    assert_eq!(out.stop_reason, Some(StopReason::MotorFeedback));
}

#[test]
fn a_stale_scan_stops_the_vehicle() {
    let mut rig = Rig::new();
    let mut cmd = planner(u64::MAX);
    rig.run(500, &mut cmd, None, true);
    let feedback = MotorFeedback {
        header: Header {
            seq: 0,
            stamp_ns: rig.now,
        },
        ..MotorFeedback::default()
    };
    let old_scan = clear_scan(rig.now - 300 * MS, None);
    let command = drive(rig.now, 0.25, 999);
    let out = rig.sut.update(
        rig.now,
        &Inputs {
            command: Some(&command),
            feedback: Some(&feedback),
            scan: Some(&old_scan),
            nav: None,
        },
    );
    assert_eq!(out.stop_reason, Some(StopReason::StaleScan));
}

/// Commands at 25 Hz from `make`, for ever.
fn sender(
    mut make: impl FnMut(u64, u64) -> DriveCommand,
) -> impl FnMut(u64) -> Option<DriveCommand> {
    let mut seq = 0;
    move |now| {
        (now % (40 * MS) == 0).then(|| {
            seq += 1;
            make(now, seq)
        })
    }
}

#[test]
fn a_command_infinite_as_f32_stops_and_never_reaches_the_motors() {
    // `agv drive 0.2 1e41`: 1e41 is finite as f64, infinite as f32.
    let mut rig = Rig::new();
    rig.run(2000, &mut planner(u64::MAX), None, true);
    let huge = (1e41f64).to_radians() as f32;
    assert!(huge.is_infinite());
    let mut bad = sender(|now, seq| DriveCommand {
        heading_rad: huge,
        ..drive(now, 0.2, seq)
    });
    for _ in 0..200 {
        let out = rig.run(1, &mut bad, None, true);
        assert!(out.voltages.left.is_finite() && out.voltages.right.is_finite());
    }
    let out = rig.run(2000, &mut bad, None, true);
    assert_eq!(out.stop_reason, Some(StopReason::InvalidCommand));
    assert!(out.v.abs() < 1e-3, "stopped: {}", out.v);
    // And the loop recovers on a sane command: nothing stayed NaN.
    let out = rig.run(3000, &mut planner(u64::MAX), None, true);
    assert_eq!(out.stop_reason, None);
    assert!(out.v > 0.2, "{}", out.v);
}

#[test]
fn a_huge_finite_heading_is_no_command() {
    let mut rig = Rig::new();
    let mut bad = sender(|now, seq| DriveCommand {
        heading_rad: 1e30,
        ..drive(now, 0.25, seq)
    });
    let out = rig.run(500, &mut bad, None, true);
    assert_eq!(out.stop_reason, Some(StopReason::InvalidCommand));
}

#[test]
fn a_nan_speed_is_no_command() {
    let mut rig = Rig::new();
    let mut bad = sender(|now, seq| drive(now, f32::NAN, seq));
    let out = rig.run(500, &mut bad, None, true);
    assert_eq!(out.stop_reason, Some(StopReason::InvalidCommand));
    assert_eq!(out.v_ref, 0.0);
}

#[test]
fn a_command_valid_for_an_hour_stops_within_the_cap_after_its_sender_goes() {
    let mut rig = Rig::new();
    let mut seq = 0;
    let mut long = |now: u64| {
        (now <= 3000 * MS && now.is_multiple_of(40 * MS)).then(|| {
            seq += 1;
            DriveCommand {
                valid_until_ns: now + 3_600_000 * MS,
                ..drive(now, 0.25, seq)
            }
        })
    };
    let out = rig.run(3000, &mut long, None, true);
    assert_eq!(out.stop_reason, None);
    // The sender is gone after 3 s: the cap (0.5 s) ends its last command.
    let cap_ms = LoopConfig::default().max_command_validity_ns / MS;
    let out = rig.run(cap_ms - 50, &mut long, None, true);
    assert_eq!(out.stop_reason, None, "still within the cap");
    let out = rig.run(100, &mut long, None, true);
    assert_eq!(out.stop_reason, Some(StopReason::StaleCommand));
}

#[test]
fn a_command_stamped_in_the_future_is_capped_from_its_arrival() {
    let mut rig = Rig::new();
    let mut sent = false;
    let mut future = |now: u64| {
        (!std::mem::replace(&mut sent, true)).then(|| DriveCommand {
            header: Header {
                seq: 1,
                stamp_ns: now + 3_600_000 * MS,
            },
            valid_until_ns: u64::MAX,
            ..drive(now, 0.25, 1)
        })
    };
    let out = rig.run(600, &mut future, None, true);
    assert_eq!(out.stop_reason, Some(StopReason::StaleCommand));
}

#[test]
fn an_operator_latch_holds_against_fresh_commands_until_released() {
    use agv_shared::msg::{StopAction, StopSource};
    let mut rig = Rig::new();
    rig.run(3000, &mut planner(u64::MAX), None, true);
    rig.sut.on_stop_request(&StopRequest {
        source: StopSource::Operator.into(),
        action: StopAction::Latch.into(),
        ..StopRequest::default()
    });
    // Braking from the next cycle on, at the emergency deceleration.
    let out = rig.run(1, &mut planner(u64::MAX), None, true);
    assert_eq!(out.stop_reason, Some(StopReason::OperatorStop));
    assert!(out.v_ref < 0.25, "{}", out.v_ref);
    let out = rig.run(3000, &mut planner(u64::MAX), None, true);
    assert_eq!(out.stop_reason, Some(StopReason::OperatorStop));
    assert!(out.v.abs() < 1e-3, "{}", out.v);
    assert_eq!(out.latches, agv_shared::msg::LATCH_OPERATOR);
    rig.sut.on_stop_request(&StopRequest {
        source: StopSource::Operator.into(),
        action: StopAction::Release.into(),
        issued_ns: 1,
        ..StopRequest::default()
    });
    let out = rig.run(3000, &mut planner(u64::MAX), None, true);
    assert_eq!(out.stop_reason, None);
    assert!(out.v > 0.2, "{}", out.v);
}

#[test]
fn a_shutdown_latch_cannot_be_released() {
    use agv_shared::msg::{StopAction, StopSource};
    let mut rig = Rig::new();
    rig.run(3000, &mut planner(u64::MAX), None, true);
    for (source, action) in [
        (StopSource::Shutdown, StopAction::Latch),
        (StopSource::Operator, StopAction::Release),
        (StopSource::Shutdown, StopAction::Release),
    ] {
        rig.sut.on_stop_request(&StopRequest {
            source: source.into(),
            action: action.into(),
            ..StopRequest::default()
        });
    }
    let out = rig.run(3000, &mut planner(u64::MAX), None, true);
    assert_eq!(out.stop_reason, Some(StopReason::Shutdown));
    assert!(out.v.abs() < 1e-3, "{}", out.v);
}

#[test]
fn reversing_is_refused_without_a_rear_field() {
    let mut rig = Rig::new();
    let mut back = sender(|now, seq| drive(now, -0.5, seq));
    let out = rig.run(2000, &mut back, None, true);
    assert_eq!(out.stop_reason, Some(StopReason::NoRearField));
    assert!(out.v.abs() < 1e-3, "did not move: {}", out.v);
}
