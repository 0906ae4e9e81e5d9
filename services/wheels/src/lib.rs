//! agv-wheels: the wheel loop's algorithms, pure (no clock, no I/O; time is
//! an argument).
#![warn(missing_docs)]

pub mod controller;
pub mod drive;
pub mod field;
pub mod fusion;
pub mod kinematics;
pub mod latch;
pub mod lqr;
pub mod model;
pub mod node;
pub mod plant;
pub mod profile;
pub mod servo;
