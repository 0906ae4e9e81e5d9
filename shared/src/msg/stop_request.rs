//! A request to latch (or release) a stop in the wheel loop: the operator's
//! emergency stop (`agv stop`, `agv release`) and the launcher's shutdown.
//! It travels on its own topic, not on `drive/command`, so that it always
//! has a publisher slot free and no drive command can overwrite it.
use super::header::Header;
use super::sample::{sample, wire_enum};
use iceoryx2::prelude::ZeroCopySend;
use serde::{Deserialize, Serialize};

wire_enum! {
    /// Latch or release. Zero is `Latch`, so a zeroed sample stops.
    StopAction {
        /// Stop and stay stopped until released.
        Latch = 0 => "latch",
        /// Release the requester's latch (a shutdown latch is never released).
        Release = 1 => "release",
    }
}

wire_enum! {
    /// Who asks. Zero is `Operator`.
    StopSource {
        /// A person: `agv stop` / `agv release`. Emergency deceleration.
        Operator = 0 => "operator",
        /// The launcher deciding to stop the system (SIGINT, SIGTERM, an
        /// escalation, the mission's end): held until the wheel loop exits.
        Shutdown = 1 => "shutdown",
    }
}

/// One latch or release request.
#[derive(Debug, Default, Clone, Copy, PartialEq, ZeroCopySend, Serialize, Deserialize)]
#[repr(C)]
#[type_name("agv::StopRequest.v1")]
pub struct StopRequest {
    /// Sequence number and when it was asked.
    pub header: Header,
    /// When the requester decided, CLOCK_MONOTONIC ns (the same for all of
    /// its samples): a release counts only if it was decided after the
    /// newest latch, so an old `agv release` still publishing cannot undo a
    /// newer `agv stop`.
    pub issued_ns: u64,
    /// Process id of the requester, for logs and `agv status`.
    pub requester_pid: u32,
    /// [`StopAction`] as `u8`.
    pub action: u8,
    /// [`StopSource`] as `u8`.
    pub source: u8,
    /// Explicit padding.
    pub _reserved: [u8; 2],
}
sample!(StopRequest, "agv::StopRequest.v1", size = 32, align = 8);

impl StopRequest {
    /// The action; an unknown byte reads as `Latch` (fail safe).
    pub fn action(&self) -> StopAction {
        StopAction::try_from(self.action).unwrap_or(StopAction::Latch)
    }

    /// The source; an unknown byte reads as `Shutdown`, which nothing can
    /// release (fail safe).
    pub fn source(&self) -> StopSource {
        StopSource::try_from(self.source).unwrap_or(StopSource::Shutdown)
    }
}
