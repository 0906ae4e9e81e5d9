//! Wheel-loop timing (issue #8): the real `agv run wheels` process beside
//! `agv run plant` on this machine's 2 vCPUs, its own wake-up lateness
//! histogram (published in `wheels/state`) over a run, idle and with both
//! cores loaded by busy threads, under SCHED_OTHER and SCHED_FIFO 80; and
//! `cyclictest -i 1000 -m` run the same way right after each, for the
//! timer floor of the machine. Not criterion: this measures a process over
//! a minute, not a closure.
//!
//! Run: `cargo bench --bench wheel_timing` (60 s per run, 8 runs: about 9
//! minutes); `-- --quick` for 10 s runs. SCHED_FIFO needs root or
//! CAP_SYS_NICE; cyclictest comes from Debian's rt-tests (skipped, and
//! said, when missing).
#![allow(clippy::expect_used, clippy::panic, clippy::unwrap_used)]

use agv_shared::domain::Domain;
use agv_shared::msg::{JITTER_BUCKET_BOUNDS_NS, JITTER_BUCKETS, WheelState};
use agv_shared::topics;
use agv_shared::transport::Subscriber;
use std::process::{Child, Command, Stdio};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

struct Row {
    run: String,
    p50: String,
    p99: String,
    max_us: f64,
    late: String,
}

/// Busy threads on every core until dropped.
struct Hog(Arc<AtomicBool>, Vec<std::thread::JoinHandle<()>>);

impl Hog {
    fn start(threads: usize) -> Self {
        let stop = Arc::new(AtomicBool::new(false));
        let handles = (0..threads)
            .map(|_| {
                let stop = Arc::clone(&stop);
                std::thread::spawn(move || {
                    let mut x = 0u64;
                    while !stop.load(Ordering::Relaxed) {
                        x = std::hint::black_box(
                            x.wrapping_mul(6364136223846793005).wrapping_add(1),
                        );
                    }
                })
            })
            .collect();
        Self(stop, handles)
    }
}

impl Drop for Hog {
    fn drop(&mut self) {
        self.0.store(true, Ordering::Relaxed);
        for h in self.1.drain(..) {
            let _ = h.join();
        }
    }
}

fn agv(domain: &str, args: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_agv"))
        .args(["--domain", domain])
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("agv")
}

fn stop(mut child: Child) {
    // SAFETY: signalling our own child.
    unsafe { libc::kill(child.id() as libc::pid_t, libc::SIGTERM) };
    let _ = child.wait();
}

/// The upper bound of the bucket holding quantile `q` of `histogram`.
fn quantile(histogram: &[u64; JITTER_BUCKETS], q: f64) -> String {
    let total: u64 = histogram.iter().sum();
    let mut seen = 0;
    for (count, bound) in histogram.iter().zip(JITTER_BUCKET_BOUNDS_NS) {
        seen += count;
        if seen as f64 >= q * total as f64 {
            return if bound == u64::MAX {
                "> 5 ms".to_owned()
            } else {
                format!("<= {} us", bound / 1000)
            };
        }
    }
    "-".to_owned()
}

fn wheels_run(seconds: u64, fifo: bool, loaded: bool) -> Row {
    let domain = format!("wt{}", std::process::id());
    let handle = Domain::new(&domain).unwrap();
    let _ = handle.clean(true);
    let plant = agv(&domain, &["run", "plant"]);
    let mut args = vec!["run", "wheels", "--no-protective-field"];
    if fifo {
        args.extend(["--rt-priority", "80"]);
    }
    let wheels = agv(&domain, &args);
    let node = handle.node("wheel-timing").unwrap();
    let states = Subscriber::polling(&node, &topics::WHEELS_STATE).unwrap();
    let latest = |wait: Duration| -> WheelState {
        let deadline = Instant::now() + wait;
        loop {
            if let Ok(Some(s)) = states.poll_latest() {
                return s;
            }
            assert!(Instant::now() < deadline, "no wheels/state");
            std::thread::sleep(Duration::from_millis(20));
        }
    };
    // Warm-up: connections, page faults, the first stale-command stop.
    std::thread::sleep(Duration::from_secs(2));
    let first = latest(Duration::from_secs(10));
    let hog = loaded.then(|| Hog::start(2));
    std::thread::sleep(Duration::from_secs(seconds));
    let last = latest(Duration::from_secs(1));
    drop(hog);
    stop(wheels);
    stop(plant);
    drop((states, node));
    let _ = handle.clean(true);
    let mut histogram = [0u64; JITTER_BUCKETS];
    for (h, (a, b)) in histogram
        .iter_mut()
        .zip(last.jitter_histogram.iter().zip(first.jitter_histogram))
    {
        *h = a - b;
    }
    Row {
        run: format!(
            "agv wheels, {}{}",
            if fifo { "SCHED_FIFO 80" } else { "SCHED_OTHER" },
            if loaded { ", both cores loaded" } else { "" }
        ),
        p50: quantile(&histogram, 0.5),
        p99: quantile(&histogram, 0.99),
        // The maximum is since start: warm-up included.
        max_us: last.jitter_max_ns as f64 / 1e3,
        late: format!(
            "{} overruns / {} cycles",
            last.overruns - first.overruns,
            last.cycles - first.cycles
        ),
    }
}

