//! Differential-drive kinematics (thesis Eqs. 3.15-3.19) and odometry.
use agv_shared::params::VehicleParams;

/// Wheel radius and half-track of a differential drive.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiffDrive {
    /// Wheel radius r, m.
    pub wheel_radius_m: f64,
    /// Wheel-to-centre distance l, m.
    pub half_track_m: f64,
}

/// Left and right wheel angular speeds, rad/s.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct WheelSpeeds {
    /// Left wheel, rad/s.
    pub left: f64,
    /// Right wheel, rad/s.
    pub right: f64,
}

/// A planar pose (the shared one); the odometry's heading is not wrapped.
pub use agv_shared::geometry::Pose as Pose2;

impl DiffDrive {
    /// The configured vehicle.
    pub fn from_params(p: &VehicleParams) -> Self {
        Self {
            wheel_radius_m: p.wheel_radius_m,
            half_track_m: p.half_track_m,
        }
    }

    /// (v, omega) from wheel speeds: v = r (wR + wL) / 2, omega = r (wR - wL) / (2 l).
    pub fn forward(&self, w: WheelSpeeds) -> (f64, f64) {
        let r = self.wheel_radius_m;
        (
            r * (w.right + w.left) * 0.5,
            r * (w.right - w.left) / (2.0 * self.half_track_m),
        )
    }

    /// Wheel speeds for (v, omega): wR = (v + omega l) / r, wL = (v - omega l) / r.
    pub fn inverse(&self, v: f64, omega: f64) -> WheelSpeeds {
        let r = self.wheel_radius_m;
        let l = self.half_track_m;
        WheelSpeeds {
            left: (v - omega * l) / r,
            right: (v + omega * l) / r,
        }
    }

    /// Integrates `pose` over `dt` with constant (v, omega), exactly on
    /// the arc (straight line when omega is 0).
    pub fn integrate(&self, pose: Pose2, v: f64, omega: f64, dt: f64) -> Pose2 {
        let dtheta = omega * dt;
        let (dx, dy) = if dtheta.abs() < 1e-9 {
            let mid = pose.heading + 0.5 * dtheta;
            (v * dt * mid.cos(), v * dt * mid.sin())
        } else {
            let radius = v / omega;
            (
                radius * ((pose.heading + dtheta).sin() - pose.heading.sin()),
                -radius * ((pose.heading + dtheta).cos() - pose.heading.cos()),
            )
        };
        Pose2 {
            x: pose.x + dx,
            y: pose.y + dy,
            heading: pose.heading + dtheta,
        }
    }
}

/// Wraps an angle to (-pi, pi]. Not `agv_shared::geometry::wrap_angle`,
/// which maps pi to -pi and rounds differently near zero.
pub fn wrap_angle(a: f64) -> f64 {
    let two_pi = core::f64::consts::TAU;
    let mut w = a.rem_euclid(two_pi);
    if w > core::f64::consts::PI {
        w -= two_pi;
    }
    w
}

#[cfg(test)]
mod tests {
    use super::*;

    fn thesis() -> DiffDrive {
        DiffDrive::from_params(&VehicleParams::default())
    }

    #[test]
    fn inverse_undoes_forward() {
        let k = thesis();
        let w = k.inverse(0.25, 0.3);
        let (v, omega) = k.forward(w);
        assert!((v - 0.25).abs() < 1e-12 && (omega - 0.3).abs() < 1e-12);
        // 0.25 m/s straight is 3.333 rad/s on each wheel (docs/algorithms.md#drive-train-numbers).
        let straight = k.inverse(0.25, 0.0);
        assert!((straight.left - 3.3333).abs() < 1e-3);
        assert_eq!(straight.left, straight.right);
    }

    #[test]
    fn a_full_circle_comes_back_to_the_start() {
        let k = thesis();
        let mut pose = Pose2::default();
        let omega = 0.5;
        let steps = 1000;
        let dt = core::f64::consts::TAU / omega / steps as f64;
        for _ in 0..steps {
            pose = k.integrate(pose, 0.3, omega, dt);
        }
        assert!(pose.x.abs() < 1e-9 && pose.y.abs() < 1e-9, "{pose:?}");
        assert!((wrap_angle(pose.heading)).abs() < 1e-9);
    }

    #[test]
    fn angles_wrap_into_the_half_open_interval() {
        assert!((wrap_angle(3.0 * core::f64::consts::PI) - core::f64::consts::PI).abs() < 1e-12);
        assert!((wrap_angle(-0.1) + 0.1).abs() < 1e-12);
        assert!((wrap_angle(core::f64::consts::TAU + 0.2) - 0.2).abs() < 1e-12);
    }
}
