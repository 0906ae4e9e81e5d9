//! agv-planner: the thesis' obstacle avoidance (Ch. 4.3-4.4), generalised
//! to several moving obstacles, pure and with time injected
//! ([`planner::Planner::step`]). One file per concept:
//! * [`perception`]: the scan as world points with the moving tracks masked
//!   out, and the tracks the velocity policy reasons about;
//! * [`free_space`]: how far the inflated vehicle can drive in every
//!   direction (the tangent bug's range function, in C-space);
//! * [`tangent_bug`]: motion-to-goal and boundary following for static
//!   geometry;
//! * [`collision`]: the thesis' collision prediction (Eqs. 4.13-4.17);
//! * [`following`]: the time headway behind an obstacle going the same way
//!   in a passage;
//! * [`velocity`]: the moving-obstacle policy (pass ahead, slow down, wait,
//!   steer around) over a short horizon with the acceleration limit;
//! * [`yielding`]: standing aside, parallel to the passage, for someone
//!   coming head-on where the two cannot pass;
//! * [`planner`]: goal, arrival, stale inputs and the mission state;
//! * [`route`]: following a route of nodes (a VDA 5050 order's base):
//!   the next node, passing and stopping, holds, the base's end;
//! * [`node`]: the planner as the process, the simulation and replay run it
//!   (latest inputs, pairing tracks with their scan and pose, the command).
#![warn(missing_docs)]

pub mod collision;
pub mod following;
pub mod free_space;
pub mod node;
pub mod passage;
pub mod perception;
pub mod planner;
pub mod route;
pub mod tangent_bug;
pub mod velocity;
pub mod yielding;

pub use planner::{Decision, Inputs, Planner, PlannerConfig};

/// A planar pose in the world frame (the shared one).
pub use agv_shared::geometry::Pose;
/// Wraps an angle to [-pi, pi) (the shared one).
pub use agv_shared::geometry::wrap_angle as wrap;
