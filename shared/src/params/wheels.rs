//! `[wheels]`, `[wheels.servo]`, `[wheels.field]` and `[wheels.fusion]`:
//! the wheel loop's deadlines and gains, the servo design's weights, the
//! protective field's margins, and the pose fusion's noise. The loop's
//! period is not here: it is the process' timer (1 kHz).
use super::check::Check;
use serde::{Deserialize, Serialize};

/// The wheel loop.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct WheelsParams {
    /// Motor feedback older than this is missing: 0 V, ms.
    pub feedback_timeout_ms: u64,
    /// A scan older than this stops the vehicle, ms (two LMS-151 periods
    /// at 25 Hz plus slack).
    pub scan_timeout_ms: u64,
    /// Heading loop gain, (rad/s) per rad of heading error.
    pub heading_gain_per_s: f64,
    /// The turn-rate reference goes from 0 to `vehicle.max_turn_rate_radps`
    /// in this long at the quickest, s.
    pub turn_ramp_s: f64,
    /// Deceleration of an emergency stop, m/s^2.
    pub emergency_decel_mps2: f64,
    /// A drive command stays valid at most this long after it arrived,
    /// whatever its own valid-until says, ms (the planner's are valid
    /// 0.3 s, a jog tool's 0.1 s). `agv run wheels --max-command-validity`
    /// overrides it.
    pub max_command_validity_ms: u64,
    /// The servo design.
    pub servo: ServoParams,
    /// The protective field.
    pub field: FieldParams,
    /// The pose fusion.
    pub fusion: FusionParams,
}

impl Default for WheelsParams {
    fn default() -> Self {
        Self {
            feedback_timeout_ms: 20,
            scan_timeout_ms: 200,
            heading_gain_per_s: 1.5,
            turn_ramp_s: 0.5,
            emergency_decel_mps2: 1.5,
            max_command_validity_ms: 500,
            servo: ServoParams::default(),
            field: FieldParams::default(),
            fusion: FusionParams::default(),
        }
    }
}

/// `[wheels.servo]`: the weights of the discrete LQI design.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ServoParams {
    /// Weight on the integral of the speed error.
    pub q_integral: f64,
    /// Weight on the voltage.
    pub r_voltage: f64,
}

impl Default for ServoParams {
    /// q/r = 100: 80 ms rise, no overshoot (docs/algorithms.md#discrete-lqi);
    /// plenty for a 2 s acceleration ramp with the feedforward doing most
    /// of the work.
    fn default() -> Self {
        Self {
            q_integral: 100.0,
            r_voltage: 1.0,
        }
    }
}

/// `[wheels.field]`: the protective field ahead of the footprint (its
/// length is the stopping distance at `vehicle.stop_decel_mps2`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FieldParams {
    /// Added ahead of the stopping distance, m.
    pub margin_m: f64,
    /// Added on each side of the footprint, m.
    pub side_margin_m: f64,
    /// Returns needed inside the field before it triggers (one noisy
    /// return must not stop the vehicle).
    pub min_points: u32,
}

impl Default for FieldParams {
    fn default() -> Self {
        Self {
            margin_m: 0.3,
            side_margin_m: 0.1,
            min_points: 2,
        }
    }
}

/// `[wheels.fusion]`: the pose EKF's noise (odometry, NAV-200) and its
/// outlier handling.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FusionParams {
    /// Odometry position noise: 1-sigma after 1 m travelled, m.
    pub odo_sigma_m_per_m: f64,
    /// Odometry heading noise: 1-sigma after turning 1 deg, deg (a ratio:
    /// the same per radian).
    pub odo_sigma_deg_per_deg: f64,
    /// Heading noise from travel (wheel radius errors): 1-sigma after 1 m,
    /// deg (0.573: 0.01 rad).
    pub odo_sigma_deg_per_m: f64,
    /// NAV position noise, 1-sigma m.
    pub nav_position_sigma_m: f64,
    /// NAV heading noise, 1-sigma deg.
    pub nav_heading_sigma_deg: f64,
    /// Mahalanobis gate (chi-square, 3 dof; 16.27 = 99.9 %).
    pub gate: f64,
    /// This many outliers in a row that agree with each other mean the
    /// filter is lost: start over from the fixes.
    pub relocalise_after: u32,
    /// How close consecutive outlier fixes must be to agree, m.
    pub relocalise_agree_m: f64,
    /// Position 1-sigma of a start pose set before the first fix
    /// (`--start`, the scenario's, the newest fix at restart), m.
    pub start_sigma_m: f64,
}

