//! `agv run lms151 --device HOST:PORT`: the LMS-151 driver process. The
//! link (`agv_lms151::driver`) owns TCP, the session and reconnects; the
//! conversion (`agv_lms151::convert`, the same the reference simulation
//! uses) turns each LMDscandata into a scan sample; this file publishes it.
use crate::args::{Common, Lms151Args};
use crate::context::Context;
use crate::exit::{self, Outcome};
use agv_lms151::convert::{Mount, to_scan_frame};
use agv_lms151::device_clock::DeviceClock;
use agv_lms151::driver::{Driver, DriverConfig, DriverStats, Events};
use agv_lms151::scandata::ScanData;
use agv_shared::clock::Clock;
use agv_shared::heartbeat::HeartbeatSender;
use agv_shared::msg::{ScanFrame, ServiceState};
use agv_shared::topics;
use agv_shared::transport::Publisher;
use core::time::Duration;
use std::time::Instant;

struct Publish<'a> {
    ctx: &'a Context,
    scans: Publisher<ScanFrame>,
    heartbeat: HeartbeatSender,
    mount: Mount,
    range_max_m: f32,
    frame: Box<ScanFrame>,
    failures: u64,
    last_scan: Option<Instant>,
    device_clock: DeviceClock,
}

impl Events for Publish<'_> {
    fn scan(&mut self, scan: &ScanData, received: Instant) {
        if !to_scan_frame(scan, &self.mount, self.range_max_m, &mut self.frame) {
            self.failures += 1;
            return;
        }
        // Stamped at the first beam, by the device's own clock mapped onto
        // the run's (the receipt is now minus what passed since).
        let received_ns =
            (self.ctx.clock.now().ns()).saturating_sub(received.elapsed().as_nanos() as u64);
        let stamp = agv_shared::clock::Stamp(self.device_clock.first_beam_ns(scan, received_ns));
        if self.scans.publish(*self.frame, stamp).is_err() {
            self.failures += 1;
        }
        self.last_scan = Some(received);
    }

    fn idle(&mut self, stats: &DriverStats) -> bool {
        let streaming = self
            .last_scan
            .is_some_and(|t| t.elapsed() < Duration::from_millis(200));
        let state = if streaming {
            ServiceState::Running
        } else {
            ServiceState::Degraded
        };
        let _ = self.heartbeat.beat(
            self.ctx.clock.now(),
            state,
            stats.scans,
            stats.errors() + self.failures,
        );
        // SIGINT/SIGTERM end the driver.
        self.ctx.keep_running(Duration::ZERO)
    }
}

/// Runs the driver until SIGINT/SIGTERM.
pub fn run(common: &Common, args: &Lms151Args) -> Outcome {
    let mut lms = crate::params::load(args.params.as_deref())?.lms151;
    if let Some((x, y, yaw_deg)) = args.mount {
        (lms.mount_x_m, lms.mount_y_m, lms.mount_yaw_deg) = (x, y, yaw_deg);
    }
    lms.range_max_m = args.range_max.unwrap_or(lms.range_max_m);
    lms.frequency_hz = args.frequency_hz.unwrap_or(lms.frequency_hz);
    let ctx = Context::open(common, "lms151")?;
    let mut events = Publish {
        ctx: &ctx,
        scans: Publisher::new(&ctx.node, &topics::SCAN_FRONT).map_err(exit::runtime)?,
        heartbeat: HeartbeatSender::new(&ctx.node, "lms151").map_err(exit::runtime)?,
        mount: Mount::from_params(&lms),
        range_max_m: lms.range_max_m as f32,
        frame: Box::default(),
        failures: 0,
        last_scan: None,
        device_clock: DeviceClock::default(),
    };
    let mut config = DriverConfig::new(&args.device);
    config.frequency = lms.frequency_hz * 100;
    let mut driver = Driver::new(config);
    tracing::info!(device = %args.device, "LMS-151 driver starting");
    driver.run(&mut events);
    let stats = driver.stats();
    tracing::info!(?stats, "LMS-151 driver stopped");
    Ok(())
}
