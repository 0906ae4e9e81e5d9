//! One cycle of the wheel loop, pure (ros2_control's `update`): inputs and
//! the time in, voltages and the state to report out. Safety lives here,
//! independent of every other process:
//! * a drive command past its valid-until (or none) means a controlled stop
//!   at the configured deceleration, from the first cycle after expiry, and
//!   the vehicle stays stopped until a newer, valid command arrives;
//! * a valid return inside the protective field, or a scan older than its
//!   deadline, means stop;
//! * motor feedback that is missing, stale or not finite means 0 V and a
//!   reset servo (nothing to close the loop on);
//! * a latched stop (an operator's emergency stop, the launcher's shutdown)
//!   holds the vehicle stopped whatever the drive commands say;
//! * a command is read as the loop uses it (f32 to f64): one that is not
//!   finite is no command; its valid-until is capped at
//!   `max_command_validity_ns` after it arrived, so a sender cannot keep
//!   the vehicle driving after it has gone;
//! * reversing is refused: the front scanner's field does not cover the
//!   space behind the vehicle;
//! * the voltages leaving the loop are finite and within the supply, or 0 V
//!   with the motors disabled.
use crate::drive::{DriveServo, TwistReference, Voltages, heading_rate, rate_limit};
use crate::field::{FieldConfig, triggered};
use crate::fusion::{FusionConfig, PoseFusion};
use crate::kinematics::{DiffDrive, WheelSpeeds};
use crate::latch::StopLatch;
use crate::lqr::DesignError;
use crate::model::MotorModel;
use crate::servo::{ServoWeights, WheelServo, design};
use agv_shared::msg::{
    DriveCommand, DriveMode, MotorFeedback, NavPose, NavStatus, ScanFrame, StopReason, StopRequest,
};
use agv_shared::params::{Params, WheelsParams};

/// Control period, ns (1 kHz): the process's timer, the simulation's step.
pub const PERIOD_NS: u64 = 1_000_000;

/// Loop settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopConfig {
    /// Control period, s ([`PERIOD_NS`]: the process' timer and the
    /// simulation's step, not a parameter).
    pub period_s: f64,
    /// Motor feedback older than this is missing, ns.
    pub feedback_timeout_ns: u64,
    /// A scan older than this stops the vehicle, ns.
    pub scan_timeout_ns: u64,
    /// Heading loop gain, (rad/s) per rad.
    pub heading_gain: f64,
    /// The turn-rate reference goes from 0 to the vehicle's limit in this
    /// long at the quickest, s.
    pub turn_ramp_s: f64,
    /// Deceleration of an emergency stop, m/s^2.
    pub emergency_decel_mps2: f64,
    /// Whether the protective field is watched (off only for bench tests
    /// without a scanner).
    pub protective_field: bool,
    /// How far after its arrival a command may stay valid, whatever its
    /// valid-until says, ns.
    pub max_command_validity_ns: u64,
    /// Servo weights.
    pub weights: ServoWeights,
    /// The protective field: added ahead of the stopping distance, m ...
    pub field_margin_m: f64,
    /// ... and on each side of the footprint, m.
    pub field_side_margin_m: f64,
    /// Returns inside the field needed to trigger it.
    pub field_min_points: usize,
    /// Pose fusion noise.
    pub fusion: FusionConfig,
}

impl LoopConfig {
    /// The settings a parameter file's `[wheels]` gives (`servo`, `field`
    /// and `fusion` included). The protective field is always watched:
    /// only `agv run wheels --no-protective-field` turns it off, never a
    /// file.
    pub fn from_params(p: &WheelsParams) -> Self {
        let ns = |ms: u64| ms.saturating_mul(1_000_000);
        Self {
            period_s: PERIOD_NS as f64 / 1e9,
            feedback_timeout_ns: ns(p.feedback_timeout_ms),
            scan_timeout_ns: ns(p.scan_timeout_ms),
            heading_gain: p.heading_gain_per_s,
            turn_ramp_s: p.turn_ramp_s,
            emergency_decel_mps2: p.emergency_decel_mps2,
            protective_field: true,
            max_command_validity_ns: ns(p.max_command_validity_ms),
            weights: ServoWeights::from_params(&p.servo),
            field_margin_m: p.field.margin_m,
            field_side_margin_m: p.field.side_margin_m,
            field_min_points: p.field.min_points as usize,
            fusion: FusionConfig::from_params(&p.fusion),
        }
    }
}

