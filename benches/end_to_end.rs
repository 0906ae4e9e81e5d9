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
//! Then from drive command to motor command: the wheel loop polls drive
//! commands in its 1 kHz cycle and names the one it follows in every
//! motor command (`command_stamp_ns`); the latency is from receiving a
//! drive command to receiving the first motor command that follows it.
//! Watching motor commands means one more listener the wheel loop
//! notifies every cycle, so that is a run of its own (`launch-short` in
//! real time), not mixed into the scan-to-command one.
//!
//! Not criterion: criterion repeats a closure, and a running system is not
//! one. Run: `cargo bench --bench end_to_end` (thesis longitudinal and
//! static and `launch-short` at 4x, about 11 000 scans, 2.5 minutes, then
//! `launch-short` in real time, 1 minute, then four CPU placements on
//! thesis static, 4 minutes); `-- --quick` for `launch-short` at 4x only
//! (about 1 200 scans, 15 s each).
#![allow(clippy::expect_used, clippy::panic, clippy::unwrap_used)]

#[path = "links/mod.rs"]
mod links;
#[path = "../tests/util/private_launch.rs"]
mod private_launch;

use agv_shared::clock::MonotonicClock;
use agv_shared::domain::Domain;
use agv_shared::msg::{CommandOrigin, DriveCommand, MotorCommand, ScanFrame, inputs};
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

/// What to measure while the system runs.
#[derive(Clone, Copy, PartialEq)]
enum Watch {
    /// Scan to drive command.
    ScanToCommand,
    /// Drive command to motor command.
    CommandToMotor,
}

/// Where the services run: (service, CPU) pairs for the launch file, the
/// rest left to the scheduler.
type Placement = &'static [(&'static str, usize)];

/// The launch file's own placement (the wheel loop on CPU 1).
const AS_LAUNCHED: Placement = &[("wheels", 1)];

/// `launch/sim.toml`'s text with `placement` instead of its own `cpu` keys.
fn placed(text: String, placement: Placement) -> String {
    let mut out = String::new();
    for line in text.lines().filter(|l| !l.starts_with("cpu = ")) {
        out.push_str(line);
        out.push('\n');
        for (service, cpu) in placement {
            if line == format!("name = \"{service}\"") {
                out.push_str(&format!("cpu = {cpu}\n"));
            }
        }
    }
    out
}

/// Runs `scenario` through `agv launch` with `placement` and returns the
/// latencies of `watch`, ns.
fn pipeline(scenario: &str, time_scale: &str, watch: Watch, placement: Placement) -> Vec<u64> {
    let root = env!("CARGO_MANIFEST_DIR");
    let domain = format!("e2e{}", std::process::id());
    let dir = std::env::temp_dir().join(format!("agv-e2e-{domain}"));
    std::fs::create_dir_all(&dir).unwrap();
    let launch_file = private_launch::private_sim_launch(&dir, |t| placed(t, placement));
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
    let motor = (watch == Watch::CommandToMotor)
        .then(|| Subscriber::new(&node, &topics::MOTOR_COMMAND).unwrap());
    let mut scan_received = Received::default();
    let mut command_received = Received::default();
    let mut latencies = Vec::new();
    let mut watched: Vec<(&dyn Input, Option<Duration>)> = vec![(&scans, None), (&commands, None)];
    if let Some(m) = &motor {
        watched.push((m, None));
    }
    let _ = wait_loop(&watched, Some(Duration::from_millis(100)), |_| {
        let now = MonotonicClock::now_ns();
        let _ = scans.drain(|s| scan_received.note(s.header.stamp_ns, now));
        let _ = commands.drain(|c: &DriveCommand| {
            command_received.note(c.header.stamp_ns, now);
            if watch == Watch::ScanToCommand
                && c.origin() == CommandOrigin::Planner
                && c.inputs & inputs::SCAN != 0
                && let Some(t) = scan_received.first_answer(c.source_stamp_ns)
            {
                latencies.push(now.saturating_sub(t));
            }
        });
        if let Some(m) = &motor {
            let _ = m.drain(|c: &MotorCommand| {
                if let Some(t) = command_received.first_answer(c.command_stamp_ns) {
                    latencies.push(now.saturating_sub(t));
                }
            });
        }
        match child.try_wait() {
            Ok(Some(_)) => ControlFlow::Break(()),
            _ => ControlFlow::Continue(()),
        }
    });
    let status = child.wait().unwrap();
    drop(watched);
    drop((scans, commands, motor, node));
    let _ = domain_handle.clean(true);
    let _ = std::fs::remove_dir_all(&dir);
    assert!(status.success(), "agv launch on {scenario}: {status}");
    latencies
}

