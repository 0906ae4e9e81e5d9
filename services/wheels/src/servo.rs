//! The wheel-speed servo: discrete LQR with integral action (LQI) on the
//! ZOH model, designed at start-up from the model and the weights, plus
//! feedforward from the inverted model (two degrees of freedom).
//!
//! State z = [y, dy/dt, xi] with xi[k+1] = xi[k] + T (r[k] - y[k]); the law
//! is u = u_ff - kx . (x - x_ref) - ki xi. The acceleration dy/dt is not
//! measured: a two-state observer on the same ZOH model estimates it from
//! the measured speed and the applied voltage (poles `OBSERVER_POLE`).
//! Anti-windup: while the output saturates, the integrator is not advanced
//! in the direction that deepens the saturation (conditional integration).
use crate::lqr::{DesignError, clqr, dlqr, spectral_radius};
use crate::model::{DiscreteModel, MotorModel};
use nalgebra::{Matrix2, Matrix3, RowVector2, Vector2, Vector3};
use serde::{Deserialize, Serialize};

/// Observer poles in z (both): about 5x faster than the servo's slowest
/// pole at q/r = 100, so the estimate settles in a few milliseconds.
pub const OBSERVER_POLE: f64 = 0.5;

/// Weights of the servo design.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ServoWeights {
    /// Weight on the integral of the speed error.
    pub q_integral: f64,
    /// Weight on the voltage.
    pub r_voltage: f64,
}

impl ServoWeights {
    /// The weights a parameter file's `[wheels.servo]` gives.
    pub fn from_params(p: &agv_shared::params::ServoParams) -> Self {
        Self {
            q_integral: p.q_integral,
            r_voltage: p.r_voltage,
        }
    }
}

impl Default for ServoWeights {
    /// The default `[wheels.servo]`: q/r = 100, 80 ms rise, no overshoot
    /// (docs/algorithms.md#discrete-lqi).
    fn default() -> Self {
        Self::from_params(&agv_shared::params::ServoParams::default())
    }
}

/// Gains of a designed servo.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ServoDesign {
    /// Feedback on [y, dy/dt].
    pub kx: Vector2<f64>,
    /// Feedback on the integral state (negative: u grows with the error).
    pub ki: f64,
    /// Closed-loop poles' largest magnitude.
    pub spectral_radius: f64,
    /// Riccati iterations used.
    pub iterations: usize,
    /// Observer gain.
    pub observer_gain: Vector2<f64>,
    /// The sampled model designed on.
    pub model: DiscreteModel,
}

fn check(name: &'static str, value: f64) -> Result<(), DesignError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(DesignError::BadWeight { name, value })
    }
}

/// Designs the discrete LQI for `motor` sampled at `period_s`. Refuses a
/// design whose closed loop is not strictly inside the unit circle.
pub fn design(
    motor: &MotorModel,
    period_s: f64,
    weights: &ServoWeights,
) -> Result<ServoDesign, DesignError> {
    check("period_s", period_s)?;
    check("q_integral", weights.q_integral)?;
    check("r_voltage", weights.r_voltage)?;
    let model = motor.zoh(period_s);
    let (phi, gamma) = augmented(&model);
    let mut q = Matrix3::zeros();
    // Sampled cost approximated by Q T and R T (within 1 % of Van Loan's
    // exact sampling at 1 kHz for the thesis motor).
    q[(2, 2)] = weights.q_integral * period_s;
    let solution = dlqr(&phi, &gamma, &q, weights.r_voltage * period_s)?;
    let closed = phi - gamma * solution.k.transpose();
    let radius = spectral_radius(&closed);
    // NaN (a diverged design) must fail too.
    if radius.is_nan() || radius >= 1.0 {
        return Err(DesignError::Unstable { magnitude: radius });
    }
    Ok(ServoDesign {
        kx: Vector2::new(solution.k[0], solution.k[1]),
        ki: solution.k[2],
        spectral_radius: radius,
        iterations: solution.iterations,
        observer_gain: observer_gain(&model, OBSERVER_POLE)?,
        model,
    })
}

/// The augmented sampled system with the integrator xi[k+1] = xi[k] - T y.
fn augmented(model: &DiscreteModel) -> (Matrix3<f64>, Vector3<f64>) {
    let mut phi = Matrix3::zeros();
    phi.fixed_view_mut::<2, 2>(0, 0).copy_from(&model.phi);
    phi[(2, 0)] = -model.period_s;
    phi[(2, 2)] = 1.0;
    (phi, Vector3::new(model.gamma[0], model.gamma[1], 0.0))
}

