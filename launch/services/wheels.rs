//! `agv run wheels`: the 1 kHz wheel loop, the one hard-real-time process.
//!
//! Set-up (may allocate, may block): ports, the servo design (refused if
//! unstable), a warm-up publish so iceoryx2 connections exist, then the
//! pre-faulted stack, mlockall, CPU affinity and SCHED_FIFO. The cycle
//! (no allocation of its own, no lock another process can hold, no I/O but
//! shared memory): wait for the deadline, poll the latest inputs, run the
//! pure `WheelController::update`, publish the motor command; every tenth
//! cycle the state and the fused pose. With `--clock sim` the deadline is
//! the plant's next clock tick instead of the wall clock (lock-step).
use crate::alloc_count::allocations;
use crate::cli::{ClockKind, Common, WheelsArgs};
use crate::context::Context;
use crate::exit::{self, Outcome};
use crate::rt::{self, PeriodicTimer, RtSetup};
use agv_shared::clock::{Clock, MonotonicClock, Stamp};
use agv_shared::heartbeat::HeartbeatSender;
use agv_shared::msg::*;
use agv_shared::params::Params;
use agv_shared::topics;
use agv_shared::transport::{Input, Publisher, Subscriber, TransportError};
use agv_wheels::controller::{Inputs, LoopConfig, Output, WheelController};
use agv_wheels::kinematics::wrap_angle;
use core::time::Duration;

/// Control period.
const PERIOD_NS: u64 = 1_000_000;
/// State and fused pose every this many cycles (100 Hz).
const PUBLISH_EVERY: u64 = 10;
/// A motor command is valid this long: the driver drops to 0 V after it.
const MOTOR_COMMAND_VALIDITY_NS: u64 = 10_000_000;
/// With `--clock sim`: no tick for this long (wall) means the plant died.
const SIM_CLOCK_TIMEOUT: Duration = Duration::from_millis(100);
/// Stack touched before the loop starts.
const STACK_PREFAULT: usize = 256 * 1024;

struct Ports {
    motor: Publisher<MotorCommand>,
    state: Publisher<WheelState>,
    pose: Publisher<FusedPose>,
    heartbeat: HeartbeatSender,
    commands: Subscriber<DriveCommand>,
    feedback: Subscriber<MotorFeedback>,
    scans: Subscriber<ScanFrame>,
    nav: Subscriber<NavPose>,
    stops: Subscriber<StopRequest>,
}

/// The loop's latest inputs, kept across cycles (copied on arrival only).
#[derive(Default)]
struct Latest {
    command: Option<DriveCommand>,
    feedback: Option<MotorFeedback>,
    scan: Option<ScanFrame>,
    nav: Option<NavPose>,
}