fn cyclictest_run(seconds: u64, fifo: bool, loaded: bool) -> Option<Row> {
    let mut command = Command::new("cyclictest");
    command.args(["-i", "1000", "-m", "-q", "-h", "10000", "-D"]);
    command.arg(format!("{seconds}s"));
    if fifo {
        command.args(["-p", "80"]);
    }
    let hog = loaded.then(|| Hog::start(2));
    let out = command.output().ok()?;
    drop(hog);
    if !out.status.success() {
        eprintln!(
            "cyclictest failed: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        return None;
    }
    // Histogram lines "000012 000345" (us, count); then "# Max Latencies: 00123".
    let text = String::from_utf8_lossy(&out.stdout);
    let mut counts: Vec<(u64, u64)> = Vec::new();
    let mut overflows = 0u64;
    let mut max = 0u64;
    for line in text.lines() {
        let fields: Vec<&str> = line.split_whitespace().collect();
        if let [us, n] = fields.as_slice()
            && let (Ok(us), Ok(n)) = (us.parse::<u64>(), n.parse::<u64>())
        {
            counts.push((us, n));
        } else if line.starts_with("# Histogram Overflows:") {
            overflows = fields.last().and_then(|v| v.parse().ok()).unwrap_or(0);
        } else if line.starts_with("# Max Latencies:") {
            max = fields.last().and_then(|v| v.parse().ok()).unwrap_or(0);
        }
    }
    let total: u64 = counts.iter().map(|c| c.1).sum::<u64>() + overflows;
    let at = |q: f64| {
        let mut seen = 0;
        for (us, n) in &counts {
            seen += n;
            if seen as f64 >= q * total as f64 {
                return format!("{us} us");
            }
        }
        "> 10 ms".to_owned()
    };
    let late: u64 = counts
        .iter()
        .filter(|c| c.0 > 1000)
        .map(|c| c.1)
        .sum::<u64>()
        + overflows;
    Some(Row {
        run: format!(
            "cyclictest, {}{}",
            if fifo { "SCHED_FIFO 80" } else { "SCHED_OTHER" },
            if loaded { ", both cores loaded" } else { "" }
        ),
        p50: at(0.5),
        p99: at(0.99),
        max_us: max as f64,
        late: format!("{late} > 1 ms / {total}"),
    })
}

fn main() {
    let quick = std::env::args().any(|a| a == "--quick");
    let seconds = if quick { 10 } else { 60 };
    let mut rows = Vec::new();
    for (fifo, loaded) in [(false, false), (true, false), (false, true), (true, true)] {
        rows.push(wheels_run(seconds, fifo, loaded));
        match cyclictest_run(seconds, fifo, loaded) {
            Some(r) => rows.push(r),
            None => eprintln!("cyclictest skipped (not installed? apt-get install rt-tests)"),
        }
    }
    println!("wake-up lateness, {seconds} s per run (agv: histogram bucket bounds):");
    println!("| run | p50 | p99 | max | late |");
    println!("|---|---|---|---|---|");
    for r in rows {
        println!(
            "| {} | {} | {} | {:.0} us | {} |",
            r.run, r.p50, r.p99, r.max_us, r.late
        );
    }
}
