//! `agv status`: which services of the domain are alive, from their
//! heartbeats (pid, state, heartbeat age, counters). The launcher beats too
//! (as `launcher`; its error counter is the number of restarts it made).
use crate::cli::{Common, StatusArgs};
use crate::context::Context;
use crate::exit::{self, Outcome};
use agv_shared::clock::MonotonicClock;
use agv_shared::msg::{Heartbeat, ServiceState};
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
    heartbeat_age_ms: f64,
    cycles: u64,
    errors: u64,
}

/// Listens for heartbeats and prints one line per service.
pub fn run(common: &Common, args: &StatusArgs) -> Outcome {
    let ctx = Context::open(common, "agv-status")?;
    let beats = Subscriber::polling(&ctx.node, &topics::HEARTBEAT).map_err(exit::runtime)?;
    let mut latest: BTreeMap<String, Heartbeat> = BTreeMap::new();
    let until = Instant::now() + LISTEN;
    while Instant::now() < until {
        beats
            .drain(|b| {
                latest.insert(b.service_name(), *b);
            })
            .map_err(exit::runtime)?;
        if ctx.node.wait(Duration::from_millis(10)).is_err() {
            break;
        }
    }
    let now = MonotonicClock::now_ns();
    let lines: Vec<ServiceLine> = latest
        .into_iter()
        .map(|(name, b)| ServiceLine {
            name,
            pid: b.pid,
            state: ServiceState::try_from(b.state).map_or("invalid".into(), |s| s.as_str().into()),
            heartbeat_age_ms: now.saturating_sub(b.wall_ns) as f64 * 1e-6,
            cycles: b.cycles,
            errors: b.errors,
        })
        .collect();
    if args.json {
        let (launcher, services): (Vec<_>, Vec<_>) =
            lines.into_iter().partition(|l| l.name == "launcher");
        let doc = serde_json::json!({
            "launcher": launcher.first().map(|l| serde_json::json!({"pid": l.pid, "state": l.state, "restarts": l.errors, "heartbeat_age_ms": l.heartbeat_age_ms})),
            "services": services,
        });
        println!("{doc}");
    } else if lines.is_empty() {
        println!(
            "no heartbeats in domain {} (nothing running?)",
            ctx.domain.name()
        );
    } else {
        println!(
            "{:<16} {:>7} {:<9} {:>8} {:>10} {:>7}",
            "SERVICE", "PID", "STATE", "AGE ms", "CYCLES", "ERRORS"
        );
        for l in &lines {
            println!(
                "{:<16} {:>7} {:<9} {:>8.0} {:>10} {:>7}",
                l.name, l.pid, l.state, l.heartbeat_age_ms, l.cycles, l.errors
            );
        }
    }
    Ok(())
}
