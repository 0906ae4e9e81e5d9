//! The simulated vehicle: two BLDC motors integrated finer than the control
//! period (RK4), and the differential drive on top. Used by `agv run plant`
//! and by the in-process profile and simulation.
use crate::kinematics::{DiffDrive, Pose2, WheelSpeeds, wrap_angle};
use crate::model::MotorModel;
use agv_shared::msg::{FusedPose, Header, MotorCommand, PoseStatus};
use nalgebra::Vector2;

/// Integration sub-steps per control period: the motor's electrical pole
/// (795 rad/s) needs steps well under 1 ms; 20 keep RK4 within 1e-7 of the
/// exact ZOH solution.
pub const SUBSTEPS: usize = 20;

/// Two motors and a vehicle.
#[derive(Debug, Clone)]
pub struct Plant {
    motor: MotorModel,
    drive: DiffDrive,
    left: Vector2<f64>,
    right: Vector2<f64>,
    pose: Pose2,
}

/// Everything that changes as a plant runs: what a restarted plant needs to
/// go on where the last one stopped.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PlantState {
    /// Left motor state (wheel speed rad/s, its rate).
    pub left: [f64; 2],
    /// Right motor state.
    pub right: [f64; 2],
    /// The vehicle's pose.
    pub pose: Pose2,
}

impl PlantState {
    /// Whether every number is finite (a checkpoint read back is checked).
    pub fn is_finite(&self) -> bool {
        self.left
            .iter()
            .chain(&self.right)
            .chain(&[self.pose.x, self.pose.y, self.pose.heading])
            .all(|v| v.is_finite())
    }
}

impl Plant {
    /// The plant's state now.
    pub fn state(&self) -> PlantState {
        PlantState {
            left: [self.left[0], self.left[1]],
            right: [self.right[0], self.right[1]],
            pose: self.pose,
        }
    }

    /// Goes on from `state` (a restart).
    pub fn restore(&mut self, state: PlantState) {
        self.left = Vector2::new(state.left[0], state.left[1]);
        self.right = Vector2::new(state.right[0], state.right[1]);
        self.pose = state.pose;
    }

    /// A plant at rest at `pose`.
    pub fn new(motor: MotorModel, drive: DiffDrive, pose: Pose2) -> Self {
        Self {
            motor,
            drive,
            left: Vector2::zeros(),
            right: Vector2::zeros(),
            pose,
        }
    }

    /// Applies the voltages (clipped to the supply, as the driver does) for
    /// `dt` seconds.
    pub fn step(&mut self, left_v: f64, right_v: f64, dt: f64) {
        let limit = self.motor.supply_v;
        // A driver applies 0 V for a value that is not a voltage: NaN
        // survives a clamp and would poison the model for good.
        let volts = |u: f64| {
            if u.is_finite() {
                u.clamp(-limit, limit)
            } else {
                0.0
            }
        };
        let (ul, ur) = (volts(left_v), volts(right_v));
        let h = dt / SUBSTEPS as f64;
        for _ in 0..SUBSTEPS {
            let before = self.wheels();
            self.left = rk4(&self.motor, self.left, ul, h);
            self.right = rk4(&self.motor, self.right, ur, h);
            let after = self.wheels();
            // Trapezoid over the sub-step for the vehicle motion.
            let (v0, w0) = self.drive.forward(before);
            let (v1, w1) = self.drive.forward(after);
            self.pose = self
                .drive
                .integrate(self.pose, 0.5 * (v0 + v1), 0.5 * (w0 + w1), h);
        }
    }

    /// Wheel angular speeds, rad/s.
    pub fn wheels(&self) -> WheelSpeeds {
        WheelSpeeds {
            left: self.left[0],
            right: self.right[0],
        }
    }

    /// True pose.
    pub fn pose(&self) -> Pose2 {
        self.pose
    }

    /// Forward speed and turn rate.
    pub fn twist(&self) -> (f64, f64) {
        self.drive.forward(self.wheels())
    }

    /// The `pose/true` sample at `now_ns`: where the vehicle really is.
    pub fn truth(&self, now_ns: u64) -> FusedPose {
        let (v, omega) = self.twist();
        FusedPose {
            header: Header {
                seq: 0,
                stamp_ns: now_ns,
            },
            x_m: self.pose.x,
            y_m: self.pose.y,
            heading_rad: wrap_angle(self.pose.heading),
            v_mps: v,
            omega_radps: omega,
            status: PoseStatus::Tracking.into(),
            ..FusedPose::default()
        }
    }

    /// The voltages a motor drive applies for `command` at `now_ns`: the
    /// command's while it is enabled and valid, else 0 V.
    pub fn applied(command: Option<&MotorCommand>, now_ns: u64) -> (f64, f64) {
        match command {
            Some(c) if c.enabled != 0 && c.valid_until_ns >= now_ns => {
                (f64::from(c.left_v), f64::from(c.right_v))
            }
            _ => (0.0, 0.0),
        }
    }
}

fn rk4(m: &MotorModel, x: Vector2<f64>, u: f64, h: f64) -> Vector2<f64> {
    let f = |x: Vector2<f64>| m.a() * x + m.b() * u;
    let k1 = f(x);
    let k2 = f(x + k1 * (h / 2.0));
    let k3 = f(x + k2 * (h / 2.0));
    let k4 = f(x + k3 * h);
    x + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use agv_shared::params::{MotorParams, VehicleParams};

    #[test]
    fn plant_agrees_with_the_exact_zoh_model() {
        let motor = MotorModel::from_params(&MotorParams::default());
        let drive = DiffDrive::from_params(&VehicleParams::default());
        let mut plant = Plant::new(motor, drive, Pose2::default());
        let d = motor.zoh(1e-3);
        let mut x = Vector2::zeros();
        for k in 0..500 {
            let u = if k < 250 { 1.2 } else { -0.4 };
            plant.step(u, u, 1e-3);
            x = d.phi * x + d.gamma * u;
            let err = (plant.wheels().left - x[0]).abs();
            assert!(err < 1e-7 * x[0].abs().max(1.0), "step {k}: {err}");
        }
    }
}
