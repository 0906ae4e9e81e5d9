//! The thesis' controller test (Figs. 5.2-5.6), in process: a 20 s speed
//! and turn-rate profile through the servo and the plant model.
//!
//! Speed ramps 0 to 0.25 m/s over 0-2 s, holds, and ramps back to 0 over
//! 18-20 s. Turn rate ramps (0.5 s) to +0.3 rad/s from 4.5 s, back to 0 at
//! 8 s; the same to -0.3 rad/s from 12 s, back to 0 at 14.5 s. Errors are
//! reference minus plant: speed, and heading against the integral of the
//! reference turn rate.
use crate::drive::{DriveServo, TwistReference, heading_rate};
use crate::kinematics::{DiffDrive, Pose2};
use crate::lqr::DesignError;
use crate::model::MotorModel;
use crate::plant::Plant;
use crate::servo::{ServoWeights, WheelServo, design};
use agv_shared::params::Params;
use serde::{Deserialize, Serialize};

/// Profile length, s.
pub const DURATION_S: f64 = 20.0;
/// Control period, s.
pub const PERIOD_S: f64 = 1e-3;
/// Heading loop gain, (rad/s) per rad: the feedforward does the turning;
/// this only removes what the servo lag leaves.
pub const HEADING_GAIN: f64 = 5.0;
/// One recorded sample every this many periods (100 Hz).
const RECORD_EVERY: usize = 10;

/// One recorded instant.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
pub struct ProfileSample {
    /// Time, s.
    pub t: f64,
    /// Speed reference and plant speed, m/s.
    pub v_ref: f64,
    /// Plant speed, m/s.
    pub v: f64,
    /// Turn-rate reference, rad/s.
    pub omega_ref: f64,
    /// Plant turn rate, rad/s.
    pub omega: f64,
    /// Heading reference (integral of omega_ref), rad.
    pub heading_ref: f64,
    /// Plant heading, rad.
    pub heading: f64,
    /// Left and right voltages, V.
    pub left_v: f64,
    /// Right voltage, V.
    pub right_v: f64,
}

/// Servo gains, for the report.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
pub struct GainsReport {
    /// Feedback on speed and acceleration.
    pub kx: [f64; 2],
    /// Feedback on the integral.
    pub ki: f64,
    /// Largest closed-loop pole magnitude.
    pub spectral_radius: f64,
    /// Riccati iterations.
    pub iterations: usize,
}

/// What `agv profile` reports.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ProfileReport {
    /// Largest |reference speed - plant speed|, m/s.
    pub max_speed_error_mps: f64,
    /// Largest |reference heading - plant heading|, rad.
    pub max_heading_error_rad: f64,
    /// Largest |voltage| on either wheel, V.
    pub peak_voltage_v: f64,
    /// 10-90 % rise of the plant speed to the cruise speed, s.
    pub rise_time_s: Option<f64>,
    /// Control period, s.
    pub period_s: f64,
    /// The servo.
    pub gains: GainsReport,
    /// 100 Hz time series for plots.
    pub samples: Vec<ProfileSample>,
}

/// Piecewise-linear reference: value and slope at `t`.
fn ramp(t: f64, points: &[(f64, f64)]) -> (f64, f64) {
    for pair in points.windows(2) {
        let ((t0, v0), (t1, v1)) = (pair[0], pair[1]);
        if t >= t0 && t < t1 {
            let slope = (v1 - v0) / (t1 - t0);
            return (v0 + slope * (t - t0), slope);
        }
    }
    (points.last().map_or(0.0, |p| p.1), 0.0)
}

/// Speed (m/s) and its slope at `t`.
pub fn speed_reference(t: f64) -> (f64, f64) {
    ramp(t, &[(0.0, 0.0), (2.0, 0.25), (18.0, 0.25), (20.0, 0.0)])
}

/// Turn rate (rad/s) and its slope at `t`.
pub fn turn_reference(t: f64) -> (f64, f64) {
    ramp(
        t,
        &[
            (0.0, 0.0),
            (4.5, 0.0),
            (5.0, 0.3),
            (7.5, 0.3),
            (8.0, 0.0),
            (12.0, 0.0),
            (12.5, -0.3),
            (14.0, -0.3),
            (14.5, 0.0),
        ],
    )
}

