//! `agv run sim-clock`: simulated time for processes started with
//! `--clock sim`, paced to the wall clock times `--time-scale`.
use crate::args::{Common, SimClockArgs};
use crate::context::Context;
use crate::exit::{self, Outcome};
use agv_shared::clock::{SimClockSource, Stamp};
use agv_shared::heartbeat::HeartbeatSender;
use agv_shared::msg::ServiceState;
use std::time::Instant;

/// Publishes ticks until SIGINT/SIGTERM.
pub fn run(common: &Common, args: &SimClockArgs) -> Outcome {
    if args.tick.is_zero() {
        return Err(exit::config(anyhow::anyhow!(
            "--tick must be longer than 0"
        )));
    }
    let ctx = Context::open(common, "sim-clock")?;
    let mut source = SimClockSource::new(&ctx.node, Stamp(0), args.tick, args.time_scale)
        .map_err(exit::runtime)?;
    let mut heartbeat = HeartbeatSender::new(&ctx.node, "sim-clock").map_err(exit::runtime)?;
    let wall_per_tick = args.tick.div_f64(args.time_scale);
    tracing::info!(time_scale = args.time_scale, tick = ?args.tick, "simulated clock running");

    let mut next = Instant::now();
    let mut ticks = 0u64;
    loop {
        let now = source.advance().map_err(exit::runtime)?;
        ticks += 1;
        heartbeat
            .beat(now, ServiceState::Running, ticks, 0)
            .map_err(exit::runtime)?;
        next += wall_per_tick;
        if ctx
            .node
            .wait(next.saturating_duration_since(Instant::now()))
            .is_err()
        {
            break;
        }
    }
    Ok(())
}