/// Observer gain placing both poles of phi - L c at `pole` (Ackermann on
/// the dual system), c = [1, 0].
fn observer_gain(model: &DiscreteModel, pole: f64) -> Result<Vector2<f64>, DesignError> {
    let phi = model.phi;
    let c = RowVector2::new(1.0, 0.0);
    let observability = Matrix2::from_rows(&[c, c * phi]);
    let inv = observability
        .try_inverse()
        .ok_or(DesignError::Singular { stage: "observer" })?;
    // Desired characteristic polynomial (z - p)^2 evaluated at phi.
    let i = Matrix2::identity();
    let char_phi = (phi - i * pole) * (phi - i * pole);
    Ok(char_phi * inv * Vector2::new(0.0, 1.0))
}

/// The continuous LQI gain [k1, k2 | ki] for weights (q on the integral, r)
/// in the thesis' formulation (ξ' = r - y), to check designs against the
/// continuous-time numbers.
pub fn continuous_gains(motor: &MotorModel, q: f64, r: f64) -> Result<Vector3<f64>, DesignError> {
    let mut a = Matrix3::zeros();
    a.fixed_view_mut::<2, 2>(0, 0).copy_from(&motor.a());
    a[(2, 0)] = -1.0;
    let b = Vector3::new(0.0, motor.b0, 0.0);
    let mut qm = Matrix3::zeros();
    qm[(2, 2)] = q;
    clqr(&a, &b, &qm, r)
}

/// What the servo needs each period.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ServoReference {
    /// Wheel speed reference, rad/s.
    pub speed: f64,
    /// Its rate of change, rad/s^2.
    pub accel: f64,
}

/// One wheel's servo, running.
#[derive(Debug, Clone)]
pub struct WheelServo {
    design: ServoDesign,
    motor: MotorModel,
    estimate: Vector2<f64>,
    integral: f64,
    last_u: f64,
    saturated: bool,
}

impl WheelServo {
    /// A servo at rest.
    pub fn new(design: ServoDesign, motor: MotorModel) -> Self {
        Self {
            design,
            motor,
            estimate: Vector2::zeros(),
            integral: 0.0,
            last_u: 0.0,
            saturated: false,
        }
    }

    /// Forgets all state (after a fault or a halt).
    pub fn reset(&mut self) {
        self.estimate = Vector2::zeros();
        self.integral = 0.0;
        self.last_u = 0.0;
        self.saturated = false;
    }

    /// One period: from the measured wheel speed (rad/s) and the reference
    /// to the voltage to apply now, V, within the supply.
    pub fn step(&mut self, measured: f64, reference: ServoReference) -> f64 {
        let d = &self.design;
        // Correct the prediction with the measurement (current estimator),
        // then compute the law on the corrected state.
        let innovation = measured - self.estimate[0];
        let corrected = self.estimate + d.observer_gain * innovation;
        // Feedforward: the model inverted on the reference, evaluated half
        // a period ahead to compensate the zero-order hold's delay.
        let half = d.model.period_s * 0.5;
        let ff = self.motor.inverse(
            reference.speed + reference.accel * half,
            reference.accel,
            0.0,
        );
        let x_ref = Vector2::new(reference.speed, reference.accel);
        let unsaturated = ff - d.kx.dot(&(corrected - x_ref)) - d.ki * self.integral;
        let limit = self.motor.supply_v;
        let u = unsaturated.clamp(-limit, limit);
        self.saturated = u != unsaturated;
        // Conditional integration: hold the integrator while saturated in
        // the direction the error pushes.
        let error = reference.speed - measured;
        let pushes_deeper = self.saturated && (error * unsaturated) > 0.0;
        if !pushes_deeper {
            self.integral += d.model.period_s * error;
        }
        self.estimate = d.model.phi * corrected + d.model.gamma * u;
        self.last_u = u;
        u
    }

    /// The estimated [speed, acceleration].
    pub fn estimate(&self) -> Vector2<f64> {
        self.estimate
    }

    /// The supply voltage the output is clipped at, V.
    pub fn supply_v(&self) -> f64 {
        self.motor.supply_v
    }

    /// Whether the last output was clipped at the supply.
    pub fn saturated(&self) -> bool {
        self.saturated
    }

