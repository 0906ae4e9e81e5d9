//! The wheel loop as a node: what the 1 kHz process and the reference
//! simulation both run. It keeps the latest inputs (copied on arrival
//! only), applies stop requests before commands, runs the pure
//! [`WheelController::update`] and makes the loop's samples: the motor
//! command every cycle, the wheel state and the fused pose every
//! [`PUBLISH_EVERY`] cycles. Allocation-free: the process calls it inside
//! its real-time cycle. Transport, time and the timer stay outside.
use crate::controller::{Inputs, Output, WheelController};
use crate::kinematics::wrap_angle;
use agv_shared::msg::{
    DriveCommand, FusedPose, Header, JITTER_BUCKETS, MotorCommand, MotorFeedback, NavPose,
    PoseStatus, ScanFrame, StopReason, StopRequest, WheelState,
};

pub use crate::controller::PERIOD_NS;
/// The wheel state and the fused pose every this many cycles (100 Hz).
pub const PUBLISH_EVERY: u64 = 10;
/// A motor command is valid this long: a drive goes to 0 V after it.
pub const MOTOR_COMMAND_VALIDITY_NS: u64 = 10_000_000;
/// A fused pose is "tracking" while its last NAV-200 fix is younger.
const TRACKING_NS: u64 = 1_000_000_000;

/// How the loop itself is doing, for its state sample (the process's
/// timer and counters; zeros in simulation).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct LoopTiming {
    /// Cycles run.
    pub cycles: u64,
    /// Deadlines missed.
    pub overruns: u64,
    /// Wake-up lateness histogram.
    pub jitter_histogram: [u64; JITTER_BUCKETS],
    /// Worst lateness, ns.
    pub jitter_max_ns: u64,
    /// Allocations inside cycles since start.
    pub cycle_allocations: u64,
    /// Longest cycle, ns.
    pub cycle_time_max_ns: u64,
    /// Running without its real-time set-up.
    pub rt_degraded: bool,
}

/// The wheel-loop node.
#[derive(Debug, Clone)]
pub struct WheelsNode {
    controller: WheelController,
    command: Option<DriveCommand>,
    feedback: Option<MotorFeedback>,
    scan: Option<ScanFrame>,
    nav: Option<NavPose>,
    new_nav: bool,
    out: Output,
}

impl WheelsNode {
    /// The node around `controller`.
    pub fn new(controller: WheelController) -> Self {
        Self {
            controller,
            command: None,
            feedback: None,
            scan: None,
            nav: None,
            new_nav: false,
            out: Output::default(),
        }
    }

    /// The controller (its latch, its fusion).
    pub fn controller(&self) -> &WheelController {
        &self.controller
    }

    /// The controller, to set a pose or latch a stop before the loop runs.
    pub fn controller_mut(&mut self) -> &mut WheelController {
        &mut self.controller
    }

    /// A stop request; hand these over before the cycle's commands, so a
    /// stop asked for in a cycle holds in it.
    pub fn on_stop(&mut self, request: &StopRequest) {
        self.controller.on_stop_request(request);
    }

    /// A drive command.
    pub fn on_command(&mut self, command: &DriveCommand) {
        self.command = Some(*command);
    }

    /// The motor driver's feedback.
    pub fn on_feedback(&mut self, feedback: &MotorFeedback) {
        self.feedback = Some(*feedback);
    }

    /// A scan (for the protective field).
    pub fn on_scan(&mut self, scan: &ScanFrame) {
        self.scan = Some(*scan);
    }

    /// A NAV-200 fix; fused once, in the next cycle.
    pub fn on_nav(&mut self, nav: &NavPose) {
        self.nav = Some(*nav);
        self.new_nav = true;
    }

