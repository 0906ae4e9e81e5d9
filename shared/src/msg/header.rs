//! The first field of every sample.
use iceoryx2::prelude::ZeroCopySend;
use serde::{Deserialize, Serialize};

/// Sequence number and stamp. `seq` counts up by one per sample from one
/// publisher incarnation, so a gap means lost samples and a step back means
/// the publisher restarted. `stamp_ns` is in the run's clock (see
/// [`crate::clock`]): monotonic wall time on the vehicle, simulated time in sim.
#[derive(Debug, Default, Clone, Copy, PartialEq, Eq, ZeroCopySend, Serialize, Deserialize)]
#[repr(C)]
#[type_name("agv::Header.v1")]
pub struct Header {
    /// Sequence number, from 0 per publisher incarnation.
    pub seq: u64,
    /// When the content was valid, ns in the run's clock.
    pub stamp_ns: u64,
}
