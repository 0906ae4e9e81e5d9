//! `agv run plant`: the simulated motor driver and vehicle. It applies the
//! wheel loop's voltages to two BLDC motor models and the differential
//! drive, and publishes encoder speeds (with the scenario's encoder noise,
//! `--scenario`) and the true pose. Like a real driver it applies 0 V when
//! motor commands stop arriving.
//!
//! With `--clock sim` it also owns simulated time, in lock-step with the
//! wheel loop: publish feedback and the tick for t_k, wait (bounded, in wall
//! time) for the command stamped t_k, step the motors to t_k+1. Control is
//! then exact at any time-scale; the scale only sets how fast the steps
//! may follow each other. With `--clock wall` it runs at 1 kHz on its own.
//!
//! Every step it puts its state (motors, pose, simulated time) on record in
//! the domain's run directory; a restarted plant goes on from the record,
//! so simulated time never runs backwards and the vehicle is where it was
//! (an orderly exit removes the record; `agv launch` clears a crashed
//! run's when a run starts; `agv clean` too).
use crate::args::{ClockKind, Common, PlantArgs};
use crate::context::Context;
use crate::exit::{self, Outcome};
use crate::rt::PeriodicTimer;
use agv_shared::clock::{Clock, MonotonicClock, SimClockSource, Stamp};
use agv_shared::heartbeat::HeartbeatSender;
use agv_shared::msg::{MotorCommand, ServiceState};
use agv_shared::topics;
use agv_shared::transport::{Input, Publisher, Subscriber};
use agv_sim::sensors::Encoders;
use agv_wheels::kinematics::{DiffDrive, Pose2};
use agv_wheels::model::MotorModel;
use agv_wheels::plant::{Plant, PlantState};
use core::time::Duration;
use std::time::Instant;

/// Plant step, s: the control period.
const STEP: Duration = Duration::from_millis(1);

