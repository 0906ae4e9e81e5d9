//! `agv launch FILE`: runs every service of a launch file as its own
//! process and keeps them running.
//!
//! * Start: in dependency order; a service is up when its first heartbeat
//!   arrives, and its dependants start after that.
//! * Death: every 5 ms the launcher reaps its children (`try_wait`); a dead
//!   child's iceoryx2 resources are cleaned before anything else, then its
//!   restart policy decides ([`policy`]): restart after a back-off,
//!   leave it, or escalate. What to do with each service in each tick is
//!   the pure phase machine ([`phase`]); this file does what it says.
//! * Hangs: a service whose heartbeat is older than its deadline (a
//!   SIGSTOPped one, say) is SIGKILLed as a group and handled as a death.
//! * Escalation (a critical service over its intensity limit) and SIGINT /
//!   SIGTERM both lead to the shutdown ladder: command a stop, wait
//!   (bounded) for the wheels to stand still, SIGTERM the services in
//!   reverse start order, SIGKILL what is left after the timeout, remove
//!   the domain's shared memory.
pub mod launchcheck;
pub mod launchfile;
pub mod launchlock;
pub mod mission;
pub mod phase;
pub mod policy;
pub mod sd_notify;
pub mod spawn;

use crate::args::{Common, LaunchArgs};
use crate::exit::{self, Failure, Outcome};
use crate::supervisor::launchfile::{LaunchSpec, Placeholders, ServiceSpec};
use crate::supervisor::mission::{End, MissionWatch};
use crate::supervisor::policy::{Decision, RestartTracker, Stopped};
use crate::supervisor::sd_notify::Notifier;
use crate::supervisor::spawn::{signal_group, spawn};
use agv_shared::clock::{Clock, MonotonicClock};
use agv_shared::domain::Domain;
use agv_shared::msg::{
    Heartbeat, LauncherState, SUPERVISED_CAPACITY, StopAction, StopRequest, StopSource,
    SupervisedPhase,
};
use agv_shared::topics;
use agv_shared::transport::{Publisher, Subscriber, cleanup_dead_nodes};
use phase::{Deadlines, Seen, Step};
use std::io::Write as _;
use std::path::Path;
use std::process::Child;
use std::time::{Duration, Instant};

/// Supervision tick.
const TICK: Duration = Duration::from_millis(5);
/// A service running this long counts as healthy again (back-off resets).
const HEALTHY_AFTER: Duration = Duration::from_secs(10);
/// Wheel speed below which the vehicle counts as stopped, rad/s.
const STANDSTILL_RADPS: f32 = 0.05;

/// A service's phase with its process.
type Phase = phase::Phase<Child>;

struct Supervised {
    spec: ServiceSpec,
    phase: Phase,
    tracker: RestartTracker,
    restarts: u32,
    /// When it last exited or was declared hung, CLOCK_MONOTONIC ns.
    last_exit_ns: u64,
}

