//! The vehicle's processes `agv run <service>` starts, one file each:
//! ports and one loop around the service's node. The simulation's own
//! processes are in [`crate::sim`].
pub mod drive;
pub mod fleet;
pub mod lms151;
pub mod nav200;
pub mod planner;
pub mod tracker;
pub mod wheels;
