//! The vehicle pose estimated from wheel odometry and NAV fixes.
use super::header::Header;
use super::sample::{sample, wire_enum};
use crate::serde_array;
use iceoryx2::prelude::ZeroCopySend;
use serde::{Deserialize, Serialize};

wire_enum! {
    /// How much the estimate can be trusted.
    PoseStatus {
        /// No fix yet: the pose is the start pose or meaningless.
        Uninitialised = 0 => "uninitialised",
        /// Odometry with recent NAV corrections.
        Tracking = 1 => "tracking",
        /// Odometry only for longer than the NAV deadline.
        DeadReckoning = 2 => "dead_reckoning",
    }
}

/// Pose of the axle midpoint in the world frame with its covariance.
#[derive(Debug, Default, Clone, Copy, PartialEq, ZeroCopySend, Serialize, Deserialize)]
#[repr(C)]
#[type_name("agv::FusedPose.v1")]
pub struct FusedPose {
    /// Sequence number and the time the estimate refers to.
    pub header: Header,
    /// World x, m.
    pub x_m: f64,
    /// World y, m.
    pub y_m: f64,
    /// Heading from +x, counter-clockwise, rad in (-pi, pi].
    pub heading_rad: f64,
    /// Forward speed, m/s.
    pub v_mps: f64,
    /// Turn rate, rad/s.
    pub omega_radps: f64,
    /// Covariance of (x, y, heading), row-major 3x3.
    #[serde(with = "serde_array")]
    pub covariance: [f64; 9],
    /// Stamp of the last NAV fix fused, ns (0 = none).
    pub last_nav_stamp_ns: u64,
    /// NAV fixes rejected (outliers, too late).
    pub nav_rejected: u32,
    /// [`PoseStatus`] as `u8`.
    pub status: u8,
    /// Explicit padding.
    pub _reserved: [u8; 3],
}
sample!(FusedPose, "agv::FusedPose.v1", size = 144, align = 8);
