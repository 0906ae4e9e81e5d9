//! Wheel speeds from the motor driver's encoders (the plant in sim).
use super::header::Header;
use super::sample::sample;
use iceoryx2::prelude::ZeroCopySend;
use serde::{Deserialize, Serialize};

/// Measured wheel angular speeds (after the gear).
#[derive(Debug, Default, Clone, Copy, PartialEq, ZeroCopySend, Serialize, Deserialize)]
#[repr(C)]
#[type_name("agv::MotorFeedback.v1")]
pub struct MotorFeedback {
    /// Sequence number and the measurement time.
    pub header: Header,
    /// Sequence number of the motor command last applied.
    pub command_seq: u64,
    /// Left wheel angular speed, rad/s.
    pub left_radps: f32,
    /// Right wheel angular speed, rad/s.
    pub right_radps: f32,
    /// Driver fault bits (0 = none).
    pub fault: u32,
    /// Explicit padding.
    pub _reserved: u32,
}
sample!(MotorFeedback, "agv::MotorFeedback.v1", size = 40, align = 8);
