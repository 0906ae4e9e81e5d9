//! What the wheel loop reports about itself, at 100 Hz.
use super::header::Header;
use super::sample::{sample, wire_enum};
use crate::serde_array;
use iceoryx2::prelude::ZeroCopySend;
use serde::{Deserialize, Serialize};

/// Buckets of the cycle-jitter histogram.
pub const JITTER_BUCKETS: usize = 12;

/// Upper bound of each jitter bucket, ns (lateness of the wake-up against the
/// absolute deadline); the last bucket is everything above the one before.
pub const JITTER_BUCKET_BOUNDS_NS: [u64; JITTER_BUCKETS] = [
    5_000,
    10_000,
    20_000,
    30_000,
    50_000,
    75_000,
    100_000,
    200_000,
    500_000,
    1_000_000,
    5_000_000,
    u64::MAX,
];

wire_enum! {
    /// Why the wheel loop is not driving.
    StopReason {
        /// Driving: no stop.
        None = 0 => "none",
        /// No drive command received yet.
        NoCommand = 1 => "no_command",
        /// The drive command's valid-until passed.
        StaleCommand = 2 => "stale_command",
        /// The planner asked for a stop.
        Commanded = 3 => "commanded",
        /// The planner asked for an emergency stop.
        Emergency = 4 => "emergency",
        /// A return inside the protective field.
        ProtectiveField = 5 => "protective_field",
        /// The raw scan is too old to trust the protective field.
        StaleScan = 6 => "stale_scan",
        /// Motor feedback missing or invalid.
        MotorFeedback = 7 => "motor_feedback",
        /// The loop is shutting down, or the launcher latched its stop.
        Shutdown = 8 => "shutdown",
        /// An operator's emergency stop is latched (`agv release` ends it).
        OperatorStop = 9 => "operator_stop",
        /// The drive command is not finite (e.g. a heading too large for
        /// f32): ignored, the vehicle stops.
        InvalidCommand = 10 => "invalid_command",
        /// Reversing was asked for, and no protective field covers the
        /// space behind the vehicle.
        NoRearField = 11 => "no_rear_field",
        /// The servo produced a voltage that is not finite: 0 V, servo reset.
        OutputFault = 12 => "output_fault",
    }
}

/// [`WheelState::latches`] bit: an operator's emergency stop is latched.
pub const LATCH_OPERATOR: u8 = 1;
/// [`WheelState::latches`] bit: the launcher's shutdown stop is latched.
pub const LATCH_SHUTDOWN: u8 = 2;

/// Wheel speeds, voltages and loop timing.
#[derive(Debug, Default, Clone, Copy, PartialEq, ZeroCopySend, Serialize, Deserialize)]
#[repr(C)]
#[type_name("agv::WheelState.v1")]
pub struct WheelState {
    /// Sequence number and the cycle's time.
    pub header: Header,
    /// Control cycles run.
    pub cycles: u64,
    /// Cycles that started a full period or more late.
    pub overruns: u64,
    /// Jitter histogram since start, counts per [`JITTER_BUCKET_BOUNDS_NS`].
    #[serde(with = "serde_array")]
    pub jitter_histogram: [u64; JITTER_BUCKETS],
    /// Largest wake-up lateness seen, ns.
    pub jitter_max_ns: u64,
    /// Longest time a cycle took from wake-up to its last publish, ns (a
    /// long one means the cycle blocked, not that the wake-up was late).
    pub cycle_time_max_ns: u64,
    /// Heap allocations made inside control cycles since start (the loop's
    /// own code makes none; what remains is iceoryx2's, see docs/wheel-loop.md).
    pub cycle_allocations: u64,
    /// Measured wheel speeds (left, right), rad/s.
    #[serde(with = "serde_array")]
    pub wheel_radps: [f32; 2],
    /// Wheel speed references (left, right), rad/s.
    #[serde(with = "serde_array")]
    pub wheel_ref_radps: [f32; 2],
    /// Applied voltages (left, right), V.
    #[serde(with = "serde_array")]
    pub voltage_v: [f32; 2],
    /// Forward speed, m/s.
    pub v_mps: f32,
    /// Turn rate, rad/s.
    pub omega_radps: f32,
    /// [`StopReason`] as `u8`.
    pub stop_reason: u8,
    /// 1 while the motors are enabled.
    pub motors_enabled: u8,
    /// Latched stops: bit 0 an operator's emergency stop, bit 1 the
    /// launcher's shutdown ([`LATCH_OPERATOR`], [`LATCH_SHUTDOWN`]).
    pub latches: u8,
    /// 1 when the loop runs without the real-time set-up it asked for
    /// (SCHED_FIFO, mlockall, CPU pinning): `--allow-degraded-rt`.
    pub rt_degraded: u8,
    /// Explicit padding.
    pub _reserved: [u8; 4],
}
sample!(WheelState, "agv::WheelState.v1", size = 192, align = 8);

impl WheelState {
    /// The stop reason; an unknown byte is reported as such by the caller.
    pub fn stop_reason(&self) -> Result<StopReason, super::sample::InvalidEnum> {
        StopReason::try_from(self.stop_reason)
    }
}
