//! What travels: the pose sample (64 B) and a full scan (1081 beams,
//! 7632 B). Every send writes the payload anew (the ping number into every
//! beam of a scan) and every receipt checks it, so no transport can win by
//! moving an untouched buffer.
use agv_shared::msg::{BeamStatus, NavPose, SCAN_CAPACITY, Sample, ScanFrame};
use iceoryx2::prelude::ZeroCopySend;
use serde::Serialize;
use serde::de::DeserializeOwned;

/// A sample the benchmarks send.
pub trait Payload:
    Sample
    + ZeroCopySend
    + Serialize
    + DeserializeOwned
    + Copy
    + Default
    + Send
    + core::fmt::Debug
    + 'static
{
    /// Short name for benchmark ids.
    const NAME: &'static str;
    /// Writes ping number `n` into the payload.
    fn write(&mut self, n: u64);
    /// Whether the payload carries ping number `n` intact.
    fn carries(&self, n: u64) -> bool;
}

impl Payload for NavPose {
    const NAME: &'static str = "pose_64B";
    fn write(&mut self, n: u64) {
        self.x_m = n as f64;
        self.y_m = -(n as f64);
        self.heading_rad = (n % 628) as f64 * 0.01;
        self.reflectors_used = (n % 200) as u8;
    }
    fn carries(&self, n: u64) -> bool {
        self.x_m == n as f64 && self.y_m == -(n as f64) && self.reflectors_used == (n % 200) as u8
    }
}

impl Payload for ScanFrame {
    const NAME: &'static str = "scan_7632B";
    fn write(&mut self, n: u64) {
        self.count = SCAN_CAPACITY as u32;
        let base = (n % 10_000) as f32;
        for (i, r) in self.ranges_m.iter_mut().enumerate() {
            *r = base + i as f32 * 1e-3;
        }
        for (i, s) in self.intensities.iter_mut().enumerate() {
            *s = (n as usize + i) as u16;
        }
        self.beam_status.fill(BeamStatus::Valid.into());
        self.device_scan_counter = n as u32;
    }
    fn carries(&self, n: u64) -> bool {
        let base = (n % 10_000) as f32;
        self.device_scan_counter == n as u32
            && self.ranges_m[0] == base
            && self.ranges_m[SCAN_CAPACITY - 1] == base + (SCAN_CAPACITY - 1) as f32 * 1e-3
            && self.intensities[SCAN_CAPACITY - 1] == (n as usize + SCAN_CAPACITY - 1) as u16
    }
}
