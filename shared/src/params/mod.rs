//! The thesis vehicle (Table 5.1) and motor (Table 5.2) as typed defaults,
//! overridable from a TOML file. Parsing is two stages: serde reads the file
//! strictly (unknown keys are errors, so a misspelt key is never silently
//! ignored), then [`Params::validate`] checks each value, so every error names
//! the file, the key and the reason.
//!
//! The services' sections ([`lms151`], [`tracker`], [`planner`], [`wheels`],
//! [`nav200`]) are what a vehicle's integrator tunes per service. Each
//! service turns its section into its own configuration
//! (`TrackerConfig::from_params`, ...) and its `Default` is that of the
//! default section: the defaults here are the only ones, so a process,
//! `agv sim` and `agv replay` given the same file configure a service the
//! same.
mod check;
mod lms151;
mod nav200;
mod planner;
mod tracker;
mod wheels;

pub use lms151::Lms151Params;
pub use nav200::Nav200Params;
pub use planner::{BugParams, PlannerParams, PolicyParams};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
pub use tracker::{KalmanParams, SegmentParams, TrackerParams};
pub use wheels::{FieldParams, FusionParams, ServoParams, WheelsParams};

/// A parameter file that cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{file}: {key}: {reason}")]
pub struct ParamsError {
    /// The file (or `<defaults>`).
    pub file: PathBuf,
    /// The key, dotted (`vehicle.wheel_radius_m`); `<file>` when the file as
    /// a whole is unreadable.
    pub key: String,
    /// What is wrong.
    pub reason: String,
}

/// Geometry and limits of the vehicle (thesis Table 5.1, Fig. 5.1).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct VehicleParams {
    /// Driving wheel radius r, m.
    pub wheel_radius_m: f64,
    /// Castor wheel radius, m.
    pub castor_radius_m: f64,
    /// Distance from each driving wheel to the centre l, m (track = 2 l).
    pub half_track_m: f64,
    /// Distance from the axle to the castors p, m.
    pub castor_offset_m: f64,
    /// Footprint length, centred on the axle midpoint, m.
    pub footprint_length_m: f64,
    /// Footprint width, m.
    pub footprint_width_m: f64,
    /// Top speed, m/s.
    pub max_speed_mps: f64,
    /// Acceleration limit, m/s^2 (thesis: 0 to 0.25 m/s in 2 s).
    pub max_accel_mps2: f64,
    /// Deceleration of a controlled stop, m/s^2.
    pub stop_decel_mps2: f64,
    /// Turn-rate limit, rad/s.
    pub max_turn_rate_radps: f64,
}

impl Default for VehicleParams {
    fn default() -> Self {
        Self {
            wheel_radius_m: 0.075,
            castor_radius_m: 0.04,
            half_track_m: 0.30,
            castor_offset_m: 0.40,
            footprint_length_m: 1.0,
            footprint_width_m: 0.6,
            max_speed_mps: 0.5,
            max_accel_mps2: 0.125,
            stop_decel_mps2: 0.5,
            max_turn_rate_radps: 0.6,
        }
    }
}

/// The BLDC motor and gear (thesis Table 5.2).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MotorParams {
    /// Rated (supply) voltage; the controller saturates here, V.
    pub rated_voltage_v: f64,
    /// Rated output, W.
    pub rated_power_w: f64,
    /// Rated current, A.
    pub rated_current_a: f64,
    /// Rated speed, rpm.
    pub rated_speed_rpm: f64,
    /// Voltage (back-emf) constant k_e, V per 1000 rpm.
    pub voltage_constant_v_per_krpm: f64,
    /// Torque constant k_t, N m/A.
    pub torque_constant_nm_per_a: f64,
    /// Rotor inertia J, kg m^2.
    pub rotor_inertia_kgm2: f64,
    /// Armature resistance R, ohm.
    pub armature_resistance_ohm: f64,
    /// Armature inductance L, H.
    pub armature_inductance_h: f64,
    /// Mechanical time constant tau_m, s.
    pub mechanical_time_constant_s: f64,
    /// Electrical time constant tau_e, s.
    pub electrical_time_constant_s: f64,
    /// Gear ratio N (wheel turns per motor turn).
    pub gear_ratio: f64,
}

