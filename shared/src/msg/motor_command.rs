//! Voltages from the wheel loop to the motor driver (the plant in sim).
use super::header::Header;
use super::sample::sample;
use iceoryx2::prelude::ZeroCopySend;
use serde::{Deserialize, Serialize};

/// Per-wheel motor voltage. The driver drops to 0 V when these stop coming.
#[derive(Debug, Default, Clone, Copy, PartialEq, ZeroCopySend, Serialize, Deserialize)]
#[repr(C)]
#[type_name("agv::MotorCommand.v2")]
pub struct MotorCommand {
    /// Sequence number and the control cycle's time.
    pub header: Header,
    /// After this the driver applies 0 V, ns.
    pub valid_until_ns: u64,
    /// The drive command these voltages follow (its header stamp; 0: none
    /// yet), so its latency through the wheel loop can be measured.
    pub command_stamp_ns: u64,
    /// Left motor voltage, V.
    pub left_v: f32,
    /// Right motor voltage, V.
    pub right_v: f32,
    /// 0 = motors disabled (0 V whatever the voltages say).
    pub enabled: u8,
    /// Explicit padding.
    pub _reserved: [u8; 7],
}
sample!(MotorCommand, "agv::MotorCommand.v2", size = 48, align = 8);
