//! End-to-end latency through the running system (issue #8): `agv launch`
//! drives thesis scenarios as eight processes in a private domain while this
//! process watches `scan/front` and `drive/command`, woken by iceoryx2
//! events like the services are. For every drive command of the planner,
//! the latency is the time from receiving the scan it names
//! (`source_stamp_ns`) to receiving the command: the LMS driver's scan
//! through the tracker and the planner, two hops and their computation.
//! Both receptions pay this observer's own wake-up, so it cancels to within
//! its jitter. Next to it, measured in the same run before the system
//! starts: the bare floor, an event-driven one-way hop of a scan sample
//! between two processes through the same transport helpers, doubled for
//! the pipeline's two hops.
//!
//! Not criterion: criterion repeats a closure, and a running system is not
//! one. Run: `cargo bench --bench end_to_end` (thesis longitudinal and
//! static at 4x, about 10 000 scans, 2 minutes); `-- --quick` for
//! `launch-short` only (about 1 200 scans, 15 s).
#![allow(clippy::expect_used, clippy::panic, clippy::unwrap_used)]

#[path = "links/mod.rs"]
mod links;
#[path = "../tests/util/private_launch.rs"]
mod private_launch;

use agv_shared::clock::MonotonicClock;
use agv_shared::domain::Domain;
use agv_shared::msg::{CommandOrigin, DriveCommand, ScanFrame, inputs};
use agv_shared::topics;
use agv_shared::transport::{Input, Subscriber, wait_loop};
use core::ops::ControlFlow;
use links::{Connection, Kind, Mode};
use std::collections::{HashMap, HashSet, VecDeque};
use std::process::{Command, Stdio};
use std::time::Duration;

/// p50, p99, max of `values`, µs.
fn summary(values: &mut [u64]) -> [f64; 3] {
    values.sort_unstable();
    let at = |q: f64| values[((values.len() - 1) as f64 * q).round() as usize] as f64 / 1e3;
    [at(0.5), at(0.99), at(1.0)]
}

fn floor(exchanges: usize) -> Vec<u64> {
    let mut link = Connection::<ScanFrame>::open(Kind::Helpers, Mode::Event);
    for _ in 0..200 {
        link.exchange();
    }
    (0..exchanges)
        .map(|_| link.exchange().1.as_nanos() as u64)
        .collect()
}

/// Runs `scenario` through `agv launch` and returns the scan-to-command
/// latencies, ns.
fn pipeline(scenario: &str, time_scale: &str) -> Vec<u64> {
    let root = env!("CARGO_MANIFEST_DIR");
    let domain = format!("e2e{}", std::process::id());
    let dir = std::env::temp_dir().join(format!("agv-e2e-{domain}"));
    std::fs::create_dir_all(&dir).unwrap();
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let launch_file = private_launch::private_sim_launch(&dir, port, |t| t);
    let mut child = Command::new(env!("CARGO_BIN_EXE_agv"))
        .args(["--domain", &domain, "launch"])
        .arg(&launch_file)
        .args([
            "--scenario",
            &format!("{root}/tests/scenarios/{scenario}.toml"),
        ])
        .args(["--time-scale", time_scale, "--report"])
        .arg(dir.join("report.json"))
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("agv launch");

    let domain_handle = Domain::new(&domain).unwrap();
    let node = domain_handle.node("e2e-observer").unwrap();
    let scans = Subscriber::new(&node, &topics::SCAN_FRONT).unwrap();
    let commands = Subscriber::new(&node, &topics::DRIVE_COMMAND).unwrap();
    let mut seen: HashMap<u64, u64> = HashMap::new();
    let mut order: VecDeque<u64> = VecDeque::new();
    let mut answered: HashSet<u64> = HashSet::new();
    let mut latencies = Vec::new();
    let _ = wait_loop(
        &[
            (&scans as &dyn Input, None),
            (&commands as &dyn Input, None),
        ],
        Some(Duration::from_millis(100)),
        |_| {
            let now = MonotonicClock::now_ns();
            let _ = scans.drain(|s| {
                seen.insert(s.header.stamp_ns, now);
                order.push_back(s.header.stamp_ns);
                if order.len() > 500
                    && let Some(old) = order.pop_front()
                {
                    seen.remove(&old);
                    answered.remove(&old);
                }
            });
            let _ = commands.drain(|c: &DriveCommand| {
                let source = c.source_stamp_ns;
                if c.origin() == CommandOrigin::Planner
                    && c.inputs & inputs::SCAN != 0
                    && answered.insert(source)
                    && let Some(t) = seen.get(&source)
                {
                    latencies.push(now.saturating_sub(*t));
                }
            });
            match child.try_wait() {
                Ok(Some(_)) => ControlFlow::Break(()),
                _ => ControlFlow::Continue(()),
            }
        },
    );
    let status = child.wait().unwrap();
    drop((scans, commands, node));
    let _ = domain_handle.clean(true);
    let _ = std::fs::remove_dir_all(&dir);
    assert!(status.success(), "agv launch on {scenario}: {status}");
    latencies
}

fn main() {
    if let Ok(spec) = std::env::var("AGV_BENCH_PEER") {
        links::peer::run(&spec);
        return;
    }
    let quick = std::env::args().any(|a| a == "--quick");
    // `cargo bench` passes --bench; anything else is a filter we ignore.
    let scenarios: &[&str] = if quick {
        &["launch-short"]
    } else {
        &["thesis-longitudinal", "thesis-static"]
    };
    let mut hop = floor(if quick { 2000 } else { 10_000 });
    let [h50, h99, hmax] = summary(&mut hop);
    let mut all = Vec::new();
    for s in scenarios {
        let mut l = pipeline(s, "4");
        eprintln!("{s}: {} scans answered", l.len());
        all.append(&mut l);
    }
    let n = all.len();
    let [p50, p99, max] = summary(&mut all);
    println!(
        "end to end, {n} scans ({}), time-scale 4:",
        scenarios.join(", ")
    );
    println!("| path | p50 (us) | p99 (us) | max (us) |");
    println!("|---|---|---|---|");
    println!(
        "| scan (LMS driver) -> tracker -> planner -> drive command | {p50:.0} | {p99:.0} | {max:.0} |"
    );
    println!(
        "| floor: one event-driven hop, scan sample, 2 processes | {h50:.0} | {h99:.0} | {hmax:.0} |"
    );
    println!(
        "| floor x 2 hops | {:.0} | {:.0} | - |",
        2.0 * h50,
        2.0 * h99
    );
    println!("p50 ratio to the two-hop floor: {:.2}", p50 / (2.0 * h50));
}
