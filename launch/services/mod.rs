//! The processes `agv run <service>` starts, one file each.
pub mod checkpoint;
pub mod drive;
pub mod lms151;
pub mod lms151_emulator;
pub mod nav200;
pub mod nav200_emulator;
pub mod pace;
pub mod planner;
pub mod plant;
pub mod pty_link;
pub mod scan_pattern;
pub mod sim_clock;
pub mod tracker;
pub mod wheels;
pub mod world;
