//! `agv run nav200 --params FILE --port PATH`: the NAV-200 driver process. The link
//! (`agv_nav200::driver`) owns the port and the polling; the conversion
//! (`agv_nav200::convert`, the same the reference simulation uses) makes
//! each outcome a pose/nav sample: a valid fix, "no position" or a timeout,
//! so consumers never mistake a stale pose for a fresh one. The NAV-200 is
//! taken to be mounted over the axle midpoint.
use crate::args::{Common, Nav200Args};
use crate::context::Context;
use crate::exit::{self, Outcome};
use agv_nav200::convert::{measured_at_ns, to_nav_pose};
use agv_nav200::driver::{Driver, DriverConfig, DriverStats, Events, Poll};
use agv_shared::clock::{Clock, Stamp};
use agv_shared::heartbeat::HeartbeatSender;
use agv_shared::msg::{NavPose, ServiceState};
use agv_shared::topics;
use agv_shared::transport::Publisher;
use core::time::Duration;
use std::time::Instant;

struct Publish<'a> {
    ctx: &'a Context,
    poses: Publisher<NavPose>,
    heartbeat: HeartbeatSender,
    last_valid: Option<Instant>,
    last_idle: Option<Instant>,
    stalls: u64,
}

/// A gap between the driver's idle calls this long is logged: the
/// launcher's heartbeat deadline for it is 500 ms.
const STALL: Duration = Duration::from_millis(250);

impl Events for Publish<'_> {
    fn poll(&mut self, outcome: Poll, _requested: Instant, received: Instant, stats: &DriverStats) {
        // Instants onto the run's clock.
        let now_ns = self.ctx.clock.now().ns();
        let on_clock = |t: Instant| now_ns.saturating_sub(t.elapsed().as_nanos() as u64);
        let stamp_ns = measured_at_ns(on_clock(received));
        let pose: NavPose = to_nav_pose(&outcome, stamp_ns, stats.errors() as u32);
        if matches!(outcome, Poll::Position(p) if p.is_valid()) {
            self.last_valid = Some(received);
        }
        if let Err(e) = self.poses.publish(pose, Stamp(stamp_ns)) {
            tracing::warn!("cannot publish: {e}");
        }
    }

    fn idle(&mut self, stats: &DriverStats) -> bool {
        let now = Instant::now();
        if let Some(gap) = self.last_idle.map(|t| now - t).filter(|g| *g > STALL) {
            self.stalls += 1;
            if self.stalls.is_power_of_two() {
                tracing::warn!(
                    gap_ms = gap.as_millis() as u64,
                    stalls = self.stalls,
                    "driver loop stalled"
                );
            }
        }
        self.last_idle = Some(now);
        let fresh = self
            .last_valid
            .is_some_and(|t| t.elapsed() < Duration::from_millis(500));
        let state = if fresh {
            ServiceState::Running
        } else {
            ServiceState::Degraded
        };
        let _ = self
            .heartbeat
            .beat(self.ctx.clock.now(), state, stats.positions, stats.errors());
        self.ctx.keep_running(Duration::ZERO)
    }
}

/// Runs the driver until SIGINT/SIGTERM.
pub fn run(common: &Common, args: &Nav200Args) -> Outcome {
    let params = crate::params::load(args.params.as_deref())?.nav200;
    let ctx = Context::open(common, "nav200")?;
    let mut events = Publish {
        ctx: &ctx,
        poses: Publisher::new(&ctx.node, &topics::POSE_NAV).map_err(exit::runtime)?,
        heartbeat: HeartbeatSender::new(&ctx.node, "nav200").map_err(exit::runtime)?,
        last_valid: None,
        last_idle: None,
        stalls: 0,
    };
    let mut driver = Driver::new(DriverConfig::from_params(args.port.clone(), &params));
    tracing::info!(port = %args.port.display(), "NAV-200 driver starting");
    driver.run(&mut events);
    tracing::info!(stats = ?driver.stats(), "NAV-200 driver stopped");
    Ok(())
}
