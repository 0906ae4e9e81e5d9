//! `agv status`: which services of the domain are alive, from their
//! heartbeats (pid, state, heartbeat age, counters), and from the
//! launcher's `launcher/state` what it supervises: restarts per service,
//! and the services that should run but do not beat (waiting, starting,
//! given up). The launcher beats too, as `launcher`.
use crate::args::{Common, StatusArgs};
use crate::context::Context;
use crate::exit::{self, Outcome};
use agv_shared::clock::MonotonicClock;
use agv_shared::msg::{
    Heartbeat, LATCH_OPERATOR, LATCH_SHUTDOWN, LauncherState, ServiceState, Supervised,
    SupervisedPhase, WheelState,
};
use agv_shared::topics;
use agv_shared::transport::Subscriber;
use serde::Serialize;
use std::collections::BTreeMap;
use std::time::{Duration, Instant};

/// How long to listen: a few heartbeat periods.
const LISTEN: Duration = Duration::from_millis(350);

#[derive(Debug, Serialize)]
struct ServiceLine {
    name: String,
    pid: u32,
    state: String,
    /// None: no heartbeat heard.
    heartbeat_age_ms: Option<f64>,
    cycles: u64,
    errors: u64,
    /// None: not supervised by a launcher.
    restarts: Option<u32>,
    /// The launcher's phase for it.
    supervised: Option<String>,
}

/// Listens for heartbeats and prints one line per service.
pub fn run(common: &Common, args: &StatusArgs) -> Outcome {
    let ctx = Context::open_tool(common, "agv-status")?;
    let beats = Subscriber::polling(&ctx.node, &topics::HEARTBEAT).map_err(exit::runtime)?;
    let supervision =
        Subscriber::polling(&ctx.node, &topics::LAUNCHER_STATE).map_err(exit::runtime)?;
    let wheel_states =
        Subscriber::polling(&ctx.node, &topics::WHEELS_STATE).map_err(exit::runtime)?;
    let mut wheels: Option<WheelState> = None;
    let mut latest: BTreeMap<String, Heartbeat> = BTreeMap::new();
    let mut launcher: Option<LauncherState> = None;
    let until = Instant::now() + LISTEN;
    while Instant::now() < until {
        beats
            .drain(|b| {
                latest.insert(b.service_name(), *b);
            })
            .map_err(exit::runtime)?;
        if let Some(s) = supervision.poll_latest().map_err(exit::runtime)? {
            launcher = Some(s);
        }
        if let Some(w) = wheel_states.poll_latest().map_err(exit::runtime)? {
            wheels = Some(w);
        }
        if !ctx.keep_running(Duration::from_millis(10)) {
            break;
        }
    }
    let now = MonotonicClock::now_ns();
    let supervised: BTreeMap<String, Supervised> = launcher
        .iter()
        .flat_map(|l| l.services().iter().map(|s| (s.name(), *s)))
        .collect();
    let mut lines: Vec<ServiceLine> = latest
        .into_iter()
        .map(|(name, b)| {
            let entry = supervised.get(&name);
            ServiceLine {
                pid: b.pid,
                state: ServiceState::try_from(b.state)
                    .map_or("invalid".into(), |s| s.as_str().into()),
                heartbeat_age_ms: Some(now.saturating_sub(b.wall_ns) as f64 * 1e-6),
                cycles: b.cycles,
                errors: b.errors,
                restarts: entry.map(|e| e.restarts),
                supervised: entry.map(phase_name),
                name,
            }
        })
        .collect();
    // Supervised but silent: waiting for a dependency, restarting, or given up.
    for (name, entry) in &supervised {
        if !lines.iter().any(|l| &l.name == name) {
            lines.push(ServiceLine {
                name: name.clone(),
                pid: entry.pid,
                state: "down".into(),
                heartbeat_age_ms: None,
                cycles: 0,
                errors: 0,
                restarts: Some(entry.restarts),
                supervised: Some(phase_name(entry)),
            });
        }
    }
    lines.sort_by(|a, b| a.name.cmp(&b.name));
    if args.json {
        let (launcher_line, services): (Vec<_>, Vec<_>) =
            lines.into_iter().partition(|l| l.name == "launcher");
        let doc = serde_json::json!({
            "launcher": launcher_line.first().map(|l| serde_json::json!({
                "pid": l.pid,
                "state": l.state,
                "restarts": l.errors,
                "heartbeat_age_ms": l.heartbeat_age_ms,
                "escalated": launcher.map(|s| s.escalated != 0),
            })),
            "services": services,
            "wheels": wheels.as_ref().map(safety_json),
        });
        println!("{doc}");
    } else if lines.is_empty() {
        println!(
            "no heartbeats in domain {} (nothing running?)",
            ctx.domain.name()
        );
    } else {
        println!(
            "{:<16} {:>7} {:<9} {:>8} {:>10} {:>7} {:>8}",
            "SERVICE", "PID", "STATE", "AGE ms", "CYCLES", "ERRORS", "RESTARTS"
        );
        for l in &lines {
            let age = l
                .heartbeat_age_ms
                .map_or("-".to_owned(), |a| format!("{a:.0}"));
            let restarts = l.restarts.map_or("-".to_owned(), |r| r.to_string());
            println!(
                "{:<16} {:>7} {:<9} {:>8} {:>10} {:>7} {:>8}",
                l.name, l.pid, l.state, age, l.cycles, l.errors, restarts
            );
        }
        if let Some(w) = &wheels {
            let v = safety_json(w);
            println!(
                "wheels: stop reason {}, latched stops {}, real time {}",
                v["stop_reason"].as_str().unwrap_or("?"),
                v["latched"]
                    .as_array()
                    .filter(|a| !a.is_empty())
                    .map_or("none".to_owned(), |a| a
                        .iter()
                        .filter_map(|x| x.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")),
                if w.rt_degraded != 0 {
                    "DEGRADED (--allow-degraded-rt)"
                } else {
                    "as configured"
                }
            );
        }
    }
    Ok(())
}

/// The wheel loop's safety state for `agv status`.
fn safety_json(w: &WheelState) -> serde_json::Value {
    let mut latched = Vec::new();
    if w.latches & LATCH_OPERATOR != 0 {
        latched.push("operator");
    }
    if w.latches & LATCH_SHUTDOWN != 0 {
        latched.push("shutdown");
    }
    serde_json::json!({
        "stop_reason": w.stop_reason().map_or("invalid", |r| r.as_str()),
        "latched": latched,
        "rt_degraded": w.rt_degraded != 0,
        "motors_enabled": w.motors_enabled != 0,
    })
}

fn phase_name(entry: &Supervised) -> String {
    SupervisedPhase::try_from(entry.phase).map_or("invalid".into(), |p| p.as_str().into())
}
