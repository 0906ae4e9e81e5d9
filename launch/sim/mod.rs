//! The simulation-only processes: what stands in for the factory and the
//! hardware when there is no vehicle. The world (the factory, the device
//! emulators, the judge), the plant (motors and vehicle, the owner of
//! simulated time), the clock and the planner pacing, the stand-alone
//! device emulators and a synthetic scan pattern. A vehicle's launch file
//! starts none of these.
pub mod checkpoint;
pub mod lms151_emulator;
pub mod nav200_emulator;
pub mod pace;
pub mod plant;
pub mod pty_link;
pub mod scan_pattern;
pub mod sim_clock;
pub mod world;
