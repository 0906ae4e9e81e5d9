//! The BLDC motor as the thesis models it (Ch. 3, Ch. 5.1.1):
//! G(s) = b0 / (s^2 + a1 s + a0), and its zero-order-hold discretisation.
//!
//! Units, as agv reads them: the input is the motor voltage in V (saturated
//! at the supply) and the output is the *wheel's* angular speed in rad/s.
//! The thesis' own units do not reconcile: with this model 0.25 m/s
//! (3.33 rad/s at the wheel) needs about 1.18 V, not the 2.8 V it reports.
//! The gains are designed on the model as given, so the controller is
//! consistent with the plant whatever the true units were.
use agv_shared::params::MotorParams;
use nalgebra::{Matrix2, Matrix3, Vector2};

/// Continuous model in state space: x = [y, dy/dt], y = wheel rad/s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotorModel {
    /// a0 = 1 / (tau_m tau_e).
    pub a0: f64,
    /// a1 = 1 / tau_e.
    pub a1: f64,
    /// b0 = N / (k_e tau_m tau_e).
    pub b0: f64,
    /// Supply voltage: |u| never exceeds it, V.
    pub supply_v: f64,
}

impl MotorModel {
    /// The model of the configured motor.
    pub fn from_params(p: &MotorParams) -> Self {
        Self {
            a0: p.a0(),
            a1: p.a1(),
            b0: p.b0(),
            supply_v: p.rated_voltage_v,
        }
    }

    /// A = [[0, 1], [-a0, -a1]].
    pub fn a(&self) -> Matrix2<f64> {
        Matrix2::new(0.0, 1.0, -self.a0, -self.a1)
    }

    /// B = [0, b0]^T.
    pub fn b(&self) -> Vector2<f64> {
        Vector2::new(0.0, self.b0)
    }

    /// Steady-state gain, (rad/s) / V.
    pub fn dc_gain(&self) -> f64 {
        self.b0 / self.a0
    }

    /// Voltage that holds speed `y` with acceleration `dy` and jerk `ddy`
    /// (the model inverted), V, before saturation.
    pub fn inverse(&self, y: f64, dy: f64, ddy: f64) -> f64 {
        (ddy + self.a1 * dy + self.a0 * y) / self.b0
    }

    /// Zero-order-hold discretisation for sampling period `period_s`:
    /// x[k+1] = phi x[k] + gamma u[k], exact for a piecewise-constant input.
    pub fn zoh(&self, period_s: f64) -> DiscreteModel {
        // exp([[A, B], [0, 0]] T) = [[phi, gamma], [0, 1]].
        let mut m = Matrix3::zeros();
        m.fixed_view_mut::<2, 2>(0, 0)
            .copy_from(&(self.a() * period_s));
        m.fixed_view_mut::<2, 1>(0, 2)
            .copy_from(&(self.b() * period_s));
        let e = m.exp();
        DiscreteModel {
            phi: e.fixed_view::<2, 2>(0, 0).into_owned(),
            gamma: e.fixed_view::<2, 1>(0, 2).into_owned(),
            period_s,
        }
    }
}

/// The sampled motor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiscreteModel {
    /// State transition over one period.
    pub phi: Matrix2<f64>,
    /// Input to state over one period.
    pub gamma: Vector2<f64>,
    /// The period, s.
    pub period_s: f64,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn thesis() -> MotorModel {
        MotorModel::from_params(&MotorParams::default())
    }

    #[test]
    fn dc_gain_and_the_voltage_for_thesis_cruise_speed() {
        let m = thesis();
        assert!((m.dc_gain() - 2.8153).abs() < 1e-3, "{}", m.dc_gain());
        // 0.25 m/s on a 0.075 m wheel is 3.333 rad/s: about 1.18 V.
        let v = m.inverse(0.25 / 0.075, 0.0, 0.0);
        assert!((v - 1.184).abs() < 0.002, "{v}");
    }

    #[test]
    fn zoh_matches_the_independent_computation_at_1khz() {
        // docs/algorithms.md#motor-model-and-discretisation: phi = [[0.965924, 6.470725e-4], [-58.82472,
        // 0.377735]], gamma = [0.0959351, 165.6098].
        let d = thesis().zoh(1e-3);
        let close = |a: f64, b: f64| ((a - b) / b).abs() < 2e-4;
        assert!(close(d.phi[(0, 0)], 0.965924), "{}", d.phi);
        assert!(close(d.phi[(0, 1)], 6.470725e-4), "{}", d.phi);
        assert!(close(d.phi[(1, 0)], -58.82472), "{}", d.phi);
        assert!(close(d.phi[(1, 1)], 0.377735), "{}", d.phi);
        assert!(close(d.gamma[0], 0.0959351), "{}", d.gamma);
        assert!(close(d.gamma[1], 165.6098), "{}", d.gamma);
    }
}
