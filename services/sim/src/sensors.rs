//! The world's sensor models for the device emulators: the LMS-151's
//! ranges by ray casting from the scanner's mounting pose, with the
//! scenario's range noise.
use crate::raycast::Geometry;
use crate::scenario::Scenario;
use agv_shared::msg::{BeamStatus, ScanFrame};
use agv_shared::noise::Noise;

/// The LMS-151's own maximum range (the scenario's `lms_max_range_m` is the
/// planning range, applied by the driver and the planner).
pub const DEVICE_RANGE_M: f64 = 50.0;

/// Where the scanner is on the vehicle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScannerMount {
    /// x from the axle midpoint, m.
    pub x_m: f64,
    /// y from the axle midpoint, m.
    pub y_m: f64,
}

/// The ranges (mm, 0 = no echo) for beams at `first_lms_deg + i *
/// step_deg` in the LMS frame (90 deg ahead), seen from `pose` (x, y,
/// heading) at time `t_s`.
#[allow(clippy::too_many_arguments)]
pub fn scan_ranges_mm(
    scenario: &Scenario,
    mount: ScannerMount,
    pose: (f64, f64, f64),
    t_s: f64,
    first_lms_deg: f64,
    step_deg: f64,
    noise: &mut Noise,
    out: &mut [u16],
) {
    let walls = scenario.walls.then_some(scenario.bounds);
    let geometry = Geometry::at(&scenario.obstacles, walls, t_s);
    let (x, y, heading) = pose;
    let (s, c) = heading.sin_cos();
    let origin = [
        x + c * mount.x_m - s * mount.y_m,
        y + s * mount.x_m + c * mount.y_m,
    ];
    for (i, slot) in out.iter_mut().enumerate() {
        let lms = (first_lms_deg + i as f64 * step_deg).to_radians();
        let angle = heading + lms - core::f64::consts::FRAC_PI_2;
        *slot = match geometry.cast(origin, angle) {
            Some(r) if r <= DEVICE_RANGE_M => {
                let noisy = r + noise.gaussian(scenario.sensors.lms_range_noise_m);
                // Below 16 the device reports codes, not distances.
                (noisy * 1000.0).round().clamp(16.0, 65_535.0) as u16
            }
            _ => 0,
        };
    }
}

/// Typical reflector distance, m, for turning the scenario's position noise
/// into bearing noise.
const TYPICAL_REFLECTOR_RANGE_M: f64 = 15.0;

/// The NAV-200's bearing noise for a scenario, rad. The scenario gives the
/// noise of the device's *output*; the device measures bearings. At the
/// ~15 m typical of a reflector layout, a bearing error of sigma / 15 m
/// moves the fix by about sigma.
pub fn nav_bearing_sigma(scenario: &Scenario) -> f64 {
    (scenario.sensors.nav_position_noise_m / TYPICAL_REFLECTOR_RANGE_M)
        .min(scenario.sensors.nav_heading_noise_deg.to_radians())
}

/// The scan the LMS-151 driver would publish, without the protocol round
/// trip: 1081 beams over 270 deg at 0.25 deg (the driver's 25 Hz
/// configuration), ranges quantised to mm as the device sends them, echoes
/// beyond the planning range marked so, no echo as no echo.
pub fn scan_frame(
    scenario: &Scenario,
    mount: ScannerMount,
    pose: (f64, f64, f64),
    t_s: f64,
    noise: &mut Noise,
    ranges_mm: &mut [u16; SCAN_BEAMS],
    out: &mut ScanFrame,
) {
    scan_ranges_mm(scenario, mount, pose, t_s, -45.0, 0.25, noise, ranges_mm);
    let range_max = scenario.sensors.lms_max_range_m as f32;
    out.scan_frequency_hz = 25.0;
    out.start_angle_rad = (-135f32).to_radians();
    out.angle_step_rad = 0.25f32.to_radians();
    out.range_max_m = range_max;
    out.mount_x_m = mount.x_m as f32;
    out.mount_y_m = mount.y_m as f32;
    out.count = SCAN_BEAMS as u32;
    for (i, &mm) in ranges_mm.iter().enumerate() {
        let range = f32::from(mm) * 0.001;
        let status = BeamStatus::of_reading(mm, range, range_max);
        out.beam_status[i] = status.into();
        out.ranges_m[i] = if status == BeamStatus::Valid {
            range
        } else {
            0.0
        };
    }
}

/// Beams of the driver's 25 Hz configuration.
pub const SCAN_BEAMS: usize = agv_shared::msg::SCAN_CAPACITY;
