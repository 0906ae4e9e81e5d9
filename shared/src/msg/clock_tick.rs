//! The simulated clock, published by whoever owns simulated time.
use super::header::Header;
use super::sample::sample;
use iceoryx2::prelude::ZeroCopySend;
use serde::{Deserialize, Serialize};

/// `header.stamp_ns` is the simulated time now.
#[derive(Debug, Default, Clone, Copy, PartialEq, ZeroCopySend, Serialize, Deserialize)]
#[repr(C)]
#[type_name("agv::ClockTick.v1")]
pub struct ClockTick {
    /// Sequence number; the stamp is the simulated time.
    pub header: Header,
    /// Monotonic wall time when the tick was published, ns.
    pub wall_ns: u64,
    /// Simulated seconds per wall second (0 = paused).
    pub time_scale: f64,
    /// Simulated time between ticks, ns.
    pub tick_ns: u64,
}
sample!(ClockTick, "agv::ClockTick.v1", size = 40, align = 8);