impl Default for MotorParams {
    fn default() -> Self {
        Self {
            rated_voltage_v: 24.0,
            rated_power_w: 200.0,
            rated_current_a: 11.9,
            rated_speed_rpm: 3000.0,
            voltage_constant_v_per_krpm: 14.8,
            torque_constant_nm_per_a: 0.137,
            rotor_inertia_kgm2: 0.24e-3,
            armature_resistance_ohm: 0.9,
            armature_inductance_h: 0.9e-3,
            mechanical_time_constant_s: 0.010,
            electrical_time_constant_s: 0.0011,
            gear_ratio: 1.0 / 24.0,
        }
    }
}

impl MotorParams {
    /// a0 = 1 / (tau_m tau_e) of G(s) = b0 / (s^2 + a1 s + a0) (thesis Ch. 5.1.1).
    pub fn a0(&self) -> f64 {
        1.0 / (self.mechanical_time_constant_s * self.electrical_time_constant_s)
    }
    /// a1 = 1 / tau_e.
    pub fn a1(&self) -> f64 {
        1.0 / self.electrical_time_constant_s
    }
    /// b0 = N / (k_e tau_m tau_e), with k_e in V/rpm as the thesis computes
    /// it (14.8 V/krpm = 0.0148): 255937 for the thesis motor. The thesis'
    /// units do not reconcile; the wheel loop documents its reading.
    pub fn b0(&self) -> f64 {
        self.gear_ratio
            / ((self.voltage_constant_v_per_krpm / 1000.0)
                * self.mechanical_time_constant_s
                * self.electrical_time_constant_s)
    }
}

/// All parameters of one vehicle.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Params {
    /// Vehicle geometry and limits.
    pub vehicle: VehicleParams,
    /// Motor and gear.
    pub motor: MotorParams,
    /// The LMS-151 scanner.
    pub lms151: Lms151Params,
    /// The tracker.
    pub tracker: TrackerParams,
    /// The planner.
    pub planner: PlannerParams,
    /// The wheel loop.
    pub wheels: WheelsParams,
    /// The NAV-200 driver.
    pub nav200: Nav200Params,
}

/// The largest configuration file read (a params or scenario file is a
/// few kB): a bigger one is a mistake.
pub const MAX_CONFIG_BYTES: u64 = 16 << 20;

/// The text of a configuration file: a regular file of at most
/// [`MAX_CONFIG_BYTES`]. A FIFO would block the reader, a device
/// (`/dev/zero`) never end.
pub fn read_config_file(path: &Path) -> std::io::Result<String> {
    let meta = std::fs::metadata(path)?;
    if !meta.is_file() {
        return Err(std::io::Error::other("not a regular file"));
    }
    if meta.len() > MAX_CONFIG_BYTES {
        return Err(std::io::Error::other(format!(
            "{} bytes; a configuration file has at most {MAX_CONFIG_BYTES}",
            meta.len()
        )));
    }
    std::fs::read_to_string(path)
}

impl Params {
    /// Reads and validates `path`.
    pub fn load(path: &Path) -> Result<Self, ParamsError> {
        let text = read_config_file(path).map_err(|e| ParamsError {
            file: path.to_owned(),
            key: "<file>".into(),
            reason: e.to_string(),
        })?;
        Self::from_toml(&text, path)
    }

    /// Parses and validates `text`; `file` is only used in errors.
    pub fn from_toml(text: &str, file: &Path) -> Result<Self, ParamsError> {
        let params: Params = toml::from_str(text).map_err(|e| {
            let (key, reason) = locate_toml_error(text, &e);
            ParamsError {
                file: file.to_owned(),
                key,
                reason,
            }
        })?;
        params.validate(file)?;
        Ok(params)
    }

