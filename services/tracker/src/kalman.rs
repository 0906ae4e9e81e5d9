//! The constant-velocity Kalman filter of one track. State [x, vx, y, vy];
//! process noise as in thesis Eq. 4.6 (piecewise-constant white
//! acceleration, per axis sigma_a^2 [[T^4/4, T^3/2], [T^3/2, T^2]]);
//! position measurements through H = [1 0 0 0; 0 0 1 0] (the thesis'
//! C = [0 1 0 0; 0 0 0 1] would read positions as velocities:
//! docs/algorithms.md#measurement-matrix).
use nalgebra::{Matrix2, Matrix2x4, Matrix4, Vector2, Vector4};

/// Filter settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KalmanConfig {
    /// Acceleration noise 1-sigma, m/s^2 (a walking person: about 0.5-1).
    pub accel_sigma: f64,
    /// Measurement noise of a cluster centroid, 1-sigma m.
    pub measurement_sigma: f64,
    /// How far the centre of a truncated cluster (cut by the field of
    /// view or by something in front) may be from the object's, 1-sigma
    /// m: about a person's size. Used to associate it, never fused.
    pub truncated_sigma: f64,
    /// Initial velocity uncertainty, 1-sigma m/s.
    pub initial_velocity_sigma: f64,
}

impl KalmanConfig {
    /// The settings a parameter file's `[tracker.kalman]` gives.
    pub fn from_params(p: &agv_shared::params::KalmanParams) -> Self {
        Self {
            accel_sigma: p.accel_sigma_mps2,
            measurement_sigma: p.measurement_sigma_m,
            truncated_sigma: p.truncated_sigma_m,
            initial_velocity_sigma: p.initial_velocity_sigma_mps,
        }
    }
}

impl Default for KalmanConfig {
    /// The default `[tracker.kalman]`.
    fn default() -> Self {
        Self::from_params(&agv_shared::params::KalmanParams::default())
    }
}

/// One filter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Kalman {
    /// State [x, vx, y, vy].
    pub x: Vector4<f64>,
    /// Covariance.
    pub p: Matrix4<f64>,
}

fn h() -> Matrix2x4<f64> {
    Matrix2x4::new(1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0)
}

impl Kalman {
    /// A filter at `position`, velocity unknown.
    pub fn new(position: [f64; 2], config: &KalmanConfig) -> Self {
        let r = config.measurement_sigma.powi(2);
        let v = config.initial_velocity_sigma.powi(2);
        Self {
            x: Vector4::new(position[0], 0.0, position[1], 0.0),
            p: Matrix4::from_diagonal(&Vector4::new(r, v, r, v)),
        }
    }

    /// Predicts over `dt` seconds.
    pub fn predict(&mut self, dt: f64, config: &KalmanConfig) {
        let f = Matrix4::new(
            1.0, dt, 0.0, 0.0, //
            0.0, 1.0, 0.0, 0.0, //
            0.0, 0.0, 1.0, dt, //
            0.0, 0.0, 0.0, 1.0,
        );
        let q_axis = Matrix2::new(
            dt.powi(4) / 4.0,
            dt.powi(3) / 2.0,
            dt.powi(3) / 2.0,
            dt * dt,
        ) * config.accel_sigma.powi(2);
        let mut q = Matrix4::zeros();
        q.fixed_view_mut::<2, 2>(0, 0).copy_from(&q_axis);
        q.fixed_view_mut::<2, 2>(2, 2).copy_from(&q_axis);
        self.x = f * self.x;
        self.p = f * self.p * f.transpose() + q;
    }

    /// Innovation and its covariance for a position measurement with
    /// 1-sigma noise `sigma`.
    pub fn innovation(&self, z: [f64; 2], sigma: f64) -> (Vector2<f64>, Matrix2<f64>) {
        let h = h();
        let s = h * self.p * h.transpose() + Matrix2::identity() * sigma.powi(2);
        (Vector2::new(z[0], z[1]) - h * self.x, s)
    }

    /// Squared Mahalanobis distance of a measurement with 1-sigma noise
    /// `sigma` (chi-square, 2 dof).
    pub fn mahalanobis2(&self, z: [f64; 2], sigma: f64) -> f64 {
        let (nu, s) = self.innovation(z, sigma);
        s.try_inverse()
            .map_or(f64::INFINITY, |si| nu.dot(&(si * nu)))
    }

    /// Fuses a position measurement with 1-sigma noise `sigma`.
    pub fn update(&mut self, z: [f64; 2], sigma: f64) {
        let (nu, s) = self.innovation(z, sigma);
        let Some(si) = s.try_inverse() else {
            return;
        };
        let h = h();
        let k = self.p * h.transpose() * si;
        self.x += k * nu;
        // Joseph form keeps P symmetric and positive.
        let i_kh = Matrix4::identity() - k * h;
        let r = Matrix2::identity() * sigma.powi(2);
        self.p = i_kh * self.p * i_kh.transpose() + k * r * k.transpose();
    }

    /// Position.
    pub fn position(&self) -> [f64; 2] {
        [self.x[0], self.x[2]]
    }

    /// Velocity.
    pub fn velocity(&self) -> [f64; 2] {
        [self.x[1], self.x[3]]
    }

    /// Speed and its 1-sigma from the velocity covariance.
    pub fn speed_and_sigma(&self) -> (f64, f64) {
        let (vx, vy) = (self.x[1], self.x[3]);
        let speed = vx.hypot(vy);
        let var = if speed > 1e-9 {
            let (ux, uy) = (vx / speed, vy / speed);
            ux * ux * self.p[(1, 1)] + 2.0 * ux * uy * self.p[(1, 3)] + uy * uy * self.p[(3, 3)]
        } else {
            0.5 * (self.p[(1, 1)] + self.p[(3, 3)])
        };
        (speed, var.max(0.0).sqrt())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_the_thesis_figures() {
        let c = KalmanConfig::default();
        assert_eq!((c.accel_sigma, c.measurement_sigma), (0.5, 0.03));
        assert_eq!((c.truncated_sigma, c.initial_velocity_sigma), (0.3, 1.5));
    }

    #[test]
    fn constant_velocity_target_is_learned() {
        let cfg = KalmanConfig::default();
        let mut kf = Kalman::new([0.0, 0.0], &cfg);
        for k in 1..=50 {
            kf.predict(0.04, &cfg);
            let t = f64::from(k) * 0.04;
            kf.update([0.3 * t, 1.0], cfg.measurement_sigma);
        }
        let v = kf.velocity();
        assert!((v[0] - 0.3).abs() < 0.01 && v[1].abs() < 0.01, "{v:?}");
        assert!(kf.mahalanobis2([0.3 * 2.0 + 0.012, 1.0], cfg.measurement_sigma) < 9.21);
        assert!(kf.mahalanobis2([5.0, 5.0], cfg.measurement_sigma) > 1e3);
    }
}
