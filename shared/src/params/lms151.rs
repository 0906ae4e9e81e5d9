//! `[lms151]`: the LMS-151 and where it is mounted.
use super::check::Check;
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

impl Lms151Params {
    /// A checked range per key (the frequency is checked on its own: it is
    /// one of two values).
    pub(super) fn ranges(&self) -> Vec<Check> {
        vec![
            ("lms151.mount_x_m", self.mount_x_m, -10.0, 10.0),
            ("lms151.mount_y_m", self.mount_y_m, -10.0, 10.0),
            ("lms151.mount_yaw_deg", self.mount_yaw_deg, -180.0, 180.0),
            ("lms151.range_max_m", self.range_max_m, 0.1, 80.0),
        ]
    }
}