    /// Checks every value: finite, positive, and consistent.
    pub fn validate(&self, file: &Path) -> Result<(), ParamsError> {
        let v = &self.vehicle;
        let m = &self.motor;
        let positive: [(&str, f64); 22] = [
            ("vehicle.wheel_radius_m", v.wheel_radius_m),
            ("vehicle.castor_radius_m", v.castor_radius_m),
            ("vehicle.half_track_m", v.half_track_m),
            ("vehicle.castor_offset_m", v.castor_offset_m),
            ("vehicle.footprint_length_m", v.footprint_length_m),
            ("vehicle.footprint_width_m", v.footprint_width_m),
            ("vehicle.max_speed_mps", v.max_speed_mps),
            ("vehicle.max_accel_mps2", v.max_accel_mps2),
            ("vehicle.stop_decel_mps2", v.stop_decel_mps2),
            ("vehicle.max_turn_rate_radps", v.max_turn_rate_radps),
            ("motor.rated_voltage_v", m.rated_voltage_v),
            ("motor.rated_power_w", m.rated_power_w),
            ("motor.rated_current_a", m.rated_current_a),
            ("motor.rated_speed_rpm", m.rated_speed_rpm),
            (
                "motor.voltage_constant_v_per_krpm",
                m.voltage_constant_v_per_krpm,
            ),
            ("motor.torque_constant_nm_per_a", m.torque_constant_nm_per_a),
            ("motor.rotor_inertia_kgm2", m.rotor_inertia_kgm2),
            ("motor.armature_resistance_ohm", m.armature_resistance_ohm),
            ("motor.armature_inductance_h", m.armature_inductance_h),
            (
                "motor.mechanical_time_constant_s",
                m.mechanical_time_constant_s,
            ),
            (
                "motor.electrical_time_constant_s",
                m.electrical_time_constant_s,
            ),
            ("motor.gear_ratio", m.gear_ratio),
        ];
        let fail = |key: &str, reason: String| ParamsError {
            file: file.to_owned(),
            key: key.to_owned(),
            reason,
        };
        for (key, value) in positive {
            if !value.is_finite() || value <= 0.0 {
                return Err(fail(key, format!("must be a positive number, got {value}")));
            }
        }
        let ranges = [
            self.lms151.ranges(),
            self.tracker.ranges(),
            self.planner.ranges(),
            self.wheels.ranges(),
            self.nav200.ranges(),
        ];
        for (key, value, low, high) in ranges.into_iter().flatten() {
            if !(low..=high).contains(&value) {
                return Err(fail(key, format!("must be in {low}..={high}, got {value}")));
            }
        }
        let p = &self.planner;
        if p.heading_stop_deg <= p.heading_full_deg {
            return Err(fail(
                "planner.heading_stop_deg",
                format!(
                    "{} deg must exceed planner.heading_full_deg ({} deg)",
                    p.heading_stop_deg, p.heading_full_deg
                ),
            ));
        }
        if v.footprint_width_m / 2.0 + p.door_clearance_m >= p.inflation_m {
            // Else every gap it would take, the disc takes already: the
            // feature would be off without a word.
            return Err(fail(
                "planner.door_clearance_m",
                format!(
                    "{} m plus half the footprint's width ({} m) must be less than \
                     planner.inflation_m ({} m)",
                    p.door_clearance_m,
                    v.footprint_width_m / 2.0,
                    p.inflation_m
                ),
            ));
        }
        if ![25, 50].contains(&self.lms151.frequency_hz) {
            return Err(fail(
                "lms151.frequency_hz",
                format!(
                    "must be 25 or 50 (the device's), got {}",
                    self.lms151.frequency_hz
                ),
            ));
        }
        if v.footprint_width_m < 2.0 * v.half_track_m - 1e-9 {
            return Err(fail(
                "vehicle.footprint_width_m",
                format!(
                    "{} m is narrower than the track (2 x half_track_m = {} m)",
                    v.footprint_width_m,
                    2.0 * v.half_track_m
                ),
            ));
        }
        if m.gear_ratio > 1.0 {
            return Err(fail(
                "motor.gear_ratio",
                format!(
                    "{} is a step-up; expected wheel/motor turns <= 1",
                    m.gear_ratio
                ),
            ));
        }
        Ok(())
    }
}

