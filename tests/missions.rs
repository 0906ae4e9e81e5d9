//! Whole missions as processes: `agv launch` against `agv sim`, and the
//! fault suite. Their own test binary: cargo runs test binaries one after
//! another, so nothing else competes for the 2 cores while eight
//! lock-stepped processes drive a scenario (and inside it, missions run one
//! at a time).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

/// `launch/sim.toml` with this mission's own port and pty.
#[path = "util/private_launch.rs"]
mod private_launch;
/// Test domains, child processes and their output (not all of it used here).
#[allow(unused_imports)]
mod util;

/// Services killed during a mission: detected, restarted, the vehicle safe.
mod faults;
/// Orders from a master control over a real mosquitto (VDA 5050).
mod fleet;
/// `agv launch` drives a scenario to its goal like `agv sim` does.
mod mission;
/// A recording of a launched mission, read back and replayed.
mod recording;
/// The world and the plant restarted mid-run: verdict and state survive.
mod restarts;
/// Stops that must hold during a mission: SIGINT to the launcher, the
/// operator's latched emergency stop.
mod stops;
/// The launched system's sample streams against the reference simulation's.
mod streams;
