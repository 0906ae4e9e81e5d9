//! End-to-end tests: real `agv` processes exchanging samples through real
//! iceoryx2 shared memory, each test in its own domain.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

/// Test domains, child processes and their output.
mod util;

/// Bad values through every command, scenario key and launch-file key:
/// exit 1 naming the input, no panic, nothing started or left behind.
mod adversarial;
/// The fleet service's MQTT link: TLS to a real mosquitto, bad input.
mod fleet_link;
/// Scan samples between processes: every field intact, publisher crash and
/// takeover, no leftovers.
mod ipc;
/// The launcher: restarts, hang detection, escalation.
mod launcher;
/// `agv view`: Foxglove's WebSocket protocol, live.
#[cfg(feature = "live")]
mod live;
/// The LMS-151 driver against its emulator over real TCP.
mod lms151;
/// The NAV-200 driver against its emulator over a pseudo-terminal.
mod nav200;
/// `agv plot` on real run reports and profiles.
mod plot;
/// Fail-safe behaviour of real processes under bad input (issue #14).
mod safety;
/// The reference simulation (`agv sim`) on the thesis scenarios and ours.
mod sim;
/// `agv topics`, `agv echo`, `agv hz`, `agv clean` against a live publisher.
mod tools;
/// The tracker at the end of the whole sensor chain, scored by the world.
mod tracker;
/// The wheel loop as a process with the plant: safe stops.
mod wheels;
/// Plant, world and both sensor drivers: what the drivers see is the world.
mod world;
