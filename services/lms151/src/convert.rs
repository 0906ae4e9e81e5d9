//! From the device's LMDscandata to agv's scan sample: LMS angles (90 deg
//! straight ahead) to the vehicle frame (0 ahead), millimetres to metres,
//! special values marked per beam rather than dropped.
use crate::scandata::ScanData;
use agv_shared::msg::{BeamStatus, SCAN_CAPACITY, ScanFrame};

/// Where the scanner sits on the vehicle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mount {
    /// x from the axle midpoint, m.
    pub x_m: f32,
    /// y from the axle midpoint, m.
    pub y_m: f32,
    /// Rotation of the scanner's forward axis from the vehicle's, rad.
    pub yaw_rad: f32,
}

impl Mount {
    /// The mount a parameter file's `[lms151]` section gives.
    pub fn from_params(p: &agv_shared::params::Lms151Params) -> Self {
        Self {
            x_m: p.mount_x_m as f32,
            y_m: p.mount_y_m as f32,
            yaw_rad: (p.mount_yaw_deg as f32).to_radians(),
        }
    }
}

/// Fills `out` from `scan` (header left to the publisher). Returns false
/// when the telegram has no DIST1 channel.
pub fn to_scan_frame(
    scan: &ScanData,
    mount: &Mount,
    range_max_m: f32,
    out: &mut ScanFrame,
) -> bool {
    let Some(dist) = scan.channel("DIST1") else {
        return false;
    };
    let count = dist.values.len().min(SCAN_CAPACITY);
    let step_deg = f32::from(dist.angle_step) / 10_000.0;
    let start_deg = dist.start_angle as f32 / 10_000.0;
    out.device_serial = scan.serial;
    out.device_status = u32::from(scan.status[0]) << 8 | u32::from(scan.status[1]);
    out.device_scan_counter = u32::from(scan.scan_counter);
    out.device_time_us = scan.time_since_start_us;
    out.scan_frequency_hz = scan.scan_frequency as f32 / 100.0;
    out.start_angle_rad = (start_deg - 90.0).to_radians() + mount.yaw_rad;
    out.angle_step_rad = step_deg.to_radians();
    out.time_increment_s = if scan.measurement_frequency > 0 {
        1.0 / (scan.measurement_frequency as f32 * 100.0)
    } else {
        0.0
    };
    out.range_max_m = range_max_m;
    out.mount_x_m = mount.x_m;
    out.mount_y_m = mount.y_m;
    out.count = count as u32;
    let rssi = scan.channel("RSSI1");
    for i in 0..SCAN_CAPACITY {
        if i >= count {
            out.ranges_m[i] = 0.0;
            out.intensities[i] = 0;
            out.beam_status[i] = BeamStatus::Invalid.into();
            continue;
        }
        let raw = dist.values[i];
        let range = (f32::from(raw) * dist.scale + dist.offset) * 0.001;
        let status = BeamStatus::of_reading(raw, range, range_max_m);
        out.beam_status[i] = status.into();
        out.ranges_m[i] = if status == BeamStatus::Valid {
            range
        } else {
            0.0
        };
        out.intensities[i] = rssi.and_then(|r| r.values.get(i)).copied().unwrap_or(0);
    }
    true
}

/// Microseconds from the first point to transmission (u32 clock, wraps).
pub fn scan_age_us(scan: &ScanData) -> u32 {
    scan.time_of_transmission_us
        .wrapping_sub(scan.time_since_start_us)
}
