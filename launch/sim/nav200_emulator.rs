//! `agv run nav200-emulator --link PATH`: a NAV-200 on a pseudo-terminal.
//! It answers each request as the device does; position requests are
//! answered on the device's ~8 Hz measurement cycle, from reflector
//! bearings measured around the plant's true pose (`pose/true`).
use crate::args::{Common, Nav200EmulatorArgs};
use crate::context::Context;
use crate::exit::{self, Outcome};
use agv_nav200::device::Device;
use agv_nav200::emulator::{Faults, serve};
use agv_nav200::serial::Pty;
use agv_shared::clock::Clock;
use agv_shared::heartbeat::HeartbeatSender;
use agv_shared::msg::ServiceState;
use agv_shared::topics;
use agv_shared::transport::Subscriber;
use anyhow::Context as _;
use core::time::Duration;
use std::sync::atomic::{AtomicBool, Ordering};

/// Default reflector layout: 12 on a 15 m ring around the origin.
pub fn default_reflectors() -> Vec<(f64, f64)> {
    (0..12)
        .map(|k| {
            let a = f64::from(k) * core::f64::consts::TAU / 12.0;
            (15.0 * a.cos(), 15.0 * a.sin())
        })
        .collect()
}

/// Serves until SIGINT/SIGTERM.
pub fn run(common: &Common, args: &Nav200EmulatorArgs) -> Outcome {
    let ctx = Context::open(common, "nav200-emulator")?;
    let truth = Subscriber::new(&ctx.node, &topics::POSE_TRUE).map_err(exit::runtime)?;
    let mut heartbeat =
        HeartbeatSender::new(&ctx.node, "nav200-emulator").map_err(exit::runtime)?;
    let mut pty = Pty::open()
        .context("opening a pseudo-terminal")
        .map_err(exit::runtime)?;
    let link =
        super::pty_link::PtyLink::create(&args.link, &pty.slave_path).map_err(exit::config)?;
    println!(
        "nav200 emulator on {} (linked from {})",
        pty.slave_path.display(),
        args.link.display()
    );
    let reflectors = args.reflectors.clone().unwrap_or_else(default_reflectors);
    let mut device = Device::new(&reflectors, args.bearing_noise_deg.to_radians(), args.seed);
    let stop = AtomicBool::new(false);
    let started = std::time::Instant::now();
    let clock = move || started.elapsed();
    serve(
        &mut pty,
        &mut device,
        || {
            truth
                .poll_latest()
                .ok()
                .flatten()
                .map_or((0.0, 0.0, 0.0), |p| (p.x_m, p.y_m, p.heading_rad))
        },
        Faults {
            garbage_every: args.garbage_every,
        },
        &stop,
        &clock,
        |replies| {
            let _ = heartbeat.beat(ctx.clock.now(), ServiceState::Running, replies, 0);
            if !ctx.keep_running(Duration::ZERO) {
                stop.store(true, Ordering::Relaxed);
            }
        },
    )
    .map_err(exit::runtime)?;
    drop(link);
    Ok(())
}
