//! The world's sensor models for the device emulators: the LMS-151's
//! ranges by ray casting from the scanner's mounting pose, with the
//! scenario's range noise.
use crate::raycast::Geometry;
use crate::scenario::Scenario;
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