/// The dotted key and the reason of a TOML error, for messages that name
/// file, key and reason: unknown keys as `table.key` (arrays of tables as
/// `table[i].key`), a bad value (wrong type, out of range) as the key it is
/// the value of, other errors as the table they are in, with the line.
pub fn locate_toml_error(text: &str, e: &toml::de::Error) -> (String, String) {
    let before = e.span().map(|s| &text[..s.start.min(text.len())]);
    let at = before.map_or(String::new(), |b| {
        format!(" (line {})", b.matches('\n').count() + 1)
    });
    let table = before.and_then(|b| {
        let name = enclosing_table(b)?;
        let header = format!("[[{name}]]");
        let count = b.matches(header.as_str()).count();
        Some(if count > 0 {
            format!("{name}[{}]", count - 1)
        } else {
            name.to_owned()
        })
    });
    let named = unknown_key(e.message()).or_else(|| before.and_then(value_key));
    let key = match (named, &table) {
        (Some(k), Some(t)) => format!("{t}.{k}"),
        (Some(k), None) => k,
        (None, Some(t)) => t.clone(),
        (None, None) => "<file>".to_owned(),
    };
    (key, format!("{}{at}", e.message().trim()))
}

/// The `[table]` a position in the file is in.
fn enclosing_table(before: &str) -> Option<&str> {
    // Only whole lines: the error's own line may be the header itself.
    let (whole_lines, _) = before.rsplit_once('\n')?;
    whole_lines
        .lines()
        .rev()
        .map(str::trim)
        .find(|l| l.starts_with('['))
        .map(|l| l.trim_matches(|c| c == '[' || c == ']').trim())
}

/// The key whose value the error is at: `key = ` (a bare key) on the
/// error's line before it, the value possibly inside an array.
fn value_key(before: &str) -> Option<String> {
    let line = before.rsplit('\n').next()?;
    let (key, between) = line.split_once('=')?;
    let key = key.trim();
    let bare = !key.is_empty()
        && key
            .bytes()
            .all(|b| b.is_ascii_alphanumeric() || b == b'_' || b == b'-');
    (bare && !between.contains(['=', '{'])).then(|| key.to_owned())
}

