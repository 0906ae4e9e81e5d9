//! agv-planner: the thesis' obstacle avoidance (Ch. 4.3-4.4), pure. So far:
//! [`collision`], the prediction of when and where a moving obstacle meets
//! the vehicle's footprint (Eqs. 4.13-4.17, generalised). Tangent bug and
//! the moving-obstacle policy come next (issue #6).
#![warn(missing_docs)]

pub mod collision;