/// Runs the launch file until SIGINT/SIGTERM or an escalation.
pub fn run(common: &Common, args: &LaunchArgs) -> Outcome {
    let loaded = LaunchSpec::load(&args.file).map_err(exit::config)?;
    let scenario_path = args
        .scenario
        .as_ref()
        .map(|p| p.display().to_string())
        .or(loaded.scenario.clone());
    let scenario = match &scenario_path {
        Some(p) => Some(agv_sim::Scenario::load(std::path::Path::new(p)).map_err(exit::config)?),
        None => None,
    };
    // Legal but hopeless (no NAV fix anywhere on the route, say): said
    // before anything starts, as `agv scenario` says it.
    for warning in scenario.iter().flat_map(|s| s.warnings()) {
        tracing::warn!("scenario: {warning}");
    }
    let domain = Domain::new(&common.domain).map_err(exit::config)?;
    let fleet = fleet_of(args)?;
    let placeholders = Placeholders {
        scenario: scenario_path.clone(),
        time_scale: Some(args.time_scale.unwrap_or(loaded.time_scale)),
        start: scenario
            .as_ref()
            .map(|s| (s.start[0], s.start[1], s.start_heading_rad.to_degrees())),
        report: Some(args.report.display().to_string()),
        // Device endpoints of this domain alone: two systems on one host
        // never meet on a port or a link, and no other user can squat them.
        lms_port: Some(free_loopback_port().map_err(exit::runtime)?),
        nav_link: Some(domain.run_dir().join("nav200").display().to_string()),
        params: Some(domain.run_dir().join("params.toml").display().to_string()),
        broker: fleet.as_ref().map(|f| f.0.to_string()),
        manufacturer: fleet.as_ref().map(|f| f.1.manufacturer.clone()),
        serial_number: fleet.as_ref().map(|f| f.1.serial_number.clone()),
        interface_name: fleet.as_ref().map(|f| f.1.interface_name.clone()),
    };
    let (params, _) = crate::params::for_scenario(
        args.params.as_deref(),
        scenario_path.as_deref().map(Path::new),
    )?;
    let mut spec = loaded
        .expand(&args.file, &placeholders)
        .map_err(exit::config)?;
    if let Some(output) = &args.record {
        spec = spec.with_recorder(output, scenario_path.as_deref());
    }
    crate::supervisor::launchcheck::check(&spec, &args.file, domain.name())
        .map_err(exit::config)?;
    // One launcher per domain: a second one would start a second system on
    // the same topics, and its end-of-run clean would pull the first one's
    // shared memory away.
    let _lock = crate::supervisor::launchlock::LaunchLock::take(&domain).map_err(exit::config)?;
    // A run starts from its scenario, not from the records a crashed run
    // left (the plant's state, the world's verdict); an operator's stop on
    // record stays.
    for stale in [
        "plant.state",
        "verdict.json",
        crate::services::fleet::BOOK_FILE,
    ] {
        let _ = std::fs::remove_file(domain.run_dir().join(stale));
    }
    write_params(&domain, &params)?;
    let node = domain.node("launcher").map_err(exit::runtime)?;
    // A simulated mission ends on its own; a vehicle runs until stopped,
    // and so does one taking its work from a master control.
    let mut mission = match &scenario {
        Some(s) if spec.clock == "sim" && fleet.is_none() => {
            Some(MissionWatch::new(&node, s.goal, s.time_limit_s).map_err(exit::runtime)?)
        }
        _ => None,
    };
    let mut ended: Option<End> = None;
    let mut systemd = Notifier::from_env();
    let mut next_status = Instant::now();
    let heartbeats = Subscriber::polling(&node, &topics::HEARTBEAT).map_err(exit::runtime)?;
    let mut stop = Publisher::new(&node, &topics::STOP_REQUEST).map_err(exit::runtime)?;
    let wheels = Subscriber::polling(&node, &topics::WHEELS_STATE).map_err(exit::runtime)?;
    let mut own_beat =
        agv_shared::heartbeat::HeartbeatSender::new(&node, "launcher").map_err(exit::runtime)?;
    let mut state_out = Publisher::new(&node, &topics::LAUNCHER_STATE).map_err(exit::runtime)?;
    let mut state = Box::<LauncherState>::default();
    let mut ticks = 0u64;
    let mut services: Vec<Supervised> = spec
        .services
        .iter()
        .map(|s| Supervised {
            spec: s.clone(),
            phase: Phase::Waiting {
                not_before: Instant::now(),
            },
            tracker: RestartTracker::new(s.restart),
            restarts: 0,
            last_exit_ns: 0,
        })
        .collect();
    tracing::info!(file = %args.file.display(), domain = domain.name(), services = services.len(), "launching");
    let started = Instant::now();
    let mut escalated: Option<String> = None;
    let mut stranded: Option<String> = None;
    // A transport fault in the loop: still the ordered shutdown, then exit 2
    // (a `?` here would skip the stop and leave the services to
    // PR_SET_PDEATHSIG's SIGKILL).
    let mut fault: Option<anyhow::Error> = None;

    while node.wait(TICK).is_ok() {
        let now = Instant::now();
        let mut beats: Vec<String> = Vec::new();
        if let Err(e) = heartbeats.drain(|b: &Heartbeat| beats.push(b.service_name())) {
            fault = Some(anyhow::anyhow!("reading heartbeats: {e}"));
            break;
        }
        // Which services are up, and which stopped for good, for
        // dependencies.
        let up: Vec<String> = services
            .iter()
            .filter(|s| matches!(s.phase, Phase::Up { .. }))
            .map(|s| s.spec.name.clone())
            .collect();
        let done: Vec<String> = services
            .iter()
            .filter(|s| matches!(s.phase, Phase::Done))
            .map(|s| s.spec.name.clone())
            .collect();
        let phases_before: Vec<(u8, u32)> = services.iter().map(phase_code).collect();
        for s in &mut services {
            let name = s.spec.name.clone();
            let exited = match &mut s.phase {
                Phase::Starting { child, .. } | Phase::Up { child, .. } => {
                    child.try_wait().ok().flatten()
                }
                _ => None,
            };
            if let Some(status) = exited {
                s.last_exit_ns = MonotonicClock::now_ns();
                tracing::warn!(service = %name, %status, "exited");
            }
            let seen = Seen {
                now,
                heard: beats.contains(&name),
                exited: exited.map(|status| status.success()),
                dependencies_met: phase::dependencies_met(
                    &s.spec.after,
                    &up,
                    &done,
                    s.restarts > 0,
                ),
            };
            let deadlines = Deadlines::for_heartbeat(s.spec.heartbeat_timeout, HEALTHY_AFTER);
            let was_up = matches!(s.phase, Phase::Up { .. });
            let (next, healthy) = phase::step(
                std::mem::replace(&mut s.phase, Phase::Done),
                &seen,
                &deadlines,
            );
            if healthy {
                s.tracker.on_healthy();
            }
            s.phase = match next {
                Step::Stay(next) => {
                    if let (false, Phase::Up { since, .. }) = (was_up, &next) {
                        tracing::info!(service = %name, up_after_ms = now.duration_since(*since).as_millis() as u64, "up");
                    }
                    next
                }
                Step::Start => match spawn(&s.spec, domain.name(), &spec.clock) {
                    Ok(child) => {
                        tracing::info!(service = %name, pid = child.id(), "started");
                        Phase::Starting { child, since: now }
                    }
                    Err(e) => {
                        tracing::error!(service = %name, "cannot start: {e}");
                        Phase::Waiting {
                            not_before: now + Duration::from_secs(1),
                        }
                    }
                },
                Step::KillHung(child) => {
                    s.last_exit_ns = MonotonicClock::now_ns();
                    tracing::warn!(service = %name, "hung (no heartbeat in time): killing");
                    kill_and_reap(child);
                    handle_stop(s, &domain, Stopped::Hung, now, started, &mut escalated)
                }
                Step::Exited(how) => handle_stop(s, &domain, how, now, started, &mut escalated),
            };
        }
        // A dependency that stopped for good before its dependant ever
        // started strands it: waiting for it would hang the launch.
        let stranded_now = services.iter().find_map(|s| {
            let waiting = matches!(s.phase, Phase::Waiting { .. }) && s.restarts == 0;
            let gone = s.spec.after.iter().find(|d| {
                services
                    .iter()
                    .any(|o| &o.spec.name == *d && matches!(o.phase, Phase::Done))
            });
            gone.filter(|_| waiting)
                .map(|d| format!("{} cannot start: {d} stopped for good", s.spec.name))
        });
        if let Some(why) = stranded_now {
            tracing::error!("{why}");
            stranded = Some(why);
            break;
        }
        ticks += 1;
        let running = services
            .iter()
            .filter(|s| matches!(s.phase, Phase::Up { .. }))
            .count();
        let expected = services
            .iter()
            .filter(|s| !matches!(s.phase, Phase::Done))
            .count();
        let restarts: u32 = services.iter().map(|s| s.restarts).sum();
        let summary = || format!("{running}/{expected} services up, {restarts} restart(s)");
        if running == expected && expected > 0 && !systemd.ready_sent() {
            systemd.ready(&summary());
        }
        if escalated.is_none() {
            systemd.watchdog();
        }
        if now >= next_status {
            next_status = now + Duration::from_secs(1);
            systemd.status(&summary());
        }
        // At 10 Hz, and at once when a service changed phase or restarted
        // (`agv status` and the fault tests see a death within a tick).
        let changed = services
            .iter()
            .map(phase_code)
            .ne(phases_before.iter().copied());
        if changed || ticks.is_multiple_of(20) {
            fill_state(&services, escalated.is_some(), &mut state);
            let _ = state_out.publish(*state, MonotonicClock.now());
        }
        // Its error counter carries the restarts, for `agv status`.
        let _ = own_beat.beat(
            MonotonicClock.now(),
            agv_shared::msg::ServiceState::Running,
            ticks,
            u64::from(restarts),
        );
        if escalated.is_some() {
            break;
        }
        if let Some(watch) = &mut mission {
            ended = match watch.poll() {
                Ok(end) => end,
                Err(e) => {
                    fault = Some(anyhow::anyhow!("watching the mission: {e}"));
                    break;
                }
            };
            if let Some(end) = ended {
                watch.finish();
                tracing::info!(?end, "mission over");
                break;
            }
        }
    }

    // The vehicle first: latched in the wheel loop from its next cycle on;
    // no drive command (a planner still running, a jog tool) undoes it.
    latch_shutdown(&mut stop);
    systemd.stopping(
        match (&escalated, ended) {
            (Some(name), _) => format!("stopping: {name} exceeded its restart limit"),
            (None, _) if stranded.is_some() => "stopping: a dependency stopped for good".to_owned(),
            (None, Some(end)) => format!("stopping: mission over ({end:?})"),
            (None, None) => "stopping".to_owned(),
        }
        .as_str(),
    );
    shutdown(&mut services, &mut stop, &wheels, spec.shutdown_timeout);
    drop(mission);
    drop(state_out);
    drop(own_beat);
    drop(heartbeats);
    drop(wheels);
    drop(stop);
    drop(node);
    clean_up(&domain);
    if let Some(name) = escalated {
        return Err(Failure::Runtime(anyhow::anyhow!(
            "{name} exceeded its restart limit; the system was stopped"
        )));
    }
    if let Some(why) = stranded {
        return Err(Failure::Runtime(anyhow::anyhow!(
            "{why}; the system was stopped"
        )));
    }
    if let Some(e) = fault {
        return Err(Failure::Runtime(e.context("the system was stopped")));
    }
    match ended {
        None => Ok(()),
        Some(end) => mission_outcome(end, &args.report),
    }
}