/// toml reports unknown keys as "unknown field `name`, expected ...".
fn unknown_key(message: &str) -> Option<String> {
    let rest = message.split("unknown field `").nth(1)?;
    Some(rest.split('`').next()?.to_owned())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Params, ParamsError> {
        Params::from_toml(text, Path::new("test.toml"))
    }

    #[test]
    fn defaults_are_the_thesis_vehicle_and_motor() {
        let p = Params::default();
        assert_eq!(p.vehicle.wheel_radius_m, 0.075);
        assert_eq!(p.vehicle.half_track_m, 0.30);
        assert_eq!(p.vehicle.castor_offset_m, 0.40);
        assert_eq!(
            (p.vehicle.footprint_length_m, p.vehicle.footprint_width_m),
            (1.0, 0.6)
        );
        assert!(p.validate(Path::new("<defaults>")).is_ok());
        // Ch. 5.1.1: a0 = 90909, a1 = 909, b0 = 255937 (rounded in the thesis).
        assert!((p.motor.a0() - 90909.09).abs() < 0.01);
        assert!((p.motor.a1() - 909.09).abs() < 0.01);
        assert!((p.motor.b0() - 255_937.0).abs() < 1.0, "{}", p.motor.b0());
    }

    #[test]
    fn empty_file_gives_defaults_and_overrides_apply() {
        assert_eq!(parse(""), Ok(Params::default()));
        let p = parse("[vehicle]\nwheel_radius_m = 0.1\n").expect("valid");
        assert_eq!(p.vehicle.wheel_radius_m, 0.1);
        assert_eq!(p.motor, MotorParams::default());
    }

    #[test]
    fn misspelt_key_is_rejected_by_name() {
        let e = parse("[vehicle]\nwheel_radis_m = 0.1\n").expect_err("typo");
        assert_eq!(e.key, "vehicle.wheel_radis_m");
        assert!(e.reason.contains("line 2"), "{e}");
        assert!(
            e.to_string()
                .starts_with("test.toml: vehicle.wheel_radis_m: unknown field"),
            "{e}"
        );
        let e = parse("[vehicel]\n").expect_err("typo in table");
        assert_eq!(e.key, "vehicel");
    }

    #[test]
    fn service_sections_are_checked_by_key() {
        let p = parse("[planner]\ncruise_mps = 0.3\n[lms151]\nmount_x_m = 0.5\n").expect("valid");
        assert_eq!((p.planner.cruise_mps, p.lms151.mount_x_m), (0.3, 0.5));
        let e = parse("[planner]\ncommand_valid_s = 1e300\n").expect_err("too long");
        assert_eq!(e.key, "planner.command_valid_s");
        let e = parse("[tracker]\ngate = nan\n").expect_err("nan");
        assert_eq!(e.key, "tracker.gate");
        let e = parse("[lms151]\nfrequency_hz = 30\n").expect_err("not the device's");
        assert_eq!(e.key, "lms151.frequency_hz");
        let e = parse("[tracker]\nconfirm_hits = 4\nconfirm_window = 3\n").expect_err("window");
        assert_eq!(e.key, "tracker.confirm_window");
    }

    #[test]
    fn nested_sections_are_checked_by_dotted_key() {
        let p =
            parse("[planner.bug]\nh_patience = 7\n[wheels.fusion]\ngate = 20.0\n").expect("valid");
        assert_eq!((p.planner.bug.h_patience, p.wheels.fusion.gate), (7, 20.0));
        assert_eq!(p.planner.policy, PolicyParams::default());
        let e = parse("[planner.bug]\nh_patience = 0\n").expect_err("count");
        assert_eq!(e.key, "planner.bug.h_patience");
        let e = parse("[tracker.segment]\nlambda_deg = nan\n").expect_err("nan");
        assert_eq!(e.key, "tracker.segment.lambda_deg");
        let e = parse("[tracker.kalman]\nmeasurement_sigma_m = -0.1\n").expect_err("negative");
        assert_eq!(e.key, "tracker.kalman.measurement_sigma_m");
        let e = parse("[wheels.servo]\nq_integral = 0.0\n").expect_err("zero weight");
        assert_eq!(e.key, "wheels.servo.q_integral");
        let e = parse("[nav200]\nsliding_mean = 0\n").expect_err("no mean");
        assert_eq!(e.key, "nav200.sliding_mean");
        let e = parse("[nav200]\nbackoff_min_ms = 500\nbackoff_max_ms = 100\n")
            .expect_err("max below min");
        assert_eq!(e.key, "nav200.backoff_max_ms");
        let e = parse("[planner.policy]\nstep_s = 20.0\n").expect_err("step past horizon");
        assert_eq!(e.key, "planner.policy.step_s");
        let e = parse("[planner.bug]\nlost_m = 1.0\n").expect_err("lost inside the wall distance");
        assert_eq!(e.key, "planner.bug.lost_m");
        let e = parse("[planner.policy]\noffsets_deg = [10, 20, 30, 25, 60, 80, 110, 135]\n")
            .expect_err("not smallest first");
        assert_eq!(e.key, "planner.policy.offsets_deg[3]");
        let e = parse("[planner]\nheading_full_deg = 75.0\n").expect_err("no turn band");
        assert_eq!(e.key, "planner.heading_stop_deg");
        let e = parse("[planner]\ndoor_clearance_m = 0.5\n").expect_err("no door is narrower");
        assert_eq!(e.key, "planner.door_clearance_m");
        assert!(e.to_string().contains("0.5"), "{e}");
        let e = parse("[tracker]\nconfirm_window = 32\n").expect_err("u32 history");
        assert_eq!(e.key, "tracker.confirm_window");
        let e = parse("[wheels.fusion]\ngate_m = 1.0\n").expect_err("typo");
        assert_eq!(e.key, "wheels.fusion.gate_m");
    }

    #[test]
    fn every_section_written_out_reads_back_the_same() {
        // `agv launch` hands the services the run's parameters this way.
        let text = toml::to_string(&Params::default()).expect("serialise");
        assert_eq!(parse(&text), Ok(Params::default()));
        assert!(text.contains("[planner.policy]"), "{text}");
    }

    #[test]
    fn bad_values_name_the_key_and_reason() {
        let e = parse("[motor]\ngear_ratio = -1.0\n").expect_err("negative");
        assert_eq!(e.key, "motor.gear_ratio");
        assert!(e.reason.contains("positive"), "{e}");
        let e = parse("[vehicle]\nfootprint_width_m = 0.5\n").expect_err("narrow");
        assert_eq!(e.key, "vehicle.footprint_width_m");
        let e = parse("[vehicle]\nwheel_radius_m = \"big\"\n").expect_err("type");
        assert!(e.reason.contains("line 2"), "{e}");
        let e = parse("[vehicle]\nwheel_radius_m = nan\n").expect_err("nan");
        assert_eq!(e.key, "vehicle.wheel_radius_m");
    }
}
