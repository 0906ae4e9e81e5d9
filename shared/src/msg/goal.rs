//! Where the vehicle should go.
use super::header::Header;
use super::sample::sample;
use iceoryx2::prelude::ZeroCopySend;
use serde::{Deserialize, Serialize};

/// A goal in the world frame (`agv goal X Y`).
#[derive(Debug, Default, Clone, Copy, PartialEq, ZeroCopySend, Serialize, Deserialize)]
#[repr(C)]
#[type_name("agv::Goal.v1")]
pub struct Goal {
    /// Sequence number and when the goal was set.
    pub header: Header,
    /// World x, m.
    pub x_m: f64,
    /// World y, m.
    pub y_m: f64,
    /// Reached within this distance, m.
    pub tolerance_m: f32,
    /// Final heading, rad, when `has_heading` is 1.
    pub heading_rad: f32,
    /// 1 when the final heading matters.
    pub has_heading: u8,
    /// Explicit padding.
    pub _reserved: [u8; 7],
}
sample!(Goal, "agv::Goal.v1", size = 48, align = 8);