    /// The design in use.
    pub fn design(&self) -> &ServoDesign {
        &self.design
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use agv_shared::params::MotorParams;

    fn thesis() -> MotorModel {
        MotorModel::from_params(&MotorParams::default())
    }

    fn rel(a: f64, b: f64) -> f64 {
        ((a - b) / b).abs()
    }

    #[test]
    fn discrete_gains_match_the_independent_design() {
        // docs/algorithms.md#discrete-lqi, q/r = 1e2: Kd = [0.0953265, 9.7332e-5 | -9.87439],
        // and q/r = 1e3: Kd = [0.261172, 2.58801e-4 | -30.565].
        for (q, expected) in [
            (1e2, [0.0953265, 9.7332e-5, -9.87439]),
            (1e3, [0.261172, 2.58801e-4, -30.565]),
        ] {
            let d = design(
                &thesis(),
                1e-3,
                &ServoWeights {
                    q_integral: q,
                    r_voltage: 1.0,
                },
            )
            .expect("design");
            let got = [d.kx[0], d.kx[1], d.ki];
            for (g, e) in got.iter().zip(expected) {
                assert!(rel(*g, e) < 0.01, "q/r {q}: {got:?} vs {expected:?}");
            }
            assert!(d.spectral_radius < 1.0);
            assert!(d.iterations < 2000, "{} iterations", d.iterations);
        }
    }

    #[test]
    fn continuous_gains_match_the_thesis_weights() {
        // docs/algorithms.md#the-thesis-continuous-design: Q = diag(2, 0, 0), R = 1000 gives
        // K1 = [4.469500e-4, 4.916602e-7], K2 = 4.472136e-2.
        let k = continuous_gains(&thesis(), 2.0, 1000.0).expect("care");
        assert!(rel(k[0], 4.469500e-4) < 1e-4, "{k}");
        assert!(rel(k[1], 4.916602e-7) < 1e-4, "{k}");
        assert!(rel(-k[2], 4.472136e-2) < 1e-4, "{k}");
    }

    #[test]
    fn the_thesis_gains_are_unstable_at_1khz_and_a_bad_design_is_refused() {
        // The thesis' [9.8919 0.0109 | 1000], emulated at 1 kHz.
        let m = thesis().zoh(1e-3);
        let (phi, gamma) = augmented(&m);
        let k = Vector3::new(9.8919, 0.0109, -1000.0);
        let radius = spectral_radius(&(phi - gamma * k.transpose()));
        assert!(radius > 1.0, "{radius}");
        let e = design(
            &thesis(),
            1e-3,
            &ServoWeights {
                q_integral: -1.0,
                r_voltage: 1.0,
            },
        );
        assert!(matches!(
            e,
            Err(DesignError::BadWeight {
                name: "q_integral",
                ..
            })
        ));
    }

    #[test]
    fn servo_tracks_a_step_on_the_model_without_overshoot_past_the_supply() {
        let motor = thesis();
        let d = design(&motor, 1e-3, &ServoWeights::default()).expect("design");
        let mut servo = WheelServo::new(d, motor);
        let mut x = Vector2::zeros();
        let target = 3.333;
        for _ in 0..2000 {
            let u = servo.step(
                x[0],
                ServoReference {
                    speed: target,
                    accel: 0.0,
                },
            );
            assert!(u.abs() <= motor.supply_v);
            x = d.model.phi * x + d.model.gamma * u;
        }
        assert!((x[0] - target).abs() < 1e-6, "{}", x[0]);
        // The observer has found the (zero) acceleration too.
        assert!(servo.estimate()[1].abs() < 1e-3);
    }

    #[test]
    fn integrator_does_not_wind_up_while_saturated() {
        let motor = thesis();
        let d = design(&motor, 1e-3, &ServoWeights::default()).expect("design");
        let mut servo = WheelServo::new(d, motor);
        // A wheel held still (blocked) while asking for full speed.
        for _ in 0..5000 {
            servo.step(
                0.0,
                ServoReference {
                    speed: 200.0,
                    accel: 0.0,
                },
            );
        }
        assert!(servo.saturated());
        let held = servo.integral;
        for _ in 0..1000 {
            servo.step(
                0.0,
                ServoReference {
                    speed: 200.0,
                    accel: 0.0,
                },
            );
        }
        assert_eq!(servo.integral, held);
    }
}
