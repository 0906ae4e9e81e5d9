//! One laser scan (LMS-151: 270 deg at 0.25 deg = 1081 beams at most).
use super::sample::{sample, wire_enum};
use crate::serde_array;
use iceoryx2::prelude::ZeroCopySend;
use serde::{Deserialize, Serialize};

/// Beams in a scan sample: 270 deg at 0.25 deg plus the end point.
pub const SCAN_CAPACITY: usize = 1081;

wire_enum! {
    /// What a beam's range means. Invalid beams are marked, never dropped, so
    /// index `i` is always at `start_angle_rad + i * angle_step_rad`.
    BeamStatus {
        /// A return; `ranges_m[i]` is the distance.
        Valid = 0 => "valid",
        /// No echo within the device's range (device value 0).
        NoEcho = 1 => "no_echo",
        /// Dazzled or otherwise reported as an error by the device.
        Invalid = 2 => "invalid",
        /// A return beyond the configured maximum range.
        BeyondRange = 3 => "beyond_range",
    }
}

/// A scan in the vehicle frame: angle 0 is straight ahead, counter-clockwise
/// positive, origin at the scanner mount (`mount_x_m`, `mount_y_m` from the
/// axle midpoint).
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend, Serialize, Deserialize)]
#[repr(C)]
#[type_name("agv::ScanFrame.v1")]
pub struct ScanFrame {
    /// Sequence number and stamp of the first beam.
    pub header: Header,
    /// Device serial number.
    pub device_serial: u32,
    /// Device status word (0 = ok; see the LMS-151 manual).
    pub device_status: u32,
    /// The device's own scan counter.
    pub device_scan_counter: u32,
    /// The device's time of the first beam, us since power-up.
    pub device_time_us: u32,
    /// Scan frequency, Hz.
    pub scan_frequency_hz: f32,
    /// Angle of beam 0 in the vehicle frame, rad.
    pub start_angle_rad: f32,
    /// Angle between beams, rad.
    pub angle_step_rad: f32,
    /// Time between beams, s.
    pub time_increment_s: f32,
    /// Maximum range for planning, m.
    pub range_max_m: f32,
    /// Scanner x offset from the axle midpoint, m.
    pub mount_x_m: f32,
    /// Scanner y offset from the axle midpoint, m.
    pub mount_y_m: f32,
    /// Beams used, at most [`SCAN_CAPACITY`].
    pub count: u32,
    /// Range per beam, m; 0 where `beam_status` is not valid.
    #[serde(with = "serde_array")]
    pub ranges_m: [f32; SCAN_CAPACITY],
    /// Remission per beam, device digits.
    #[serde(with = "serde_array")]
    pub intensities: [u16; SCAN_CAPACITY],
    /// [`BeamStatus`] per beam, as `u8`.
    #[serde(with = "serde_array")]
    pub beam_status: [u8; SCAN_CAPACITY],
}
use super::header::Header;
sample!(ScanFrame, "agv::ScanFrame.v1", size = 7632, align = 8);

impl Default for ScanFrame {
    fn default() -> Self {
        Self {
            header: Header::default(),
            device_serial: 0,
            device_status: 0,
            device_scan_counter: 0,
            device_time_us: 0,
            scan_frequency_hz: 0.0,
            start_angle_rad: 0.0,
            angle_step_rad: 0.0,
            time_increment_s: 0.0,
            range_max_m: 0.0,
            mount_x_m: 0.0,
            mount_y_m: 0.0,
            count: 0,
            ranges_m: [0.0; SCAN_CAPACITY],
            intensities: [0; SCAN_CAPACITY],
            beam_status: [BeamStatus::Invalid as u8; SCAN_CAPACITY],
        }
    }
}

impl BeamStatus {
    /// What an LMS-151 distance reading means (the driver's conversion, and
    /// the simulation's, which skips the protocol): raw 0 is no echo, 1-15
    /// are device codes (1 dazzled, the rest reserved), a non-finite range
    /// is invalid, one beyond `range_max_m` is outside the planning range.
    pub fn of_reading(raw: u16, range_m: f32, range_max_m: f32) -> Self {
        match raw {
            0 => BeamStatus::NoEcho,
            1..=15 => BeamStatus::Invalid,
            _ if !range_m.is_finite() => BeamStatus::Invalid,
            _ if range_m > range_max_m => BeamStatus::BeyondRange,
            _ => BeamStatus::Valid,
        }
    }
}

impl ScanFrame {
    /// Beams in use, clamped to the capacity so a corrupt count cannot index
    /// out of bounds.
    pub fn len(&self) -> usize {
        (self.count as usize).min(SCAN_CAPACITY)
    }

    /// True when the scan holds no beams.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Angle of beam `i` in the vehicle frame, rad.
    pub fn angle_rad(&self, i: usize) -> f32 {
        self.start_angle_rad + i as f32 * self.angle_step_rad
    }

    /// Range of beam `i` when it is a valid return.
    pub fn valid_range_m(&self, i: usize) -> Option<f32> {
        (i < self.len() && self.beam_status[i] == BeamStatus::Valid as u8)
            .then_some(self.ranges_m[i])
            .filter(|r| r.is_finite())
    }
}
