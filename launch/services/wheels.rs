//! `agv run wheels`: the 1 kHz wheel loop, the one hard-real-time process.
//!
//! Set-up (may allocate, may block): ports, the servo design (refused if
//! unstable), a warm-up publish so iceoryx2 connections exist, then the
//! pre-faulted stack, mlockall, CPU affinity and SCHED_FIFO. The cycle
//! (no allocation of its own, no lock another process can hold, no I/O but
//! shared memory): wait for the deadline, hand the new samples to the
//! wheel-loop node (`agv_wheels::node`, which the reference simulation runs
//! too), publish its motor command; every tenth cycle its state and fused
//! pose. With `--clock sim` the deadline is
//! the plant's next clock tick instead of the wall clock (lock-step).
use crate::alloc_count::allocations;
use crate::args::{ClockKind, Common, WheelsArgs};
use crate::context::Context;
use crate::exit::{self, Outcome};
use crate::rt::{self, PeriodicTimer, RtSetup};
use agv_shared::clock::{Clock, MonotonicClock, Stamp};
use agv_shared::heartbeat::HeartbeatSender;
use agv_shared::msg::*;
use agv_shared::topics;
use agv_shared::transport::{Input, Publisher, Subscriber, TransportError};
use agv_wheels::controller::{LoopConfig, WheelController};
use agv_wheels::node::{LoopTiming, PERIOD_NS, PUBLISH_EVERY, WheelsNode};
use core::time::Duration;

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

/// Runs the loop until SIGINT/SIGTERM.
pub fn run(common: &Common, args: &WheelsArgs) -> Outcome {
    let params = crate::params::load(args.params.as_deref())?;
    let from_file = LoopConfig::from_params(&params.wheels);
    let config = LoopConfig {
        protective_field: !args.no_protective_field,
        max_command_validity_ns: args
            .max_command_validity
            .map_or(from_file.max_command_validity_ns, |d| d.as_nanos() as u64),
        ..from_file
    };
    let mut node = WheelsNode::new(WheelController::new(&params, config).map_err(exit::config)?);
    // Lock-step in simulation: the loop sleeps until the plant's next tick.
    let ctx = Context::open_waking_on_clock(common, "wheels")?;
    let mut ports = open_ports(&ctx).map_err(exit::runtime)?;
    // A restarted loop keeps an operator's emergency stop: `agv stop`
    // leaves it on record until `agv release`.
    if let Some((issued_ns, record)) = crate::tools::stop::latched(&ctx.domain) {
        tracing::warn!("operator stop latched ({record}): stopped until `agv release`");
        node.controller_mut().latch_operator_stop(issued_ns);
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
            (node.controller_mut()).set_pose(
                fix.header.stamp_ns,
                fix.x_m,
                fix.y_m,
                fix.heading_rad,
            );
        }
        (None, Some((x, y, heading_deg))) => {
            (node.controller_mut()).set_pose(now.ns(), x, y, heading_deg.to_radians());
        }
        (None, None) => {}
    }
    // Warm-up: a halt on every output so connections are made now, not in
    // the first cycle.
    publish_halt(&mut ports, &node, ctx.clock.now()).map_err(exit::runtime)?;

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

    let mut timer = PeriodicTimer::new(PERIOD_NS, MonotonicClock::now_ns());
    let mut timing = LoopTiming {
        rt_degraded: !setup.warnings.is_empty(),
        ..LoopTiming::default()
    };
    let mut errors = 0u64;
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
        if let Err(e) = cycle(&mut ports, &mut node, now, clock_stalled) {
            errors += 1;
            if errors.is_power_of_two() {
                tracing::warn!(errors, "cycle failed: {e}");
            }
            node.failed_cycle();
        }
        timing.cycles += 1;
        if timing.cycles.is_multiple_of(PUBLISH_EVERY) {
            (timing.overruns, timing.jitter_histogram) = (timer.overruns, timer.histogram);
            timing.jitter_max_ns = timer.max_late_ns;
            let published = ports
                .state
                .publish(node.state(now.ns(), &timing), now)
                .and_then(|_| ports.pose.publish(node.fused_pose(now.ns()), now));
            if published.is_err() {
                errors += 1;
            }
            let state = if node.output().stop_reason.is_some() {
                ServiceState::Degraded
            } else {
                ServiceState::Running
            };
            if ports
                .heartbeat
                .beat(now, state, timing.cycles, errors)
                .is_err()
            {
                errors += 1;
            }
        }
        timing.cycle_allocations += allocations() - before;
        timing.cycle_time_max_ns =
            (timing.cycle_time_max_ns).max(MonotonicClock::now_ns() - woke_ns);
        // Termination requests are checked outside the timed part.
        if timing.cycles.is_multiple_of(100) && !ctx.keep_running(Duration::ZERO) {
            break;
        }
    }
    // Orderly: leave the motors at 0 V and say why.
    for _ in 0..3 {
        let _ = publish_halt(&mut ports, &node, ctx.clock.now());
    }
    tracing::info!(
        cycles = timing.cycles,
        overruns = timer.overruns,
        max_late_us = timer.max_late_ns / 1000,
        cycle_allocations = timing.cycle_allocations,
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
    node: &mut WheelsNode,
    now: Stamp,
    clock_stalled: bool,
) -> Result<(), TransportError> {
    // Latches before commands: a stop asked for in this cycle holds in it.
    ports.stops.drain(|r| node.on_stop(r))?;
    ports.commands.drain(|c| node.on_command(c))?;
    ports.feedback.drain(|f| node.on_feedback(f))?;
    ports.scans.drain(|s| node.on_scan(s))?;
    ports.nav.drain(|n| node.on_nav(n))?;
    let motor = node.tick(now.ns(), !clock_stalled);
    ports.motor.publish(motor, now)?;
    Ok(())
}

/// 0 V and a state saying why (with the latched stops, so that no state
/// ever shows a latch as gone).
fn publish_halt(ports: &mut Ports, node: &WheelsNode, now: Stamp) -> Result<(), TransportError> {
    let (motor, state) = node.halt(now.ns());
    ports.motor.publish(motor, now)?;
    ports.state.publish(state, now)?;
    Ok(())
}