impl Default for LoopConfig {
    /// The default `[wheels]`.
    fn default() -> Self {
        Self::from_params(&WheelsParams::default())
    }
}

/// The latest inputs, as the process has them this cycle.
#[derive(Debug, Clone, Copy, Default)]
pub struct Inputs<'a> {
    /// Latest drive command.
    pub command: Option<&'a DriveCommand>,
    /// Latest motor feedback.
    pub feedback: Option<&'a MotorFeedback>,
    /// Latest scan.
    pub scan: Option<&'a ScanFrame>,
    /// A NAV fix that arrived since the last cycle.
    pub nav: Option<&'a NavPose>,
}

/// Largest heading reference taken as meant, rad (about 160 turns).
const MAX_HEADING_RAD: f64 = 1000.0;

/// The drive command as the loop uses it, in f64, checked.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Command {
    speed: f64,
    heading: f64,
    mode: DriveMode,
    /// Its valid-until after the cap.
    valid_until_ns: u64,
}

/// What one cycle decided.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Output {
    /// Voltages to apply.
    pub voltages: Voltages,
    /// Whether the motors are enabled (false: 0 V, feedback missing).
    pub enabled: bool,
    /// Why the vehicle is not driving (None while driving).
    pub stop_reason: Option<StopReason>,
    /// Measured wheel speeds.
    pub wheels: WheelSpeeds,
    /// Wheel speed references.
    pub wheel_refs: WheelSpeeds,
    /// Speed and turn-rate references after limits.
    pub v_ref: f64,
    /// Turn-rate reference.
    pub omega_ref: f64,
    /// Measured forward speed and turn rate.
    pub v: f64,
    /// Measured turn rate.
    pub omega: f64,
    /// Latched stops, [`agv_shared::msg::WheelState::latches`] bits.
    pub latches: u8,
}

/// The wheel loop's state.
#[derive(Debug, Clone)]
pub struct WheelController {
    config: LoopConfig,
    params: Params,
    field: FieldConfig,
    servo: DriveServo,
    fusion: PoseFusion,
    v_ref: f64,
    omega_ref: f64,
    last_nav_seq: Option<u64>,
    /// The protective-field verdict for the scan last checked: (seq,
    /// stamp, speed it was checked for, triggered). A scan arrives at
    /// 25 Hz and the loop runs at 1 kHz: re-check only for a new scan or a
    /// higher speed.
    field_cache: Option<(u64, u64, f64, bool)>,
    latch: StopLatch,
    /// The command last seen, (seq, stamp), and when it arrived, ns: its
    /// validity is capped from its arrival.
    command_arrival: Option<((u64, u64), u64)>,
}

impl WheelController {
    /// Designs the servo and checks it; refuses an unstable design.
    pub fn new(params: &Params, config: LoopConfig) -> Result<Self, DesignError> {
        let motor = MotorModel::from_params(&params.motor);
        let kinematics = DiffDrive::from_params(&params.vehicle);
        let servo = WheelServo::new(design(&motor, config.period_s, &config.weights)?, motor);
        let v = &params.vehicle;
        Ok(Self {
            config,
            params: *params,
            field: FieldConfig {
                front_m: v.footprint_length_m / 2.0,
                half_width_m: v.footprint_width_m / 2.0,
                margin_m: config.field_margin_m,
                side_margin_m: config.field_side_margin_m,
                decel_mps2: v.stop_decel_mps2,
                min_points: config.field_min_points,
            },
            servo: DriveServo::new(kinematics, servo),
            fusion: PoseFusion::new(config.fusion),
            v_ref: 0.0,
            omega_ref: 0.0,
            last_nav_seq: None,
            field_cache: None,
            latch: StopLatch::default(),
            command_arrival: None,
        })
    }

    /// The pose filter.
    pub fn fusion(&self) -> &PoseFusion {
        &self.fusion
    }

    /// Applies a latch or release request (the `safety/stop` topic).
    pub fn on_stop_request(&mut self, request: &StopRequest) {
        self.latch.apply(request);
    }

