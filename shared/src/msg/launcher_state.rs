//! What the launcher supervises: every service's pid, phase and restarts,
//! for `agv status` (the heartbeats say who is alive; only the launcher
//! knows who should be and how often it came back).
use super::header::Header;
use super::sample::{sample, wire_enum};
use crate::serde_array::{self, fixed_str};
use iceoryx2::prelude::ZeroCopySend;
use serde::{Deserialize, Serialize};

/// Services one launcher sample describes.
pub const SUPERVISED_CAPACITY: usize = 32;
/// Bytes of a service name.
pub const SUPERVISED_NAME_CAPACITY: usize = 32;

wire_enum! {
    /// Where a supervised service is.
    SupervisedPhase {
        /// Waiting for its dependencies or a back-off.
        Waiting = 0 => "waiting",
        /// Started, no heartbeat yet.
        Starting = 1 => "starting",
        /// Running and beating.
        Up = 2 => "up",
        /// Stopped for good (its policy said so).
        Done = 3 => "done",
    }
}

/// One supervised service.
#[derive(Debug, Default, Clone, Copy, PartialEq, ZeroCopySend, Serialize, Deserialize)]
#[repr(C)]
#[type_name("agv::Supervised.v1")]
pub struct Supervised {
    /// Its name in the launch file, NUL-padded.
    #[serde(with = "fixed_str")]
    pub name: [u8; SUPERVISED_NAME_CAPACITY],
    /// Current pid (0 when not running).
    pub pid: u32,
    /// Restarts so far.
    pub restarts: u32,
    /// [`SupervisedPhase`] as `u8`.
    pub phase: u8,
    /// 1 when critical.
    pub critical: u8,
    /// Explicit padding.
    pub _reserved: [u8; 6],
    /// When the launcher last saw it exit or declared it hung
    /// (CLOCK_MONOTONIC ns; 0: never).
    pub last_exit_ns: u64,
}

/// The launcher's view, about 10 Hz.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend, Serialize, Deserialize)]
#[repr(C)]
#[type_name("agv::LauncherState.v1")]
pub struct LauncherState {
    /// Sequence number and stamp.
    pub header: Header,
    /// Entries in use.
    pub count: u32,
    /// 1 once a critical service exceeded its limit (shutting down).
    pub escalated: u8,
    /// Explicit padding.
    pub _reserved: [u8; 3],
    /// The services, in start order.
    #[serde(with = "serde_array")]
    pub services: [Supervised; SUPERVISED_CAPACITY],
}
sample!(
    LauncherState,
    "agv::LauncherState.v1",
    size = 1816,
    align = 8
);

impl Default for LauncherState {
    fn default() -> Self {
        Self {
            header: Header::default(),
            count: 0,
            escalated: 0,
            _reserved: [0; 3],
            services: [Supervised::default(); SUPERVISED_CAPACITY],
        }
    }
}

impl Supervised {
    /// An entry for `name` (cut at a character boundary to fit).
    pub fn named(name: &str) -> Self {
        let mut out = [0u8; SUPERVISED_NAME_CAPACITY];
        let mut len = name.len().min(SUPERVISED_NAME_CAPACITY);
        while !name.is_char_boundary(len) {
            len -= 1;
        }
        out[..len].copy_from_slice(&name.as_bytes()[..len]);
        Self {
            name: out,
            ..Self::default()
        }
    }

    /// The name as text.
    pub fn name(&self) -> String {
        let len = self
            .name
            .iter()
            .position(|&b| b == 0)
            .unwrap_or(SUPERVISED_NAME_CAPACITY);
        String::from_utf8_lossy(&self.name[..len]).into_owned()
    }
}

impl LauncherState {
    /// The entries in use, with a corrupt count clamped.
    pub fn services(&self) -> &[Supervised] {
        &self.services[..(self.count as usize).min(SUPERVISED_CAPACITY)]
    }
}
