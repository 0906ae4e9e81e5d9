//! agv-shared: what every agv process agrees on.
//!
//! * [`msg`]: the fixed-size `#[repr(C)]` samples exchanged through iceoryx2
//!   shared memory, one type per file, each with a versioned type name;
//! * [`topics`]: topic names, capacities and per-topic QoS, declared once;
//! * [`domain`]: the `--domain NAME` isolation (iceoryx2 prefix and root
//!   path) and the removal of a domain's shared memory;
//! * [`transport`]: publishers, subscribers, the wait loop, freshness and
//!   dead-node cleanup built on iceoryx2 with the project's defaults;
//! * [`clock`]: the run's clock (monotonic wall clock or simulated clock);
//! * [`params`]: the thesis vehicle and motor as typed, validated defaults;
//! * [`geometry`]: the planar pose, angle wrap and distance the services share.
//!
//! Nothing here owns an algorithm; services do.
#![warn(missing_docs)]

pub mod clock;
pub mod domain;
pub mod geometry;
pub mod heartbeat;
pub mod msg;
pub mod noise;
pub mod params;
pub mod prelude;
mod serde_array;
pub mod topics;
pub mod transport;