    /// One cycle at `now_ns`; `feedback_fresh` false (the simulated clock
    /// stalled: the plant is gone) makes the last feedback count as none.
    pub fn tick(&mut self, now_ns: u64, feedback_fresh: bool) -> MotorCommand {
        let nav = self.new_nav.then_some(self.nav.as_ref()).flatten();
        self.new_nav = false;
        self.out = self.controller.update(
            now_ns,
            &Inputs {
                command: self.command.as_ref(),
                feedback: self.feedback.as_ref().filter(|_| feedback_fresh),
                scan: self.scan.as_ref(),
                nav,
            },
        );
        MotorCommand {
            header: Header {
                seq: 0,
                stamp_ns: now_ns,
            },
            valid_until_ns: now_ns + MOTOR_COMMAND_VALIDITY_NS,
            command_stamp_ns: self.command.as_ref().map_or(0, |c| c.header.stamp_ns),
            left_v: self.out.voltages.left as f32,
            right_v: self.out.voltages.right as f32,
            enabled: u8::from(self.out.enabled),
            ..MotorCommand::default()
        }
    }

    /// A cycle the transport failed in: nothing driven, and still the
    /// latches (no state ever shows a latch gone).
    pub fn failed_cycle(&mut self) {
        self.out = Output {
            latches: self.controller.latch().bits(),
            ..Output::default()
        };
    }

    /// The last cycle's output.
    pub fn output(&self) -> &Output {
        &self.out
    }

    /// The wheel state after the last cycle.
    pub fn state(&self, now_ns: u64, timing: &LoopTiming) -> WheelState {
        let out = &self.out;
        WheelState {
            header: Header {
                seq: 0,
                stamp_ns: now_ns,
            },
            cycles: timing.cycles,
            overruns: timing.overruns,
            jitter_histogram: timing.jitter_histogram,
            jitter_max_ns: timing.jitter_max_ns,
            cycle_allocations: timing.cycle_allocations,
            cycle_time_max_ns: timing.cycle_time_max_ns,
            wheel_radps: [out.wheels.left as f32, out.wheels.right as f32],
            wheel_ref_radps: [out.wheel_refs.left as f32, out.wheel_refs.right as f32],
            voltage_v: [out.voltages.left as f32, out.voltages.right as f32],
            v_mps: out.v as f32,
            omega_radps: out.omega as f32,
            stop_reason: out.stop_reason.unwrap_or(StopReason::None).into(),
            motors_enabled: u8::from(out.enabled),
            latches: out.latches,
            rt_degraded: u8::from(timing.rt_degraded),
            ..WheelState::default()
        }
    }

    /// The fused pose after the last cycle.
    pub fn fused_pose(&self, now_ns: u64) -> FusedPose {
        let fusion = self.controller.fusion();
        let (state, cov) = fusion.estimate();
        let mut covariance = [0.0; 9];
        covariance.copy_from_slice(cov.transpose().as_slice());
        let status = if !fusion.is_initialised() {
            PoseStatus::Uninitialised
        } else if now_ns.saturating_sub(fusion.last_fix_ns()) < TRACKING_NS {
            PoseStatus::Tracking
        } else {
            PoseStatus::DeadReckoning
        };
        FusedPose {
            header: Header {
                seq: 0,
                stamp_ns: now_ns,
            },
            x_m: state[0],
            y_m: state[1],
            heading_rad: wrap_angle(state[2]),
            v_mps: self.out.v,
            omega_radps: self.out.omega,
            covariance,
            last_nav_stamp_ns: fusion.last_fix_ns(),
            nav_rejected: fusion.rejected(),
            status: status.into(),
            ..FusedPose::default()
        }
    }

    /// What an ending (or a starting) loop leaves: 0 V, and a state saying
    /// why, with the latches.
    pub fn halt(&self, now_ns: u64) -> (MotorCommand, WheelState) {
        let header = Header {
            seq: 0,
            stamp_ns: now_ns,
        };
        let motor = MotorCommand {
            header,
            valid_until_ns: now_ns + MOTOR_COMMAND_VALIDITY_NS,
            enabled: 0,
            ..MotorCommand::default()
        };
        let state = WheelState {
            header,
            stop_reason: StopReason::Shutdown.into(),
            latches: self.controller.latch().bits(),
            ..WheelState::default()
        };
        (motor, state)
    }
}
