//! `agv run nav200-emulator --link PATH`: a NAV-200 on a pseudo-terminal.
//! It answers each request as the device does; position requests are
//! answered on the device's ~8 Hz measurement cycle, from reflector
//! bearings measured around the plant's true pose (`pose/true`).
use crate::cli::{Common, Nav200EmulatorArgs};
use crate::context::Context;
use crate::exit::{self, Outcome};
use agv_nav200::device::Device;
use agv_nav200::frame::{Frame, Framer};
use agv_nav200::serial::{Pty, wait_readable};
use agv_shared::clock::Clock;
use agv_shared::heartbeat::HeartbeatSender;
use agv_shared::msg::ServiceState;
use agv_shared::topics;
use agv_shared::transport::Subscriber;
use anyhow::Context as _;
use core::time::Duration;
use std::io::{Read, Write};
use std::time::Instant;

/// The device's measurement cycle (~8 Hz).
const CYCLE: Duration = Duration::from_millis(125);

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
    let _ = std::fs::remove_file(&args.link);
    std::os::unix::fs::symlink(&pty.slave_path, &args.link)
        .with_context(|| {
            format!(
                "linking {} to {}",
                args.link.display(),
                pty.slave_path.display()
            )
        })
        .map_err(exit::config)?;
    println!(
        "nav200 emulator on {} (linked from {})",
        pty.slave_path.display(),
        args.link.display()
    );
    let reflectors = args.reflectors.clone().unwrap_or_else(default_reflectors);
    let mut device = Device::new(&reflectors, args.bearing_noise_deg.to_radians(), args.seed);
    let mut framer = Framer::new();
    let started = Instant::now();
    let mut replies = 0u64;
    let mut buf = [0u8; 512];
    while ctx.node.wait(Duration::ZERO).is_ok() {
        let _ = heartbeat.beat(
            ctx.clock.now(),
            ServiceState::Running,
            replies,
            framer.stats().bad_checksums,
        );
        if !wait_readable(&pty.master, Duration::from_millis(50)).map_err(exit::runtime)? {
            continue;
        }
        let n = match pty.master.read(&mut buf) {
            Ok(n) => n,
            // No slave side open right now: wait for the driver.
            Err(e) if e.raw_os_error() == Some(libc::EIO) => {
                std::thread::sleep(Duration::from_millis(20));
                continue;
            }
            Err(e) => return Err(exit::runtime(e)),
        };
        let mut requests: Vec<Frame> = Vec::new();
        framer.push(&buf[..n], |f| requests.push(f));
        for request in requests {
            if request.mode == b'P' && matches!(request.function, b'P' | b'V' | b'v' | b'w') {
                // Answer at the end of the current measurement cycle.
                let cycles = started.elapsed().as_nanos() / CYCLE.as_nanos() + 1;
                let due = started + CYCLE * cycles as u32;
                std::thread::sleep(due.saturating_duration_since(Instant::now()));
            }
            let pose = truth
                .poll_latest()
                .ok()
                .flatten()
                .map_or((0.0, 0.0, 0.0), |p| (p.x_m, p.y_m, p.heading_rad));
            let reply = device.respond(&request, pose);
            replies += 1;
            if args
                .garbage_every
                .is_some_and(|k| k > 0 && replies.is_multiple_of(k))
            {
                pty.master
                    .write_all(b"\x00\x02\x09junk\xff")
                    .map_err(exit::runtime)?;
            }
            let bytes = reply.encode().map_err(exit::runtime)?;
            pty.master.write_all(&bytes).map_err(exit::runtime)?;
        }
    }
    let _ = std::fs::remove_file(&args.link);
    Ok(())
}
