//! agv-wheels: the wheel loop's algorithms, pure (no clock, no I/O; time is
//! an argument).
#![warn(missing_docs)]

pub mod lqr;
pub mod model;
pub mod servo;