/// Runs until SIGINT/SIGTERM.
pub fn run(common: &Common, args: &PlantArgs) -> Outcome {
    let params = crate::params::load(args.params.as_deref())?;
    let mut encoders = match &args.scenario {
        Some(path) => Encoders::of(&agv_sim::Scenario::load(path).map_err(exit::config)?),
        None => Encoders::exact(),
    };
    let ctx = Context::open(common, "plant")?;
    let mut feedback = Publisher::new(&ctx.node, &topics::MOTOR_FEEDBACK).map_err(exit::runtime)?;
    let mut truth = Publisher::new(&ctx.node, &topics::POSE_TRUE).map_err(exit::runtime)?;
    // Only the lock-step plant sleeps on commands; on the wall clock it
    // polls, so the wheel loop's publish wakes nobody.
    let commands = match common.clock {
        ClockKind::Sim => Subscriber::new(&ctx.node, &topics::MOTOR_COMMAND),
        ClockKind::Wall => Subscriber::polling(&ctx.node, &topics::MOTOR_COMMAND),
    }
    .map_err(exit::runtime)?;
    let mut heartbeat = HeartbeatSender::new(&ctx.node, "plant").map_err(exit::runtime)?;
    let (x, y, heading_deg) = args.start;
    let mut plant = Plant::new(
        MotorModel::from_params(&params.motor),
        DiffDrive::from_params(&params.vehicle),
        Pose2 {
            x,
            y,
            heading: heading_deg.to_radians(),
        },
    );
    let record_path = ctx.domain.run_dir().join("plant.state");
    let resumed = read_record(&record_path);
    let mut start_ns = 0;
    if let Some((_, t_ns, state)) = resumed {
        tracing::warn!(
            t_s = t_ns as f64 * 1e-9,
            x = state.pose.x,
            y = state.pose.y,
            "resuming from the plant's record (a restart)"
        );
        plant.restore(state);
        start_ns = t_ns;
    }
    ctx.domain.ensure_run_dir().map_err(exit::runtime)?;
    let mut record =
        super::checkpoint::SlotWriter::create(&record_path, resumed.map_or(0, |(seq, _, _)| seq))
            .map_err(|e| exit::runtime(anyhow::anyhow!("{}: {e}", record_path.display())))?;
    let mut record_errors = 0u64;
    let mut sim = match common.clock {
        ClockKind::Sim => Some(
            SimClockSource::new(&ctx.node, Stamp(start_ns), STEP, args.time_scale)
                .map_err(exit::runtime)?,
        ),
        ClockKind::Wall => None,
    };
    let mut pacing = match common.clock {
        ClockKind::Sim if !args.pace_planner.is_zero() => Some(
            super::pace::PlannerPacing::new(&ctx.node, args.pace_planner).map_err(exit::runtime)?,
        ),
        _ => None,
    };
    let step_s = STEP.as_secs_f64();
    let wall_per_step = STEP.div_f64(if sim.is_some() { args.time_scale } else { 1.0 });
    let mut timer = PeriodicTimer::new(wall_per_step.as_nanos() as u64, MonotonicClock::now_ns());
    let mut latest: Option<MotorCommand> = None;
    let mut steps = 0u64;
    let mut missed_commands = 0u64;
    tracing::info!(
        lockstep = sim.is_some(),
        time_scale = args.time_scale,
        "plant running"
    );
    let started = Instant::now();

    loop {
        let now = match &sim {
            Some(source) => source.now(),
            None => ctx.clock.now(),
        };
        let wheels = plant.wheels();
        let command_seq = latest.map_or(0, |c| c.header.seq);
        let sample = encoders.feedback((wheels.left, wheels.right), command_seq, now.ns());
        feedback.publish(sample, now).map_err(exit::runtime)?;
        truth
            .publish(plant.truth(now.ns()), now)
            .map_err(exit::runtime)?;
        if let Some(source) = &mut sim {
            source.publish().map_err(exit::runtime)?;
        }
        heartbeat
            .beat(now, ServiceState::Running, steps, missed_commands)
            .map_err(exit::runtime)?;

        // Lock-step: wait for the command of this step, bounded.
        let fresh = |c: &MotorCommand| c.header.stamp_ns >= now.ns();
        let mut missed = false;
        if sim.is_some() {
            let deadline = Instant::now() + args.lockstep_budget;
            loop {
                commands
                    .drain(|c| latest = Some(*c))
                    .map_err(exit::runtime)?;
                if latest.as_ref().is_some_and(fresh) {
                    break;
                }
                let left = deadline.saturating_duration_since(Instant::now());
                if left.is_zero() {
                    missed_commands += 1;
                    missed = true;
                    break;
                }
                if let Some(listener) = commands.listener() {
                    let _ = listener.timed_wait(|_| {}, left);
                }
            }
        } else {
            commands
                .drain(|c| latest = Some(*c))
                .map_err(exit::runtime)?;
        }
        let (left_v, right_v) = Plant::applied(latest.as_ref(), now.ns());
        if let Some(p) = &mut pacing {
            p.before_step(now.ns()).map_err(exit::runtime)?;
        }
        plant.step(left_v, right_v, step_s);
        steps += 1;
        if let Some(source) = &mut sim {
            source.step();
        }
        let next_ns = sim.as_ref().map_or(0, |s| s.now().ns());
        if record.write(&encode(next_ns, &plant)).is_err() {
            record_errors += 1;
            if record_errors.is_power_of_two() {
                tracing::warn!(record_errors, "cannot write the plant's record");
            }
        }
        timer.wait();
        // Signals are looked at every 100 steps, and at once when the wheel
        // loop is gone (a shutdown stops it first).
        if (steps.is_multiple_of(100) || missed) && !ctx.keep_running(Duration::ZERO) {
            break;
        }
    }
    // An orderly end (SIGINT/SIGTERM): the next plant starts where it is
    // told to, not from this run's record (only a crash leaves one).
    drop(record);
    let _ = std::fs::remove_file(&record_path);
    tracing::info!(
        steps,
        missed_commands,
        planner_waits = pacing.as_ref().map_or(0, |p| p.waits),
        planner_timeouts = pacing.as_ref().map_or(0, |p| p.timeouts),
        wall_s = started.elapsed().as_secs_f64(),
        "plant stopped"
    );
    Ok(())
}

/// The record: the simulated time of the next step, the plant's state.
fn encode(next_ns: u64, plant: &Plant) -> [u8; super::checkpoint::PAYLOAD] {
    let s = plant.state();
    super::checkpoint::pack(
        next_ns,
        &[
            s.left[0],
            s.left[1],
            s.right[0],
            s.right[1],
            s.pose.x,
            s.pose.y,
            s.pose.heading,
        ],
    )
}

/// The newest intact record: (sequence, simulated time, state).
fn read_record(path: &std::path::Path) -> Option<(u64, u64, PlantState)> {
    let (seq, payload) = super::checkpoint::read_newest(path)?;
    let (t_ns, v) = super::checkpoint::unpack::<7>(&payload);
    let state = PlantState {
        left: [v[0], v[1]],
        right: [v[2], v[3]],
        pose: Pose2 {
            x: v[4],
            y: v[5],
            heading: v[6],
        },
    };
    state.is_finite().then_some((seq, t_ns, state))
}
