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
//! * [`velocity`]: the moving-obstacle policy (pass ahead, slow down, wait,
//!   steer around) over a short horizon with the acceleration limit;
//! * [`planner`]: goal, arrival, stale inputs and the mission state.
#![warn(missing_docs)]

pub mod collision;
pub mod free_space;
pub mod perception;
pub mod planner;
pub mod tangent_bug;
pub mod velocity;

pub use planner::{Decision, Inputs, Planner, PlannerConfig};

/// A planar pose in the world frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Pose {
    /// x, m.
    pub x: f64,
    /// y, m.
    pub y: f64,
    /// Heading from +x, counter-clockwise, rad.
    pub heading: f64,
}

/// Wraps an angle to (-pi, pi].
pub fn wrap(a: f64) -> f64 {
    let w = (a + core::f64::consts::PI).rem_euclid(core::f64::consts::TAU);
    w - core::f64::consts::PI
}

pub(crate) fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}