/// When this observer received the recent samples of a topic, by stamp,
/// and which of them something downstream has answered already.
#[derive(Default)]
struct Received {
    at: HashMap<u64, u64>,
    order: VecDeque<u64>,
    answered: HashSet<u64>,
}

impl Received {
    fn note(&mut self, stamp: u64, now: u64) {
        self.at.insert(stamp, now);
        self.order.push_back(stamp);
        if self.order.len() > 500
            && let Some(old) = self.order.pop_front()
        {
            self.at.remove(&old);
            self.answered.remove(&old);
        }
    }

    /// When the sample stamped `stamp` was received, the first time an
    /// answer to it is seen.
    fn first_answer(&mut self, stamp: u64) -> Option<u64> {
        let t = *self.at.get(&stamp)?;
        self.answered.insert(stamp).then_some(t)
    }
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
        &["thesis-longitudinal", "thesis-static", "launch-short"]
    };
    let mut hop = floor(if quick { 2000 } else { 10_000 });
    let [h50, h99, hmax] = summary(&mut hop);
    let mut all = Vec::new();
    for s in scenarios {
        let mut l = pipeline(s, "4", Watch::ScanToCommand, AS_LAUNCHED);
        eprintln!("{s}: {} scans answered", l.len());
        all.append(&mut l);
    }
    let mut motor = pipeline(
        "launch-short",
        if quick { "4" } else { "1" },
        Watch::CommandToMotor,
        AS_LAUNCHED,
    );
    eprintln!("launch-short: {} drive commands followed", motor.len());
    let n = all.len();
    let [p50, p99, max] = summary(&mut all);
    let motor_n = motor.len();
    let [m50, m99, mmax] = summary(&mut motor);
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
    println!(
        "| drive command -> wheel loop (1 kHz poll) -> motor command, {motor_n} commands, \
         launch-short at {}x | {m50:.0} | {m99:.0} | {mmax:.0} |",
        if quick { 4 } else { 1 }
    );
    placements(if quick {
        "launch-short"
    } else {
        "thesis-static"
    });
}

/// Scan to drive command under different CPU placements set in the launch
/// file: the same-vCPU wake-ups are several times cheaper on this VM than
/// cross-vCPU ones, and the pipeline is two wake-ups per scan.
fn placements(scenario: &str) {
    const RUNS: [(&str, Placement); 4] = [
        ("none pinned", &[]),
        ("as launched: wheel loop on CPU 1", AS_LAUNCHED),
        (
            "pipeline (world, lms151, tracker, planner) on CPU 0, control (plant, wheels, nav200) on CPU 1",
            &[
                ("world", 0),
                ("lms151", 0),
                ("tracker", 0),
                ("planner", 0),
                ("plant", 1),
                ("wheels", 1),
                ("nav200", 1),
            ],
        ),
        (
            "every hop across: lms151 on 0, tracker on 1, planner on 0",
            &[("lms151", 0), ("tracker", 1), ("planner", 0), ("wheels", 1)],
        ),
    ];
    println!("scan -> drive command by CPU placement ({scenario}, time-scale 4):");
    println!("| placement | scans | p50 (us) | p99 (us) | max (us) |");
    println!("|---|---|---|---|---|");
    for (name, placement) in RUNS {
        let mut l = pipeline(scenario, "4", Watch::ScanToCommand, placement);
        let n = l.len();
        let [p50, p99, max] = summary(&mut l);
        println!("| {name} | {n} | {p50:.0} | {p99:.0} | {max:.0} |");
    }
}