/// The run's parameters where `{params}` points: written whole (every
/// section, defaults included), so a service reads what the run used.
fn write_params(domain: &Domain, params: &agv_shared::params::Params) -> Result<(), Failure> {
    let path = domain.run_dir().join("params.toml");
    domain.ensure_run_dir().map_err(exit::runtime)?;
    let text = toml::to_string(params).map_err(exit::runtime)?;
    std::fs::write(&path, text)
        .map_err(|e| exit::runtime(anyhow::anyhow!("writing {}: {e}", path.display())))
}

/// A loopback TCP port free now, for the emulated LMS-151 (the world
/// binds it a moment later; another process taking it in between makes
/// the world fail to start, loudly).
fn free_loopback_port() -> anyhow::Result<u16> {
    let listener = std::net::TcpListener::bind("127.0.0.1:0")
        .map_err(|e| anyhow::anyhow!("finding a free loopback port: {e}"))?;
    Ok(listener.local_addr()?.port())
}

/// Removes the domain's shared memory, unless a live process still uses
/// it (an `agv record` or `agv echo` started by hand): then only what dead
/// processes left.
fn clean_up(domain: &Domain) {
    match domain.clean_as_launcher() {
        Ok(_) => {}
        Err(agv_shared::domain::DomainError::InUse { pids, .. }) => {
            let cleaned = cleanup_dead_nodes(domain);
            tracing::info!(
                ?pids,
                dead_nodes_cleaned = cleaned.cleaned,
                "the domain is still in use: left its shared memory to them"
            );
        }
        Err(e) => tracing::warn!("cleaning the domain: {e}"),
    }
}