/// Runs the loop until SIGINT/SIGTERM.
pub fn run(common: &Common, args: &WheelsArgs) -> Outcome {
    let params = match &args.params {
        Some(path) => Params::load(path).map_err(exit::config)?,
        None => Params::default(),
    };
    let config = LoopConfig {
        protective_field: !args.no_protective_field,
        max_command_validity_ns: args.max_command_validity.as_nanos() as u64,
        ..LoopConfig::default()
    };
    let mut controller = WheelController::new(&params, config).map_err(exit::config)?;
    // Lock-step in simulation: the loop sleeps until the plant's next tick.
    let ctx = Context::open_waking_on_clock(common, "wheels")?;
    let mut ports = open_ports(&ctx).map_err(exit::runtime)?;
    // A restarted loop keeps an operator's emergency stop: `agv stop`
    // leaves it on record until `agv release`.
    if let Some((issued_ns, record)) = crate::tools::stop::latched(&ctx.domain) {
        tracing::warn!("operator stop latched ({record}): stopped until `agv release`");
        controller.latch_operator_stop(issued_ns);
    }
    // A restarted loop must not believe it is back at the start: the
    // newest NAV fix (the topic keeps one) wins over `--start` when fresh.
    let now = ctx.clock.now();
    let fresh_fix = ports.nav.poll_latest().ok().flatten().filter(|f| {
        f.status == u8::from(agv_shared::msg::NavStatus::Valid)
            && now.ns().saturating_sub(f.header.stamp_ns) <= 1_000_000_000
    });
    match (fresh_fix, args.start) {
        (Some(fix), _) => {
            tracing::info!(x = fix.x_m, y = fix.y_m, "starting from the newest NAV fix");
            controller.set_pose(fix.header.stamp_ns, fix.x_m, fix.y_m, fix.heading_rad);
        }
        (None, Some((x, y, heading_deg))) => {
            controller.set_pose(now.ns(), x, y, heading_deg.to_radians());
        }
        (None, None) => {}
    }
    // Warm-up: a halt on every output so connections are made now, not in
    // the first cycle.
    publish_halt(&mut ports, ctx.clock.now(), controller.latch().bits()).map_err(exit::runtime)?;

    let mut setup = RtSetup::default();
    rt::prefault_stack(STACK_PREFAULT);
    if !args.no_mlock {
        rt::lock_memory(&mut setup);
    }
    if let Some(cpu) = args.cpu {
        rt::pin_cpu(cpu, &mut setup);
    }
    if let Some(priority) = args.rt_priority {
        rt::set_fifo(priority, &mut setup);
    }
    // Held open for as long as the loop runs.
    let cpu_dma_latency_us = args.cpu_dma_latency_us.or(args.rt_priority.map(|_| 0));
    let _pm_qos = cpu_dma_latency_us.and_then(|us| rt::hold_cpu_dma_latency(us, &mut setup));
    for warning in &setup.warnings {
        tracing::warn!("real-time set-up: {warning}");
    }
    if !setup.warnings.is_empty() && !args.allow_degraded_rt {
        return Err(exit::runtime(anyhow::anyhow!(
            "real-time set-up failed ({}); run with the privileges it needs (CAP_SYS_NICE, CAP_IPC_LOCK) or pass --allow-degraded-rt",
            setup.warnings.join("; ")
        )));
    }
    tracing::info!(
        domain = ctx.domain.name(),
        lockstep = common.clock == ClockKind::Sim,
        rt_priority = ?args.rt_priority,
        cpu = ?args.cpu,
        cpu_dma_latency_us = ?cpu_dma_latency_us,
        "wheel loop running"
    );

    let rt_degraded = !setup.warnings.is_empty();
    let mut timer = PeriodicTimer::new(PERIOD_NS, MonotonicClock::now_ns());
    let mut latest = Latest::default();
    let mut cycles = 0u64;
    let mut cycle_allocations = 0u64;
    let mut errors = 0u64;
    let mut cycle_time_max_ns = 0u64;
    let clock_ticks = match &ctx.clock {
        agv_shared::clock::RunClock::Sim(sim) => Some(sim.subscriber()),
        agv_shared::clock::RunClock::Wall(_) => None,
    };
    let mut last_tick = None;
    loop {
        // The deadline: the wall clock's next period, or the plant's tick.
        match clock_ticks.and_then(|t| t.listener()) {
            Some(listener) => {
                let _ = listener.timed_wait(|_| {}, SIM_CLOCK_TIMEOUT);
            }
            None => {
                timer.wait();
            }
        }
        let before = allocations();
        let woke_ns = MonotonicClock::now_ns();
        let now = ctx.clock.now();
        // Simulated time that stopped means its owner, the plant, is gone:
        // its last feedback looks fresh in the frozen clock but is not.
        let clock_stalled = clock_ticks.is_some() && last_tick == Some(now);
        last_tick = Some(now);
        let out = cycle(&mut ports, &mut latest, &mut controller, now, clock_stalled);
        let out = match out {
            Ok(out) => out,
            Err(e) => {
                errors += 1;
                if errors.is_power_of_two() {
                    tracing::warn!(errors, "cycle failed: {e}");
                }
                // Still say what is latched: a state never shows a latch gone.
                Output {
                    latches: controller.latch().bits(),
                    ..Output::default()
                }
            }
        };
        cycles += 1;
        if cycles.is_multiple_of(PUBLISH_EVERY) {
            let published = publish_state(
                &mut ports,
                &controller,
                &timer,
                &out,
                now,
                [cycles, cycle_allocations, cycle_time_max_ns],
                rt_degraded,
            );
            if published.is_err() {
                errors += 1;
            }
            let state = if out.stop_reason.is_some() {
                ServiceState::Degraded
            } else {
                ServiceState::Running
            };
            if ports.heartbeat.beat(now, state, cycles, errors).is_err() {
                errors += 1;
            }
        }
        cycle_allocations += allocations() - before;
        cycle_time_max_ns = cycle_time_max_ns.max(MonotonicClock::now_ns() - woke_ns);
        // Termination requests are checked outside the timed part.
        if cycles.is_multiple_of(100) && !ctx.keep_running(Duration::ZERO) {
            break;
        }
    }
    // Orderly: leave the motors at 0 V and say why.
    for _ in 0..3 {
        let _ = publish_halt(&mut ports, ctx.clock.now(), controller.latch().bits());
    }
    tracing::info!(
        cycles,
        overruns = timer.overruns,
        max_late_us = timer.max_late_ns / 1000,
        cycle_allocations,
        "wheel loop stopped"
    );
    Ok(())
}

