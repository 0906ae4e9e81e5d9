//! `agv drive SPEED HEADING_DEG`: publish drive commands at a rate, as the
//! planner would; jog the vehicle or test the wheel loop.
use crate::args::{Common, DriveArgs, DriveModeArg};
use crate::context::Context;
use crate::exit::{self, Outcome};
use agv_shared::clock::{Clock, MonotonicClock};
use agv_shared::msg::{DriveCommand, DriveMode};
use agv_shared::topics;
use agv_shared::transport::Publisher;
use core::time::Duration;
use std::time::Instant;

/// Publishes until `--duration` or a signal.
pub fn run(common: &Common, args: &DriveArgs) -> Outcome {
    if !args.speed_mps.is_finite() || !args.heading_deg.is_finite() {
        return Err(exit::config(anyhow::anyhow!(
            "speed and heading must be finite numbers"
        )));
    }
    if args.mode == DriveModeArg::Emergency {
        // An emergency stop must get through and must hold: it is the
        // operator's latched stop, not one more drive command.
        return crate::tools::stop::stop(
            common,
            &crate::args::StopArgs {
                wait: Duration::from_secs(2),
            },
        );
    }
    let ctx = Context::open_tool(common, "agv-drive")?;
    let mut commands = Publisher::new(&ctx.node, &topics::DRIVE_COMMAND).map_err(exit::runtime)?;
    let mode = match args.mode {
        DriveModeArg::Drive => DriveMode::Drive,
        DriveModeArg::Stop => DriveMode::Stop,
        DriveModeArg::Emergency => DriveMode::Emergency,
    };
    let period = Duration::from_secs_f64(1.0 / args.rate_hz);
    let started = MonotonicClock.now();
    // The rate is in the run's clock: under a simulated clock at 5x, 25 Hz
    // means 25 commands per simulated second, as the planner would send.
    let simulated = matches!(ctx.clock, agv_shared::clock::RunClock::Sim(_));
    let mut next_sim = ctx.clock.now();
    let mut next = Instant::now();
    loop {
        if simulated {
            while ctx.clock.now() < next_sim {
                if !ctx.keep_running(Duration::from_micros(500)) {
                    return Ok(());
                }
            }
            next_sim = next_sim.after(period);
        }
        let now = ctx.clock.now();
        let command = DriveCommand {
            valid_until_ns: now.after(args.valid_for).ns(),
            source_stamp_ns: now.ns(),
            speed_mps: args.speed_mps as f32,
            heading_rad: args.heading_deg.to_radians() as f32,
            mode: mode.into(),
            origin: agv_shared::msg::CommandOrigin::Operator.into(),
            ..DriveCommand::default()
        };
        commands.publish(command, now).map_err(exit::runtime)?;
        if args
            .duration
            .is_some_and(|d| MonotonicClock.now().since(started) >= d)
        {
            break;
        }
        if simulated {
            continue;
        }
        next += period;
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