/// A service's phase and restart count, to notice changes.
fn phase_code(s: &Supervised) -> (u8, u32) {
    let phase = match s.phase {
        Phase::Waiting { .. } => 0,
        Phase::Starting { .. } => 1,
        Phase::Up { .. } => 2,
        Phase::Done => 3,
    };
    (phase, s.restarts)
}

/// The supervision state as the `launcher/state` sample.
fn fill_state(services: &[Supervised], escalated: bool, out: &mut LauncherState) {
    out.count = services.len().min(SUPERVISED_CAPACITY) as u32;
    out.escalated = u8::from(escalated);
    for (slot, s) in out.services.iter_mut().zip(services) {
        let (phase, pid) = match &s.phase {
            Phase::Waiting { .. } => (SupervisedPhase::Waiting, 0),
            Phase::Starting { child, .. } => (SupervisedPhase::Starting, child.id()),
            Phase::Up { child, .. } => (SupervisedPhase::Up, child.id()),
            Phase::Done => (SupervisedPhase::Done, 0),
        };
        *slot = agv_shared::msg::Supervised {
            pid,
            restarts: s.restarts,
            phase: phase.into(),
            critical: u8::from(s.spec.critical),
            last_exit_ns: s.last_exit_ns,
            ..agv_shared::msg::Supervised::named(&s.spec.name)
        };
    }
}

