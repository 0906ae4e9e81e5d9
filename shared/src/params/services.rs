//! The services' sections of a parameter file: what a vehicle's integrator
//! tunes per service. Each service turns its section into its own
//! configuration (`TrackerConfig::from_params`, ...); the defaults here are
//! the only ones, so a process, `agv sim` and `agv replay` given the same
//! file configure a service the same.
use serde::{Deserialize, Serialize};

/// The LMS-151 and where it is mounted.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Lms151Params {
    /// Mount: x from the axle midpoint, m.
    pub mount_x_m: f64,
    /// Mount: y from the axle midpoint, m.
    pub mount_y_m: f64,
    /// Mount: the scanner's forward axis from the vehicle's, deg.
    pub mount_yaw_deg: f64,
    /// Echoes beyond this are "out of range", m (the thesis' 20 m planning
    /// range; the device itself sees 50 m).
    pub range_max_m: f64,
    /// Scan frequency, Hz (the device's 25 or 50).
    pub frequency_hz: u32,
}

impl Default for Lms151Params {
    fn default() -> Self {
        Self {
            mount_x_m: 0.45,
            mount_y_m: 0.0,
            mount_yaw_deg: 0.0,
            range_max_m: 20.0,
            frequency_hz: 25,
        }
    }
}

/// The tracker.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TrackerParams {
    /// A scan is placed with the fused pose nearest its stamp, at most this
    /// far from it, ms; without one it gives no tracks.
    pub pose_tolerance_ms: u64,
    /// Association gate, chi-square with 2 degrees of freedom (99 %: 9.21).
    pub gate: f64,
    /// Confirmed after this many hits ...
    pub confirm_hits: u32,
    /// ... in this many scans.
    pub confirm_window: u32,
    /// Deleted after this long without a hit, s.
    pub delete_after_s: f64,
    /// Clusters wider than this are static geometry, m.
    pub max_object_extent_m: f64,
    /// Moving when faster than this (and 3 sigma of the estimate), m/s.
    pub moving_speed_mps: f64,
}

impl Default for TrackerParams {
    fn default() -> Self {
        Self {
            pose_tolerance_ms: 100,
            gate: 9.21,
            confirm_hits: 3,
            confirm_window: 5,
            delete_after_s: 3.0,
            max_object_extent_m: 1.2,
            moving_speed_mps: 0.2,
        }
    }
}

/// The planner.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlannerParams {
    /// Speed when nothing is in the way (at most the vehicle's top speed), m/s.
    pub cruise_mps: f64,
    /// Top speed the velocity policy may speed up to, m/s (at most the
    /// vehicle's).
    pub max_speed_mps: f64,
    /// The disc the vehicle is inflated to against static geometry, m.
    pub inflation_m: f64,
    /// Planning range, m.
    pub range_m: f64,
    /// Goal tolerance when the goal gives none, m.
    pub goal_tolerance_m: f64,
    /// A drive command is valid this long, s.
    pub command_valid_s: f64,
    /// A scan older than this is stale: the vehicle holds, s.
    pub scan_timeout_s: f64,
    /// A fused pose older than this is stale, s.
    pub pose_timeout_s: f64,
    /// A track list older than this is stale, s.
    pub tracks_timeout_s: f64,
    /// A fused pose whose last NAV-200 fix is older than this is dead
    /// reckoning, s ...
    pub nav_timeout_s: f64,
    /// ... and the vehicle drives no faster than this then, m/s.
    pub dead_reckoning_mps: f64,
}

impl Default for PlannerParams {
    fn default() -> Self {
        Self {
            cruise_mps: 0.25,
            max_speed_mps: 0.5,
            inflation_m: 0.8,
            range_m: 20.0,
            goal_tolerance_m: 0.25,
            command_valid_s: 0.3,
            scan_timeout_s: 0.3,
            pose_timeout_s: 0.3,
            tracks_timeout_s: 0.5,
            nav_timeout_s: 1.0,
            dead_reckoning_mps: 0.1,
        }
    }
}

/// A checked range per key, for [`super::Params::validate`].
pub(super) fn ranges(
    lms: &Lms151Params,
    tracker: &TrackerParams,
    planner: &PlannerParams,
) -> [(&'static str, f64, f64, f64); 22] {
    [
        ("lms151.mount_x_m", lms.mount_x_m, -10.0, 10.0),
        ("lms151.mount_y_m", lms.mount_y_m, -10.0, 10.0),
        ("lms151.mount_yaw_deg", lms.mount_yaw_deg, -180.0, 180.0),
        ("lms151.range_max_m", lms.range_max_m, 0.1, 80.0),
        (
            "tracker.pose_tolerance_ms",
            tracker.pose_tolerance_ms as f64,
            1.0,
            1000.0,
        ),
        ("tracker.gate", tracker.gate, 0.1, 1000.0),
        (
            "tracker.confirm_hits",
            f64::from(tracker.confirm_hits),
            1.0,
            32.0,
        ),
        (
            "tracker.confirm_window",
            f64::from(tracker.confirm_window),
            f64::from(tracker.confirm_hits.max(1)),
            32.0,
        ),
        ("tracker.delete_after_s", tracker.delete_after_s, 0.01, 60.0),
        (
            "tracker.max_object_extent_m",
            tracker.max_object_extent_m,
            0.01,
            100.0,
        ),
        (
            "tracker.moving_speed_mps",
            tracker.moving_speed_mps,
            0.0,
            10.0,
        ),
        ("planner.cruise_mps", planner.cruise_mps, 0.001, 10.0),
        ("planner.max_speed_mps", planner.max_speed_mps, 0.001, 10.0),
        ("planner.inflation_m", planner.inflation_m, 0.01, 10.0),
        ("planner.range_m", planner.range_m, 0.1, 80.0),
        (
            "planner.goal_tolerance_m",
            planner.goal_tolerance_m,
            0.01,
            100.0,
        ),
        (
            "planner.command_valid_s",
            planner.command_valid_s,
            0.001,
            0.5,
        ),
        (
            "planner.scan_timeout_s",
            planner.scan_timeout_s,
            0.001,
            10.0,
        ),
        (
            "planner.pose_timeout_s",
            planner.pose_timeout_s,
            0.001,
            10.0,
        ),
        (
            "planner.tracks_timeout_s",
            planner.tracks_timeout_s,
            0.001,
            10.0,
        ),
        ("planner.nav_timeout_s", planner.nav_timeout_s, 0.001, 60.0),
        (
            "planner.dead_reckoning_mps",
            planner.dead_reckoning_mps,
            0.0,
            10.0,
        ),
    ]
}