/// Runs the profile with the configured vehicle and servo weights.
pub fn run(params: &Params, weights: &ServoWeights) -> Result<ProfileReport, DesignError> {
    let motor = MotorModel::from_params(&params.motor);
    let kinematics = DiffDrive::from_params(&params.vehicle);
    let servo_design = design(&motor, PERIOD_S, weights)?;
    let mut servo = DriveServo::new(kinematics, WheelServo::new(servo_design, motor));
    let mut plant = Plant::new(motor, kinematics, Pose2::default());
    let steps = (DURATION_S / PERIOD_S).round() as usize;

    let mut heading_ref = 0.0;
    let mut odometry = Pose2::default();
    let mut report = ProfileReport {
        max_speed_error_mps: 0.0,
        max_heading_error_rad: 0.0,
        peak_voltage_v: 0.0,
        rise_time_s: None,
        period_s: PERIOD_S,
        gains: GainsReport {
            kx: [servo_design.kx[0], servo_design.kx[1]],
            ki: servo_design.ki,
            spectral_radius: servo_design.spectral_radius,
            iterations: servo_design.iterations,
        },
        samples: Vec::with_capacity(steps / RECORD_EVERY + 1),
    };
    let cruise = speed_reference(10.0).0;
    let (mut t10, mut t90) = (None, None);
    for k in 0..steps {
        let t = k as f64 * PERIOD_S;
        let (v_ref, v_accel) = speed_reference(t);
        let (omega_ff, omega_accel) = turn_reference(t);
        let measured = plant.wheels();
        let omega = heading_rate(heading_ref, odometry.heading, omega_ff, HEADING_GAIN, 10.0);
        let u = servo.step(
            measured,
            TwistReference {
                v: v_ref,
                v_accel,
                omega,
                omega_accel,
            },
        );
        plant.step(u.left, u.right, PERIOD_S);
        // Odometry from the encoders, as the wheel loop has it.
        let (v_meas, w_meas) = kinematics.forward(plant.wheels());
        odometry = kinematics.integrate(odometry, v_meas, w_meas, PERIOD_S);
        // The reference heading integrates exactly (piecewise linear rate).
        let t_next = t + PERIOD_S;
        heading_ref += 0.5 * (omega_ff + turn_reference(t_next).0) * PERIOD_S;

        let (v, w) = plant.twist();
        let speed_error = (speed_reference(t_next).0 - v).abs();
        let heading_error = (heading_ref - plant.pose().heading).abs();
        report.max_speed_error_mps = report.max_speed_error_mps.max(speed_error);
        report.max_heading_error_rad = report.max_heading_error_rad.max(heading_error);
        report.peak_voltage_v = report.peak_voltage_v.max(u.left.abs()).max(u.right.abs());
        if t10.is_none() && v >= 0.1 * cruise {
            t10 = Some(t_next);
        }
        if t90.is_none() && v >= 0.9 * cruise {
            t90 = Some(t_next);
        }
        if (k + 1) % RECORD_EVERY == 0 {
            report.samples.push(ProfileSample {
                t: t_next,
                v_ref: speed_reference(t_next).0,
                v,
                omega_ref: turn_reference(t_next).0,
                omega: w,
                heading_ref,
                heading: plant.pose().heading,
                left_v: u.left,
                right_v: u.right,
            });
        }
    }
    report.rise_time_s = t10.zip(t90).map(|(a, b)| b - a);
    Ok(report)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn profile_stays_within_the_thesis_simulated_bounds() {
        let report = run(&Params::default(), &ServoWeights::default()).expect("profile");
        // Thesis Ch. 5.1.1: max speed error 2.4e-4 m/s, heading 5.8e-4 rad.
        assert!(
            report.max_speed_error_mps <= 2.4e-4,
            "{}",
            report.max_speed_error_mps
        );
        assert!(
            report.max_heading_error_rad <= 5.8e-4,
            "{}",
            report.max_heading_error_rad
        );
        assert!(report.gains.spectral_radius < 1.0);
        assert!(report.peak_voltage_v < 24.0);
        assert_eq!(report.samples.len(), 2000);
    }

    #[test]
    fn references_follow_the_thesis_profile() {
        assert_eq!(speed_reference(1.0), (0.125, 0.125));
        assert_eq!(speed_reference(10.0), (0.25, 0.0));
        assert_eq!(speed_reference(21.0), (0.0, 0.0));
        assert!((turn_reference(6.0).0 - 0.3).abs() < 1e-12);
        assert!((turn_reference(13.0).0 + 0.3).abs() < 1e-12);
        assert_eq!(turn_reference(10.0), (0.0, 0.0));
    }
}