/// The broker and the vehicle's identity, checked, with `--broker`.
fn fleet_of(
    args: &LaunchArgs,
) -> Result<Option<(agv_fleet::broker::Broker, agv_fleet::identity::Identity)>, Failure> {
    let Some(url) = &args.broker else {
        return Ok(None);
    };
    let broker = agv_fleet::broker::Broker::parse(url).map_err(exit::config)?;
    let identity = agv_fleet::identity::Identity::new(
        &args.interface_name,
        args.manufacturer.as_deref().unwrap_or_default(),
        args.serial_number.as_deref().unwrap_or_default(),
    )
    .map_err(exit::config)?;
    Ok(Some((broker, identity)))
}

/// Exit 0 when the world's report says the goal was reached without a
/// collision; the report's summary either way.
fn mission_outcome(end: End, report: &std::path::Path) -> Outcome {
    let text = std::fs::read_to_string(report).map_err(|e| {
        exit::runtime(anyhow::anyhow!(
            "reading the report {}: {e}",
            report.display()
        ))
    })?;
    let r: agv_sim::judge::Report = serde_json::from_str(&text)
        .map_err(|e| exit::runtime(anyhow::anyhow!("the report {}: {e}", report.display())))?;
    // A closed stdout (a pipe whose reader left) must not turn the
    // outcome into a panic.
    let _ = writeln!(
        std::io::stdout(),
        "{} [report: {}]",
        r.summary(),
        report.display()
    );
    if end == End::Arrived && r.reached_goal && !r.collided {
        Ok(())
    } else {
        Err(Failure::Runtime(anyhow::anyhow!(
            "mission ended {end:?}: goal {}, {}",
            if r.reached_goal {
                "reached"
            } else {
                "not reached"
            },
            if r.collided {
                "collided"
            } else {
                "no collision"
            }
        )))
    }
}

fn kill_and_reap(mut child: Child) {
    signal_group(child.id(), libc::SIGKILL);
    let _ = child.kill();
    let _ = child.wait();
}

fn handle_stop(
    s: &mut Supervised,
    domain: &Domain,
    how: Stopped,
    now: Instant,
    started: Instant,
    escalated: &mut Option<String>,
) -> Phase {
    // Whatever it held in shared memory goes before anything restarts.
    let cleaned = cleanup_dead_nodes(domain);
    let decision = s
        .tracker
        .on_stopped(now.duration_since(started).as_secs_f64(), how);
    tracing::warn!(service = %s.spec.name, ?how, ?decision, dead_nodes_cleaned = cleaned.cleaned, "service stopped");
    match decision {
        Decision::Restart { after } => {
            s.restarts += 1;
            Phase::Waiting {
                not_before: now + after,
            }
        }
        Decision::LeaveStopped => Phase::Done,
        Decision::Escalate { .. } => {
            if s.spec.critical {
                *escalated = Some(s.spec.name.clone());
            }
            Phase::Done
        }
    }
}

/// Asks the wheel loop to latch its shutdown stop.
fn latch_shutdown(stop: &mut Publisher<StopRequest>) {
    let _ = stop.publish(
        StopRequest {
            requester_pid: std::process::id(),
            action: StopAction::Latch.into(),
            source: StopSource::Shutdown.into(),
            ..StopRequest::default()
        },
        MonotonicClock.now(),
    );
}

fn shutdown(
    services: &mut [Supervised],
    stop: &mut Publisher<StopRequest>,
    wheels: &Subscriber<agv_shared::msg::WheelState>,
    timeout: Duration,
) {
    // 1. The vehicle first: the stop is latched (again, in case the wheel
    // loop missed it) until standstill, bounded.
    let deadline = Instant::now() + timeout;
    while Instant::now() < deadline {
        latch_shutdown(stop);
        let still = wheels
            .poll_latest()
            .ok()
            .flatten()
            .is_none_or(|w| w.wheel_radps.iter().all(|v| v.abs() < STANDSTILL_RADPS));
        if still {
            break;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    // 2. Services in reverse start order: SIGTERM, then SIGKILL.
    for s in services.iter_mut().rev() {
        let phase = std::mem::replace(&mut s.phase, Phase::Done);
        let (Phase::Starting { mut child, .. } | Phase::Up { mut child, .. }) = phase else {
            continue;
        };
        signal_group(child.id(), libc::SIGTERM);
        let until = Instant::now() + timeout;
        loop {
            if child.try_wait().ok().flatten().is_some() {
                break;
            }
            if Instant::now() > until {
                tracing::warn!(service = %s.spec.name, "did not stop in time: SIGKILL");
                kill_and_reap(child);
                break;
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        tracing::info!(service = %s.spec.name, restarts = s.restarts, "stopped");
    }
}
