//! A NAV-200 position fix.
use super::header::Header;
use super::sample::{sample, wire_enum};
use iceoryx2::prelude::ZeroCopySend;
use serde::{Deserialize, Serialize};

wire_enum! {
    /// Whether the device had a position.
    NavStatus {
        /// A valid fix.
        Valid = 0 => "valid",
        /// The device reported no position (too few reflectors).
        NoPosition = 1 => "no_position",
        /// The device did not answer in time; pose fields are not meaningful.
        Timeout = 2 => "timeout",
    }
}

/// Pose of the NAV-200 reference point in the world frame.
#[derive(Debug, Default, Clone, Copy, PartialEq, ZeroCopySend, Serialize, Deserialize)]
#[repr(C)]
#[type_name("agv::NavPose.v1")]
pub struct NavPose {
    /// Sequence number and the stamp of the measurement.
    pub header: Header,
    /// World x, m.
    pub x_m: f64,
    /// World y, m.
    pub y_m: f64,
    /// Heading from +x, counter-clockwise, rad in (-pi, pi].
    pub heading_rad: f64,
    /// Speed reported with the fix (position-with-speed mode), m/s.
    pub vx_mps: f32,
    /// Speed reported with the fix, m/s.
    pub vy_mps: f32,
    /// Turn rate reported with the fix, rad/s.
    pub omega_radps: f32,
    /// Device quality value (0..=100 when valid).
    pub quality: u8,
    /// Reflectors used for the fix.
    pub reflectors_used: u8,
    /// [`NavStatus`] as `u8`.
    pub status: u8,
    /// 1 when the speed fields are filled.
    pub has_speed: u8,
    /// Device timeouts and invalid telegrams seen by the driver so far.
    pub driver_errors: u32,
}
sample!(NavPose, "agv::NavPose.v1", size = 64, align = 8);
