//! iceoryx2 publish-subscribe plus events with the project's defaults.
//!
//! Each topic is a publish-subscribe service and an event service of the same
//! name: a publisher writes the sample into shared memory and (if the topic's
//! QoS says so) notifies, so a subscriber can sleep in a [`wait_loop`]
//! instead of polling. QoS comes from [`crate::topics`] only. Safe overflow
//! is always on: a full subscriber queue loses its oldest sample, a publisher
//! never blocks on a slow or dead subscriber.
//!
//! Files: `error` ([`TransportError`]), `service` (the builder chain of a
//! topic's two iceoryx2 services, [`presence`]), `publisher`, `subscriber`
//! (with the sequence accounting) and `wait` ([`wait_loop`]). Freshness
//! lives with the clock and dead-node cleanup with the domain; both are
//! re-exported here. The files are `pub(crate)` so that the clock and the
//! domain, which the transport builds on, import an item's own file rather
//! than this module: `shared/tests/no_import_cycles.rs` refuses cycles.
pub(crate) mod error;
pub(crate) mod publisher;
pub(crate) mod service;
pub(crate) mod subscriber;
#[cfg(test)]
mod tests;
pub(crate) mod wait;

pub use crate::clock::{Freshness, freshness};
pub use crate::domain::{CleanupReport, cleanup_dead_nodes};
pub use error::TransportError;
pub use publisher::Publisher;
pub use service::{Presence, RECORDER_BUFFER, presence};
pub use subscriber::{ReceiveStats, Subscriber};
pub use wait::{Input, LoopExit, Wake, wait_loop};
