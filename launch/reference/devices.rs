//! The simulated devices as the reference simulation sees them: the world's
//! LMS-151 and NAV-200 emulators (the same device models `agv run world`
//! serves), their output turned into samples by the drivers' own
//! conversions (`agv_lms151::convert`, `agv_nav200::convert`), with the
//! drivers' timing: a scan every device period stamped at its first beam
//! by the device's clock,
//! a NAV-200 fix at the end of each ~8 Hz measurement cycle (the driver
//! polls again at once), stamped when it is answered.
use agv_lms151::convert::{Mount, to_scan_frame};
use agv_lms151::device_clock::DeviceClock;
use agv_lms151::emulator::{Device as LmsDevice, ScanSource};
use agv_nav200::convert::{measured_at_ns, to_nav_pose};
use agv_nav200::device::Device as NavDevice;
use agv_nav200::driver::Poll;
use agv_nav200::emulator::CYCLE as NAV_CYCLE;
use agv_nav200::message::{Reply, Request};
use agv_shared::msg::{NavPose, ScanFrame};
use agv_shared::noise::Noise;
use agv_shared::params::Params;
use agv_sim::Scenario;
use agv_sim::sensors::{ScannerMount, nav_bearing_sigma, scan_ranges_mm};
use core::time::Duration;

/// The true pose (x, y, heading) and the scenario's time, s.
pub type Truth = ((f64, f64, f64), f64);

struct Cast<'a> {
    scenario: &'a Scenario,
    mount: ScannerMount,
    truth: Truth,
    noise: &'a mut Noise,
}

impl ScanSource for Cast<'_> {
    fn fill(&mut self, _: u64, _: Duration, first_deg: f64, step_deg: f64, ranges_mm: &mut [u16]) {
        // Cast when due, never late: the truth is of the scan's own time.
        let (pose, t_s) = self.truth;
        scan_ranges_mm(
            self.scenario,
            self.mount,
            pose,
            t_s,
            first_deg,
            step_deg,
            self.noise,
            ranges_mm,
        );
    }
}

/// The LMS-151 and its driver's conversion.
pub struct Lms {
    device: LmsDevice,
    world_mount: ScannerMount,
    mount: Mount,
    range_max_m: f32,
    noise: Noise,
    period_ns: u64,
    next_ns: u64,
    frame: Box<ScanFrame>,
    clock: DeviceClock,
}

impl Lms {
    /// As `agv run world` serves it (noise from the scenario's seed) and
    /// `agv run lms151` configures it.
    pub fn new(scenario: &Scenario, params: &Params) -> Self {
        let mut device = LmsDevice::default();
        device.frequency = params.lms151.frequency_hz * 100;
        device.resolution = if params.lms151.frequency_hz == 50 {
            5000
        } else {
            2500
        };
        let period_ns = device.period().as_nanos() as u64;
        Self {
            device,
            world_mount: ScannerMount::from_params(&params.lms151),
            mount: Mount::from_params(&params.lms151),
            range_max_m: params.lms151.range_max_m as f32,
            noise: Noise::new(scenario.seed),
            period_ns,
            next_ns: 0,
            frame: Box::default(),
            clock: DeviceClock::default(),
        }
    }

    /// The scan transmitted at `now_ns`, when one is due.
    pub fn poll(&mut self, scenario: &Scenario, truth: Truth, now_ns: u64) -> Option<&ScanFrame> {
        if now_ns < self.next_ns {
            return None;
        }
        self.next_ns += self.period_ns;
        let mut source = Cast {
            scenario,
            mount: self.world_mount,
            truth,
            noise: &mut self.noise,
        };
        let data = self
            .device
            .scan_data(&mut source, true, Duration::from_nanos(now_ns));
        if !to_scan_frame(&data, &self.mount, self.range_max_m, &mut self.frame) {
            return None;
        }
        self.frame.header.stamp_ns = self.clock.first_beam_ns(&data, now_ns);
        Some(&self.frame)
    }
}

/// The NAV-200 and its driver's conversion.
pub struct Nav {
    device: NavDevice,
    next_ns: u64,
}

impl Nav {
    /// As `agv run world` serves it (noise from the scenario's seed + 1),
    /// put into positioning mode as `agv run nav200` does.
    pub fn new(scenario: &Scenario, params: &Params) -> Self {
        let reflectors: Vec<(f64, f64)> =
            scenario.reflectors.iter().map(|r| (r[0], r[1])).collect();
        let mut device = NavDevice::new(
            &reflectors,
            nav_bearing_sigma(scenario),
            scenario.seed.wrapping_add(1),
        );
        let start = (
            scenario.start[0],
            scenario.start[1],
            scenario.start_heading_rad,
        );
        let mean = params.nav200.sliding_mean;
        for request in [Request::Standby, Request::PositioningMean(mean)] {
            let _ = device.respond(&request.frame(), start);
        }
        let cycle_ns = NAV_CYCLE.as_nanos() as u64;
        Self {
            device,
            next_ns: cycle_ns,
        }
    }

    /// The fix answered at `now_ns`, at the end of a measurement cycle.
    pub fn poll(&mut self, truth: Truth, now_ns: u64) -> Option<NavPose> {
        if now_ns < self.next_ns {
            return None;
        }
        self.next_ns += NAV_CYCLE.as_nanos() as u64;
        let reply = self.device.respond(&Request::GetPosition.frame(), truth.0);
        let outcome = match Reply::parse(&reply) {
            Some(Reply::Position(p)) => Poll::Position(p),
            _ => Poll::Error,
        };
        let pose = to_nav_pose(&outcome, measured_at_ns(now_ns), 0);
        Some(pose)
    }
}