    /// Starts with the operator's stop latched (found on record at start),
    /// decided at `issued_ns`.
    pub fn latch_operator_stop(&mut self, issued_ns: u64) {
        self.latch = StopLatch::operator_latched(issued_ns);
    }

    /// The latched stops.
    pub fn latch(&self) -> StopLatch {
        self.latch
    }

    /// Sets the pose (e.g. the scenario's start) before the first fix.
    pub fn set_pose(&mut self, now_ns: u64, x: f64, y: f64, heading: f64) {
        self.fusion
            .reset(now_ns, x, y, heading, self.config.fusion.start_sigma_m);
    }

    /// One control cycle at `now_ns`.
    pub fn update(&mut self, now_ns: u64, inputs: &Inputs<'_>) -> Output {
        let kinematics = *self.servo.kinematics();
        // Every cycle, so a command's arrival is its real arrival even while
        // feedback is missing.
        let command = self.read_command(now_ns, inputs.command);
        // Feedback first: without it there is no loop to close.
        let feedback = inputs.feedback.filter(|f| {
            now_ns.saturating_sub(f.header.stamp_ns) <= self.config.feedback_timeout_ns
                && f.left_radps.is_finite()
                && f.right_radps.is_finite()
                && f.fault == 0
        });
        let Some(feedback) = feedback else {
            self.servo.reset();
            self.v_ref = 0.0;
            self.omega_ref = 0.0;
            return Output {
                enabled: false,
                stop_reason: Some(StopReason::MotorFeedback),
                latches: self.latch.bits(),
                ..Output::default()
            };
        };
        let wheels = WheelSpeeds {
            left: f64::from(feedback.left_radps),
            right: f64::from(feedback.right_radps),
        };
        let (v, omega) = kinematics.forward(wheels);
        self.fusion.predict(
            now_ns,
            v * self.config.period_s,
            omega * self.config.period_s,
        );
        if let Some(nav) = inputs.nav
            && self.last_nav_seq != Some(nav.header.seq)
        {
            self.last_nav_seq = Some(nav.header.seq);
            if nav.status == u8::from(NavStatus::Valid) {
                self.fusion
                    .correct(nav.header.stamp_ns, nav.x_m, nav.y_m, nav.heading_rad);
            }
        }

        // The field is sized for the faster of the current speed and the
        // commanded one: a vehicle stopped by an object must not start
        // again into it just because its stopping distance shrank at rest.
        let commanded = match command {
            Some(Ok(c)) => c.speed.abs(),
            _ => 0.0,
        };
        let stop = self.stop_reason(now_ns, inputs, command, v.abs().max(commanded));
        let vehicle = &self.params.vehicle;
        let dt = self.config.period_s;
        let (v_target, omega_target, decel) = match (stop, command) {
            (None, Some(Ok(cmd))) => {
                let heading = self.fusion.estimate().0[2];
                let omega = heading_rate(
                    cmd.heading,
                    heading,
                    0.0,
                    self.config.heading_gain,
                    vehicle.max_turn_rate_radps,
                );
                (cmd.speed, omega, vehicle.stop_decel_mps2)
            }
            (
                Some(
                    StopReason::Emergency
                    | StopReason::ProtectiveField
                    | StopReason::OperatorStop
                    | StopReason::InvalidCommand,
                ),
                _,
            ) => (0.0, 0.0, self.config.emergency_decel_mps2),
            _ => (0.0, 0.0, vehicle.stop_decel_mps2),
        };
        // Accelerate at the limit, brake at the stop deceleration.
        let speeding_up = v_target.abs() > self.v_ref.abs();
        let v_step = if speeding_up {
            vehicle.max_accel_mps2
        } else {
            decel
        } * dt;
        let v_next = rate_limit(self.v_ref, v_target, v_step);
        // Turn rate changes from 0 to the limit over `turn_ramp_s` at most.
        let omega_step = vehicle.max_turn_rate_radps / self.config.turn_ramp_s * dt;
        let omega_next = rate_limit(self.omega_ref, omega_target, omega_step);
        let reference = TwistReference {
            v: v_next,
            v_accel: (v_next - self.v_ref) / dt,
            omega: omega_next,
            omega_accel: (omega_next - self.omega_ref) / dt,
        };
        self.v_ref = v_next;
        self.omega_ref = omega_next;
        let voltages = self.servo.step(wheels, reference);
        let supply = self.servo.supply_v();
        let within = |u: f64| u.is_finite() && u.abs() <= supply;
        if !(within(voltages.left) && within(voltages.right)) {
            // Whatever went in, nothing absurd goes out to the motors.
            self.servo.reset();
            self.v_ref = 0.0;
            self.omega_ref = 0.0;
            return Output {
                enabled: false,
                stop_reason: Some(StopReason::OutputFault),
                wheels,
                v,
                omega,
                latches: self.latch.bits(),
                ..Output::default()
            };
        }
        Output {
            voltages,
            enabled: true,
            latches: self.latch.bits(),
            stop_reason: stop,
            wheels,
            wheel_refs: kinematics.inverse(v_next, omega_next),
            v_ref: v_next,
            omega_ref: omega_next,
            v,
            omega,
        }
    }

