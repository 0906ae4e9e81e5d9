//! agv-tracker: obstacles from laser scans (thesis Ch. 4.1-4.2, generalised
//! to many moving obstacles). Pure: scans, poses and time in, tracks out.
//!
//! * [`segment`]: scan to world points (Eq. 4.2) and clusters with their
//!   features (centroid, extent, edge points, nearest point);
//! * [`kalman`]: the constant-velocity filter (Eq. 4.6 process noise, and
//!   the position measurement matrix H = [1 0 0 0; 0 0 1 0]);
//! * [`assign`]: optimal assignment (Hungarian) for gated global nearest
//!   neighbour;
//! * [`tracker`]: the lifecycle, classification and the output sample;
//! * [`node`]: the tracker as the process, the simulation and replay run it
//!   (pose history, pairing, stamps).
#![warn(missing_docs)]

pub mod assign;
pub mod kalman;
pub mod node;
pub mod segment;
pub mod tracker;
