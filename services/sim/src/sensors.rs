//! The world's sensor models for the device emulators: the LMS-151's
//! ranges by ray casting from the scanner's mounting pose, with the
//! scenario's range noise.
use crate::raycast::Geometry;
use crate::scenario::Scenario;
use agv_shared::msg::{Header, MotorFeedback};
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

impl ScannerMount {
    /// The mount a parameter file's `[lms151]` section gives (the world
    /// casts along the vehicle's axis: a yawed mount turns only the
    /// driver's angles).
    pub fn from_params(p: &agv_shared::params::Lms151Params) -> Self {
        Self {
            x_m: p.mount_x_m,
            y_m: p.mount_y_m,
        }
    }
}

/// The motor driver's encoder speeds: each wheel's true speed with the
/// scenario's relative noise (seeded from the scenario's seed + 2, as in
/// every simulation of it), drawn left then right.
#[derive(Debug, Clone)]
pub struct Encoders {
    noise: Noise,
    relative: f64,
}

impl Encoders {
    /// The encoders of `scenario`.
    pub fn of(scenario: &Scenario) -> Self {
        Self {
            noise: Noise::new(scenario.seed.wrapping_add(2)),
            relative: scenario.sensors.encoder_noise,
        }
    }

    /// Exact speeds.
    pub fn exact() -> Self {
        Self {
            noise: Noise::new(0),
            relative: 0.0,
        }
    }

    /// The `motor/feedback` sample at `now_ns` for true wheel speeds
    /// (left, right, rad/s), answering the motor command `command_seq`.
    pub fn feedback(
        &mut self,
        wheels_radps: (f64, f64),
        command_seq: u64,
        now_ns: u64,
    ) -> MotorFeedback {
        let (mut left, mut right) = wheels_radps;
        if self.relative != 0.0 {
            left *= 1.0 + self.noise.gaussian(self.relative);
            right *= 1.0 + self.noise.gaussian(self.relative);
        }
        MotorFeedback {
            header: Header {
                seq: 0,
                stamp_ns: now_ns,
            },
            command_seq,
            left_radps: left as f32,
            right_radps: right as f32,
            ..MotorFeedback::default()
        }
    }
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
