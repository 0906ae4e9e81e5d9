//! agv-sim: the simulated world. Scenario files (format v1 of
//! SCENARIOS.md) and the obstacles' motion; the raycasting world, the run
//! judge and `agv sim` build on these.
#![warn(missing_docs)]

pub mod judge;
pub mod raycast;
pub mod scenario;
pub mod scenario_check;
pub mod sensors;
pub mod tracking;
pub mod tuning;

pub use scenario::{Motion, Obstacle, Scenario, ScenarioError, Shape};
