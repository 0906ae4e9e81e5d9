//! `agv run scan-pattern`: a stand-in scanner for tests and tool checks. Each
//! field of scan `seq` is a function of `seq` ([`pattern`]), so a receiver in
//! another process can check every byte it got.
use crate::args::{Common, ScanPatternArgs};
use crate::context::Context;
use crate::exit::{self, Outcome};
use agv_shared::clock::Clock;
use agv_shared::heartbeat::HeartbeatSender;
use agv_shared::msg::{BeamStatus, ScanFrame, ServiceState};
use agv_shared::topics;
use agv_shared::transport::Publisher;
use core::time::Duration;

/// Beams in the pattern: the LMS-151 at 0.5 deg.
pub const PATTERN_BEAMS: usize = 541;

/// The scan with sequence number `seq` from device `serial` (stamp left at
/// 0: the publisher sets it).
pub fn pattern(seq: u64, serial: u32) -> ScanFrame {
    let mut scan = ScanFrame {
        device_serial: serial,
        device_status: (seq % 3) as u32,
        device_scan_counter: (seq & 0xFFFF) as u32,
        device_time_us: (seq as u32).wrapping_mul(40_000),
        scan_frequency_hz: 25.0,
        start_angle_rad: -135f32.to_radians(),
        angle_step_rad: 0.5f32.to_radians(),
        time_increment_s: 1.0 / 36_000.0,
        range_max_m: 20.0,
        mount_x_m: 0.45,
        mount_y_m: 0.0,
        count: PATTERN_BEAMS as u32,
        ..ScanFrame::default()
    };
    for i in 0..PATTERN_BEAMS {
        let k = seq.wrapping_add(i as u64);
        let status = match k % 17 {
            0 => BeamStatus::NoEcho,
            5 => BeamStatus::Invalid,
            _ => BeamStatus::Valid,
        };
        scan.beam_status[i] = status.into();
        scan.ranges_m[i] = if status == BeamStatus::Valid {
            0.5 + (k % 1000) as f32 * 0.015
        } else {
            0.0
        };
        scan.intensities[i] = (k.wrapping_mul(7) % 65_536) as u16;
    }
    scan
}

/// Scan `seq` with every beam a valid return at `range_m`.
pub fn uniform(seq: u64, serial: u32, range_m: f32) -> ScanFrame {
    let mut scan = pattern(seq, serial);
    for i in 0..PATTERN_BEAMS {
        scan.ranges_m[i] = range_m;
        scan.beam_status[i] = BeamStatus::Valid.into();
    }
    scan
}

/// Publishes [`pattern`] scans at `--rate-hz` until stopped or `--count`.
pub fn run(common: &Common, args: &ScanPatternArgs) -> Outcome {
    let ctx = Context::open(common, "scan-pattern")?;
    let mut scans = Publisher::new(&ctx.node, &topics::SCAN_FRONT).map_err(exit::runtime)?;
    let mut heartbeat = HeartbeatSender::new(&ctx.node, "scan-pattern").map_err(exit::runtime)?;
    let period = Duration::from_secs_f64(1.0 / args.rate_hz);
    tracing::info!(
        domain = ctx.domain.name(),
        rate_hz = args.rate_hz,
        "publishing scan pattern"
    );

    let mut next = std::time::Instant::now();
    loop {
        if args.count.is_some_and(|n| scans.next_seq() >= n) {
            break;
        }
        let seq = scans.next_seq();
        let scan = match args.uniform_range {
            Some(range) => uniform(seq, args.serial, range as f32),
            None => pattern(seq, args.serial),
        };
        scans
            .publish(scan, ctx.clock.now())
            .map_err(exit::runtime)?;
        heartbeat
            .beat(ctx.clock.now(), ServiceState::Running, seq + 1, 0)
            .map_err(exit::runtime)?;
        // Absolute schedule: the rate does not drift with the send time.
        next += period;
        let wait = next.saturating_duration_since(std::time::Instant::now());
        if !ctx.keep_running(wait) {
            break; // SIGINT / SIGTERM
        }
    }
    tracing::info!(published = scans.next_seq(), "scan pattern stopped");
    Ok(())
}