fn open_ports(ctx: &Context) -> Result<Ports, TransportError> {
    let node = &ctx.node;
    Ok(Ports {
        motor: Publisher::new(node, &topics::MOTOR_COMMAND)?,
        state: Publisher::new(node, &topics::WHEELS_STATE)?,
        pose: Publisher::new(node, &topics::POSE_FUSED)?,
        heartbeat: HeartbeatSender::new(node, "wheels")?,
        // Polled every cycle: no listeners, so draining is shared memory only.
        commands: Subscriber::polling(node, &topics::DRIVE_COMMAND)?,
        feedback: Subscriber::polling(node, &topics::MOTOR_FEEDBACK)?,
        scans: Subscriber::polling(node, &topics::SCAN_FRONT)?,
        nav: Subscriber::polling(node, &topics::POSE_NAV)?,
        stops: Subscriber::polling(node, &topics::STOP_REQUEST)?,
    })
}

/// One cycle: poll, decide, command.
fn cycle(
    ports: &mut Ports,
    latest: &mut Latest,
    controller: &mut WheelController,
    now: Stamp,
    clock_stalled: bool,
) -> Result<Output, TransportError> {
    // Latches before commands: a stop asked for in this cycle holds in it.
    ports.stops.drain(|r| controller.on_stop_request(r))?;
    ports.commands.drain(|c| latest.command = Some(*c))?;
    ports.feedback.drain(|f| latest.feedback = Some(*f))?;
    ports.scans.drain(|s| latest.scan = Some(*s))?;
    let mut new_nav = false;
    ports.nav.drain(|n| {
        latest.nav = Some(*n);
        new_nav = true;
    })?;
    let out = controller.update(
        now.ns(),
        &Inputs {
            command: latest.command.as_ref(),
            feedback: latest.feedback.as_ref().filter(|_| !clock_stalled),
            scan: latest.scan.as_ref(),
            nav: if new_nav { latest.nav.as_ref() } else { None },
        },
    );
    ports.motor.publish(
        MotorCommand {
            valid_until_ns: now.ns() + MOTOR_COMMAND_VALIDITY_NS,
            command_stamp_ns: latest.command.as_ref().map_or(0, |c| c.header.stamp_ns),
            left_v: out.voltages.left as f32,
            right_v: out.voltages.right as f32,
            enabled: u8::from(out.enabled),
            ..MotorCommand::default()
        },
        now,
    )?;
    Ok(out)
}

fn publish_state(
    ports: &mut Ports,
    controller: &WheelController,
    timer: &PeriodicTimer,
    out: &Output,
    now: Stamp,
    [cycles, cycle_allocations, cycle_time_max_ns]: [u64; 3],
    rt_degraded: bool,
) -> Result<(), TransportError> {
    ports.state.publish(
        WheelState {
            cycles,
            overruns: timer.overruns,
            jitter_histogram: timer.histogram,
            jitter_max_ns: timer.max_late_ns,
            cycle_allocations,
            cycle_time_max_ns,
            wheel_radps: [out.wheels.left as f32, out.wheels.right as f32],
            wheel_ref_radps: [out.wheel_refs.left as f32, out.wheel_refs.right as f32],
            voltage_v: [out.voltages.left as f32, out.voltages.right as f32],
            v_mps: out.v as f32,
            omega_radps: out.omega as f32,
            stop_reason: out.stop_reason.unwrap_or(StopReason::None).into(),
            motors_enabled: u8::from(out.enabled),
            latches: out.latches,
            rt_degraded: u8::from(rt_degraded),
            ..WheelState::default()
        },
        now,
    )?;
    let fusion = controller.fusion();
    let (state, cov) = fusion.estimate();
    let mut covariance = [0.0; 9];
    covariance.copy_from_slice(cov.transpose().as_slice());
    let status = if !fusion.is_initialised() {
        PoseStatus::Uninitialised
    } else if now.ns().saturating_sub(fusion.last_fix_ns()) < 1_000_000_000 {
        PoseStatus::Tracking
    } else {
        PoseStatus::DeadReckoning
    };
    ports.pose.publish(
        FusedPose {
            x_m: state[0],
            y_m: state[1],
            heading_rad: wrap_angle(state[2]),
            v_mps: out.v,
            omega_radps: out.omega,
            covariance,
            last_nav_stamp_ns: fusion.last_fix_ns(),
            nav_rejected: fusion.rejected(),
            status: status.into(),
            ..FusedPose::default()
        },
        now,
    )?;
    Ok(())
}

/// 0 V and a state saying why (`latches`: the latched stops, reported even
/// here so that no state ever shows a latch as gone).
fn publish_halt(ports: &mut Ports, now: Stamp, latches: u8) -> Result<(), TransportError> {
    ports.motor.publish(
        MotorCommand {
            valid_until_ns: now.ns() + MOTOR_COMMAND_VALIDITY_NS,
            enabled: 0,
            ..MotorCommand::default()
        },
        now,
    )?;
    ports.state.publish(
        WheelState {
            stop_reason: StopReason::Shutdown.into(),
            latches,
            ..WheelState::default()
        },
        now,
    )?;
    Ok(())
}