    /// The command as f64, its validity capped from its arrival; `Err` when
    /// a value is not finite after the conversion.
    fn read_command(
        &mut self,
        now_ns: u64,
        command: Option<&DriveCommand>,
    ) -> Option<Result<Command, StopReason>> {
        let cmd = command?;
        let key = (cmd.header.seq, cmd.header.stamp_ns);
        let arrived_ns = match self.command_arrival {
            Some((seen, at)) if seen == key => at,
            _ => {
                self.command_arrival = Some((key, now_ns));
                now_ns
            }
        };
        let (speed, heading) = (f64::from(cmd.speed_mps), f64::from(cmd.heading_rad));
        // A heading beyond a thousand radians is finite but meaningless:
        // wrapping it loses every digit that mattered.
        if !speed.is_finite() || !heading.is_finite() || heading.abs() > MAX_HEADING_RAD {
            return Some(Err(StopReason::InvalidCommand));
        }
        let max_speed = self.params.vehicle.max_speed_mps;
        Some(Ok(Command {
            speed: speed.clamp(-max_speed, max_speed),
            heading,
            mode: cmd.mode(),
            valid_until_ns: cmd.valid_until_ns.min(
                arrived_ns
                    .min(cmd.header.stamp_ns)
                    .saturating_add(self.config.max_command_validity_ns),
            ),
        }))
    }

    fn stop_reason(
        &mut self,
        now_ns: u64,
        inputs: &Inputs<'_>,
        command: Option<Result<Command, StopReason>>,
        field_speed: f64,
    ) -> Option<StopReason> {
        // Latches first: nothing a command says overrides them.
        if self.latch.operator() {
            return Some(StopReason::OperatorStop);
        }
        if self.latch.shutdown() {
            return Some(StopReason::Shutdown);
        }
        // An expired command stays expired (time only moves forward), so the
        // vehicle stays stopped until a newer command with a later
        // valid-until arrives; no extra latch is needed.
        let command_stop = match command {
            None => Some(StopReason::NoCommand),
            Some(Err(reason)) => Some(reason),
            Some(Ok(cmd)) if now_ns > cmd.valid_until_ns => Some(StopReason::StaleCommand),
            Some(Ok(cmd)) => match cmd.mode {
                DriveMode::Drive if cmd.speed < 0.0 => Some(StopReason::NoRearField),
                DriveMode::Drive => None,
                DriveMode::Stop => Some(StopReason::Commanded),
                DriveMode::Emergency => Some(StopReason::Emergency),
            },
        };
        if command_stop.is_some() {
            return command_stop;
        }
        if self.config.protective_field {
            match inputs.scan {
                Some(scan)
                    if now_ns.saturating_sub(scan.header.stamp_ns)
                        <= self.config.scan_timeout_ns =>
                {
                    let key = (scan.header.seq, scan.header.stamp_ns);
                    let verdict = match self.field_cache {
                        Some((seq, stamp, speed, hit))
                            if (seq, stamp) == key && speed >= field_speed =>
                        {
                            hit
                        }
                        _ => {
                            let hit = triggered(&self.field, scan, field_speed);
                            self.field_cache = Some((key.0, key.1, field_speed, hit));
                            hit
                        }
                    };
                    if verdict {
                        return Some(StopReason::ProtectiveField);
                    }
                }
                _ => return Some(StopReason::StaleScan),
            }
        }
        None
    }
}

#[cfg(test)]
mod tests;