impl Default for FusionParams {
    fn default() -> Self {
        Self {
            odo_sigma_m_per_m: 0.02,
            odo_sigma_deg_per_deg: 0.02,
            odo_sigma_deg_per_m: 0.01f64.to_degrees(),
            nav_position_sigma_m: 0.01,
            nav_heading_sigma_deg: 0.1,
            gate: 16.27,
            relocalise_after: 5,
            relocalise_agree_m: 0.5,
            start_sigma_m: 0.05,
        }
    }
}

impl WheelsParams {
    /// A checked range per key, the nested sections' included.
    pub(super) fn ranges(&self) -> Vec<Check> {
        let (s, fd, fu) = (&self.servo, &self.field, &self.fusion);
        vec![
            (
                "wheels.feedback_timeout_ms",
                self.feedback_timeout_ms as f64,
                1.0,
                1000.0,
            ),
            (
                "wheels.scan_timeout_ms",
                self.scan_timeout_ms as f64,
                1.0,
                10_000.0,
            ),
            (
                "wheels.heading_gain_per_s",
                self.heading_gain_per_s,
                0.001,
                100.0,
            ),
            ("wheels.turn_ramp_s", self.turn_ramp_s, 0.001, 10.0),
            (
                "wheels.emergency_decel_mps2",
                self.emergency_decel_mps2,
                0.01,
                20.0,
            ),
            // The same bounds as `agv run wheels --max-command-validity`.
            (
                "wheels.max_command_validity_ms",
                self.max_command_validity_ms as f64,
                10.0,
                2000.0,
            ),
            ("wheels.servo.q_integral", s.q_integral, 1e-6, 1e9),
            ("wheels.servo.r_voltage", s.r_voltage, 1e-6, 1e9),
            ("wheels.field.margin_m", fd.margin_m, 0.0, 10.0),
            ("wheels.field.side_margin_m", fd.side_margin_m, 0.0, 10.0),
            (
                "wheels.field.min_points",
                f64::from(fd.min_points),
                1.0,
                1081.0,
            ),
            (
                "wheels.fusion.odo_sigma_m_per_m",
                fu.odo_sigma_m_per_m,
                0.0,
                1.0,
            ),
            (
                "wheels.fusion.odo_sigma_deg_per_deg",
                fu.odo_sigma_deg_per_deg,
                0.0,
                1.0,
            ),
            (
                "wheels.fusion.odo_sigma_deg_per_m",
                fu.odo_sigma_deg_per_m,
                0.0,
                90.0,
            ),
            (
                "wheels.fusion.nav_position_sigma_m",
                fu.nav_position_sigma_m,
                0.0001,
                10.0,
            ),
            (
                "wheels.fusion.nav_heading_sigma_deg",
                fu.nav_heading_sigma_deg,
                0.001,
                180.0,
            ),
            ("wheels.fusion.gate", fu.gate, 0.1, 1000.0),
            (
                "wheels.fusion.relocalise_after",
                f64::from(fu.relocalise_after),
                1.0,
                1000.0,
            ),
            (
                "wheels.fusion.relocalise_agree_m",
                fu.relocalise_agree_m,
                0.0,
                100.0,
            ),
            (
                "wheels.fusion.start_sigma_m",
                fu.start_sigma_m,
                0.0001,
                100.0,
            ),
        ]
    }
}
