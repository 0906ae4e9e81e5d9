//! The run's clock. No service reads `Instant::now()` for its logic: it asks
//! a [`Clock`], which is the monotonic wall clock on the vehicle and the
//! simulated clock (published on the `clock` topic by the simulator) in sim.
//! Every sample stamp is in this clock.
//!
//! Files: `stamp` (stamps and the clocks that need no transport), `sim`
//! (the simulated clocks, which subscribe and publish, and [`RunClock`]),
//! `freshness` (a sample's age against its deadline). The transport imports
//! `clock::stamp` directly rather than this module, so that no import cycle
//! runs through the simulated clocks (`shared/tests/no_import_cycles.rs`).
mod freshness;
mod sim;
pub(crate) mod stamp;

pub use freshness::{Freshness, freshness};
pub use sim::{RunClock, SimClock, SimClockSource};
pub use stamp::{Clock, ManualClock, MonotonicClock, Stamp};
