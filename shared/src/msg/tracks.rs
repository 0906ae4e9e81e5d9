//! Tracked obstacles, from the tracker.
use super::header::Header;
use super::sample::{sample, wire_enum};
use crate::serde_array;
use iceoryx2::prelude::ZeroCopySend;
use serde::{Deserialize, Serialize};

/// Tracks in one sample. More are dropped, farthest first, and counted.
pub const TRACK_CAPACITY: usize = 64;

wire_enum! {
    /// Lifecycle of a track.
    TrackState {
        /// Seen, not yet confirmed (M of N).
        Tentative = 0 => "tentative",
        /// Confirmed and seen in the last scan.
        Confirmed = 1 => "confirmed",
        /// Confirmed, not seen lately, predicted forward.
        Coasting = 2 => "coasting",
    }
}

wire_enum! {
    /// What the planner should treat the track as.
    TrackClass {
        /// Not enough evidence yet.
        Unknown = 0 => "unknown",
        /// Static geometry (walls, boxes).
        Static = 1 => "static",
        /// A moving obstacle (people, vehicles).
        Moving = 2 => "moving",
    }
}

/// One tracked obstacle in the world frame.
#[derive(Debug, Default, Clone, Copy, PartialEq, ZeroCopySend, Serialize, Deserialize)]
#[repr(C)]
#[type_name("agv::Track.v1")]
pub struct Track {
    /// Stable id for the track's life.
    pub id: u32,
    /// [`TrackState`] as `u8`.
    pub state: u8,
    /// [`TrackClass`] as `u8`.
    pub class: u8,
    /// Explicit padding.
    pub _reserved: [u8; 2],
    /// Position, m.
    #[serde(with = "serde_array")]
    pub position_m: [f32; 2],
    /// Velocity, m/s.
    #[serde(with = "serde_array")]
    pub velocity_mps: [f32; 2],
    /// Extent along and across `extent_heading_rad`, m.
    #[serde(with = "serde_array")]
    pub extent_m: [f32; 2],
    /// Orientation of the extent, rad.
    pub extent_heading_rad: f32,
    /// Covariance of (x, vx, y, vy), row-major 4x4.
    #[serde(with = "serde_array")]
    pub covariance: [f32; 16],
    /// Cluster point nearest the vehicle, m.
    #[serde(with = "serde_array")]
    pub nearest_m: [f32; 2],
    /// The cluster's two edge points (first and last beam), m.
    #[serde(with = "serde_array")]
    pub edges_m: [f32; 4],
    /// Seconds since the track was created.
    pub age_s: f32,
}

/// The tracker's output for one scan.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend, Serialize, Deserialize)]
#[repr(C)]
#[type_name("agv::TrackList.v2")]
pub struct TrackList {
    /// Sequence number; the stamp is the scan's.
    pub header: Header,
    /// Sequence number of the scan this list was computed from.
    pub scan_seq: u64,
    /// Stamp of the fused pose the scan was placed in the world with, ns.
    pub pose_stamp_ns: u64,
    /// Tracks in use, at most [`TRACK_CAPACITY`].
    pub count: u32,
    /// Tracks left out of this sample for lack of capacity.
    pub overflow_dropped: u32,
    /// The tracks; entries past `count` are meaningless.
    #[serde(with = "serde_array")]
    pub tracks: [Track; TRACK_CAPACITY],
}
sample!(TrackList, "agv::TrackList.v2", size = 8232, align = 8);

impl Default for TrackList {
    fn default() -> Self {
        Self {
            header: Header::default(),
            scan_seq: 0,
            pose_stamp_ns: 0,
            count: 0,
            overflow_dropped: 0,
            tracks: [Track::default(); TRACK_CAPACITY],
        }
    }
}

impl TrackList {
    /// The tracks in use, with a corrupt count clamped.
    pub fn tracks(&self) -> &[Track] {
        &self.tracks[..(self.count as usize).min(TRACK_CAPACITY)]
    }
}
