//! `agv run lms151 --device HOST:PORT`: the LMS-151 driver process. The
//! link (`agv_lms151::driver`) owns TCP, the session and reconnects; this
//! file turns each LMDscandata into a scan sample and publishes it.
use crate::cli::{Common, Lms151Args};
use crate::context::Context;
use crate::exit::{self, Outcome};
use agv_lms151::convert::{Mount, scan_age_us, to_scan_frame};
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
}

impl Events for Publish<'_> {
    fn scan(&mut self, scan: &ScanData, received: Instant) {
        if !to_scan_frame(scan, &self.mount, self.range_max_m, &mut self.frame) {
            self.failures += 1;
            return;
        }
        // Stamp the first beam: receipt minus the device's own time from
        // first point to transmission, minus what passed since receipt.
        let now = self.ctx.clock.now();
        let back = Duration::from_micros(u64::from(scan_age_us(scan))) + received.elapsed();
        let stamp = agv_shared::clock::Stamp(now.ns().saturating_sub(back.as_nanos() as u64));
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
    let ctx = Context::open(common, "lms151")?;
    let (x, y, yaw_deg) = args.mount;
    let mut events = Publish {
        ctx: &ctx,
        scans: Publisher::new(&ctx.node, &topics::SCAN_FRONT).map_err(exit::runtime)?,
        heartbeat: HeartbeatSender::new(&ctx.node, "lms151").map_err(exit::runtime)?,
        mount: Mount {
            x_m: x as f32,
            y_m: y as f32,
            yaw_rad: (yaw_deg as f32).to_radians(),
        },
        range_max_m: args.range_max as f32,
        frame: Box::default(),
        failures: 0,
        last_scan: None,
    };
    let mut config = DriverConfig::new(&args.device);
    config.frequency = args.frequency_hz * 100;
    let mut driver = Driver::new(config);
    tracing::info!(device = %args.device, "LMS-151 driver starting");
    driver.run(&mut events);
    let stats = driver.stats();
    tracing::info!(?stats, "LMS-151 driver stopped");
    Ok(())
}
