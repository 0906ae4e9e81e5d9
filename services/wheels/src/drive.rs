//! From a twist reference (speed and turn rate, with their rates) to the
//! two wheel voltages: inverse kinematics, then one servo per wheel. And the
//! heading loop that turns the thesis' heading reference into a turn rate.
use crate::kinematics::{DiffDrive, WheelSpeeds, wrap_angle};
use crate::servo::{ServoReference, WheelServo};

/// What the vehicle should do this period.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TwistReference {
    /// Forward speed, m/s.
    pub v: f64,
    /// Its rate of change, m/s^2.
    pub v_accel: f64,
    /// Turn rate, rad/s.
    pub omega: f64,
    /// Its rate of change, rad/s^2.
    pub omega_accel: f64,
}

/// Two wheel servos behind the inverse kinematics.
#[derive(Debug, Clone)]
pub struct DriveServo {
    drive: DiffDrive,
    left: WheelServo,
    right: WheelServo,
}

/// Voltages for one period, V.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Voltages {
    /// Left motor, V.
    pub left: f64,
    /// Right motor, V.
    pub right: f64,
}

impl DriveServo {
    /// Two identical wheel servos.
    pub fn new(drive: DiffDrive, servo: WheelServo) -> Self {
        Self {
            drive,
            left: servo.clone(),
            right: servo,
        }
    }

    /// One period.
    pub fn step(&mut self, measured: WheelSpeeds, reference: TwistReference) -> Voltages {
        let speeds = self.drive.inverse(reference.v, reference.omega);
        let accels = self.drive.inverse(reference.v_accel, reference.omega_accel);
        Voltages {
            left: self.left.step(
                measured.left,
                ServoReference {
                    speed: speeds.left,
                    accel: accels.left,
                },
            ),
            right: self.right.step(
                measured.right,
                ServoReference {
                    speed: speeds.right,
                    accel: accels.right,
                },
            ),
        }
    }

    /// Forgets servo state.
    pub fn reset(&mut self) {
        self.left.reset();
        self.right.reset();
    }

    /// The supply voltage each wheel's output is clipped at, V.
    pub fn supply_v(&self) -> f64 {
        self.left.supply_v().min(self.right.supply_v())
    }

    /// The kinematics.
    pub fn kinematics(&self) -> &DiffDrive {
        &self.drive
    }
}

/// Turn rate that brings `heading` to `reference`: the feedforward rate
/// plus a proportional correction, clamped to `max_rate`.
pub fn heading_rate(
    reference: f64,
    heading: f64,
    feedforward: f64,
    gain: f64,
    max_rate: f64,
) -> f64 {
    (feedforward + gain * wrap_angle(reference - heading)).clamp(-max_rate, max_rate)
}

/// Moves `current` towards `target` by at most `max_step`; returns the new
/// value and the rate it implies over `dt`.
pub fn rate_limit(current: f64, target: f64, max_step: f64) -> f64 {
    current + (target - current).clamp(-max_step, max_step)
}
