//! Liveness of a service, for the launcher and `agv status`.
use super::header::Header;
use super::sample::{sample, wire_enum};
use crate::serde_array::fixed_str;
use iceoryx2::prelude::ZeroCopySend;
use serde::{Deserialize, Serialize};

/// Bytes of a service name in a heartbeat (NUL-padded).
pub const HEARTBEAT_NAME_CAPACITY: usize = 32;

wire_enum! {
    /// What a service says about itself.
    ServiceState {
        /// Setting up; not yet producing.
        Starting = 0 => "starting",
        /// Producing its outputs.
        Running = 1 => "running",
        /// Running, but an input is missing or stale.
        Degraded = 2 => "degraded",
        /// Shutting down.
        Stopping = 3 => "stopping",
    }
}

/// Every service publishes one at 10 Hz on the one heartbeat topic; the name
/// inside tells them apart, so one subscriber sees the whole system.
#[derive(Debug, Default, Clone, Copy, PartialEq, ZeroCopySend, Serialize, Deserialize)]
#[repr(C)]
#[type_name("agv::Heartbeat.v1")]
pub struct Heartbeat {
    /// Sequence number and stamp (run's clock).
    pub header: Header,
    /// Monotonic wall time of sending, ns: liveness is judged on wall time
    /// even when the run's clock is simulated and paused.
    pub wall_ns: u64,
    /// The service's name, NUL-padded UTF-8.
    #[serde(with = "fixed_str")]
    pub service: [u8; HEARTBEAT_NAME_CAPACITY],
    /// Main-loop iterations so far.
    pub cycles: u64,
    /// Errors counted so far (bad input, lost connections, ...).
    pub errors: u64,
    /// Operating-system process id.
    pub pid: u32,
    /// [`ServiceState`] as `u8`.
    pub state: u8,
    /// Explicit padding.
    pub _reserved: [u8; 3],
}
sample!(Heartbeat, "agv::Heartbeat.v1", size = 80, align = 8);

impl Heartbeat {
    /// A heartbeat for `service`, truncated to the capacity at a char boundary.
    pub fn new(service: &str, pid: u32) -> Self {
        let mut name = [0u8; HEARTBEAT_NAME_CAPACITY];
        let mut len = service.len().min(HEARTBEAT_NAME_CAPACITY);
        while !service.is_char_boundary(len) {
            len -= 1;
        }
        name[..len].copy_from_slice(&service.as_bytes()[..len]);
        Self {
            service: name,
            pid,
            ..Self::default()
        }
    }

    /// The service name (lossy for corrupt bytes).
    pub fn service_name(&self) -> String {
        let len = self
            .service
            .iter()
            .position(|&b| b == 0)
            .unwrap_or(HEARTBEAT_NAME_CAPACITY);
        String::from_utf8_lossy(&self.service[..len]).into_owned()
    }
}
