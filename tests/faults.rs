//! Fault injection during a mission: the whole system runs as processes
//! (`launch/sim.toml`) on the thesis' transversal scenario, and each
//! service in turn is SIGKILLed (lms151, nav200, tracker, planner, the wheel
//! loop) or SIGSTOPped (planner) while the vehicle drives, the planner's
//! loss while the person is crossing. The world and the plant are the
//! environment and are not targets. Asserted: the service is detected and
//! restarted and publishes again; the vehicle slowed or stopped while it
//! was gone; the mission still reaches the goal without a collision;
//! nothing is left behind. A second test kills a critical service past its
//! restart limit: the launcher stops the vehicle and the system, exit 2.
//!
//! The test reads the domain itself (heartbeats, `launcher/state`, the
//! service's output topic) through its own iceoryx2 node, polling every
//! millisecond, so the times it prints are measured, not guessed.
use crate::util::harness::{TestDomain, WATCHDOG, free_port};
use agv_shared::msg::{
    DriveCommand, Heartbeat, LauncherState, NavPose, ScanFrame, StopReason, TrackList, WheelState,
};
use agv_shared::topics;
use agv_shared::transport::Subscriber;
use agv_sim::judge::Report;
use std::collections::HashMap;
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// A mission under test: the launcher, the test's view of the domain.
struct Mission {
    domain: TestDomain,
    /// The launcher's stdout, kept open (a dropped reader is a broken pipe
    /// for everything that prints).
    _output: crate::util::harness::Spawned,
    dir: PathBuf,
    report: PathBuf,
    launcher: u32,
    node: iceoryx2::prelude::Node<iceoryx2::prelude::ipc::Service>,
    beats: Subscriber<Heartbeat>,
    state: Subscriber<LauncherState>,
    pids: HashMap<String, u32>,
    sim_s: f64,
}

impl Mission {
    /// Launches `scenario` with `launch/sim.toml` on this test's own port
    /// and pty link, `edit` applied to the file's text.
    fn start(name: &str, scenario: &str, edit: impl Fn(String) -> String) -> Self {
        let root = env!("CARGO_MANIFEST_DIR");
        let mut domain = TestDomain::new(name);
        let dir = std::env::temp_dir().join(format!("agv-{}", domain.name));
        std::fs::create_dir_all(&dir).unwrap();
        let text = std::fs::read_to_string(format!("{root}/launch/sim.toml"))
            .unwrap()
            .replace("127.0.0.1:2111", &format!("127.0.0.1:{}", free_port()))
            .replace("/tmp/agv-nav200", dir.join("nav200").to_str().unwrap());
        let file = dir.join("sim.toml");
        std::fs::write(&file, edit(text)).unwrap();
        let report = dir.join("report.json");
        let scenario = format!("{root}/tests/scenarios/{scenario}.toml");
        let output = domain.spawn(&[
            "launch",
            file.to_str().unwrap(),
            "--scenario",
            &scenario,
            "--report",
            report.to_str().unwrap(),
        ]);
        let launcher = output.pid;
        let node = domain.domain.node("fault-test").expect("test node");
        let beats = Subscriber::polling(&node, &topics::HEARTBEAT).unwrap();
        let state = Subscriber::polling(&node, &topics::LAUNCHER_STATE).unwrap();
        Self {
            domain,
            _output: output,
            dir,
            report,
            launcher,
            node,
            beats,
            state,
            pids: HashMap::new(),
            sim_s: 0.0,
        }
    }

    /// Takes in heartbeats: every service's latest pid, the simulated time
    /// (the plant's beats are stamped with it).
    fn poll(&mut self) {
        let (pids, sim_s) = (&mut self.pids, &mut self.sim_s);
        self.beats
            .drain(|b| {
                let name = b.service_name();
                if name == "plant" {
                    *sim_s = sim_s.max(b.header.stamp_ns as f64 * 1e-9);
                }
                pids.insert(name, b.pid);
            })
            .unwrap();
    }

    /// Polls every millisecond until `done`, bounded.
    fn until(&mut self, what: &str, limit: Duration, mut done: impl FnMut(&mut Self) -> bool) {
        let deadline = Instant::now() + limit;
        loop {
            self.poll();
            if done(self) {
                return;
            }
            assert!(Instant::now() < deadline, "{what} within {limit:?}");
            std::thread::sleep(Duration::from_millis(1));
        }
    }

    fn wait_for_sim_time(&mut self, t_s: f64) {
        self.until(
            &format!("simulated time {t_s} s"),
            Duration::from_secs(120),
            |m| m.sim_s >= t_s,
        );
    }

    fn pid(&mut self, service: &str) -> u32 {
        self.until(&format!("{service} beating"), WATCHDOG, |m| {
            m.pids.contains_key(service)
        });
        self.pids[service]
    }

    fn entry(&self, service: &str) -> Option<agv_shared::msg::Supervised> {
        self.state
            .latest()
            .and_then(|s| s.services().iter().find(|e| e.name() == service).copied())
    }

    /// Waits for the launcher to finish; its exit code.
    fn finish(mut self) -> (Option<i32>, Option<Report>) {
        let status = self
            .domain
            .wait_for_exit_within(self.launcher, Duration::from_secs(150));
        let report = std::fs::read_to_string(&self.report)
            .ok()
            .and_then(|t| serde_json::from_str(&t).ok());
        drop(self.beats);
        drop(self.state);
        drop(self.node);
        let leftovers = self.domain.leftovers();
        assert!(leftovers.is_empty(), "left in /dev/shm: {leftovers:?}");
        for (name, pid) in &self.pids {
            // SAFETY: signal 0 only checks for existence.
            let alive = unsafe { libc::kill(*pid as i32, 0) == 0 };
            assert!(!alive, "{name} (pid {pid}) outlived the launcher");
        }
        let _ = std::fs::remove_dir_all(&self.dir);
        (status.code(), report)
    }
}

/// What a fault cost: from the signal to the launcher noticing, to the new
/// process's first heartbeat, to its first sample on its output topic.
#[derive(Debug)]
struct Recovery {
    killed_at_sim_s: f64,
    detected: Duration,
    restarted: Duration,
    first_sample: Duration,
}

/// SIGKILLs (or SIGSTOPs) `service` now and follows its recovery;
/// `fresh` says whether its output topic has a sample from the new process.
fn inject(
    m: &mut Mission,
    service: &str,
    signal: i32,
    mut fresh: impl FnMut(&Mission, u32) -> bool,
) -> Recovery {
    let old = m.pid(service);
    m.until("launcher state", WATCHDOG, |m| {
        let _ = m.state.poll_latest();
        m.entry(service).is_some()
    });
    let killed_at_sim_s = m.sim_s;
    let t0 = Instant::now();
    let t0_ns = agv_shared::clock::MonotonicClock::now_ns();
    // SAFETY: kill(2) on a pid the launcher supervises (its child).
    assert_eq!(unsafe { libc::kill(old as i32, signal) }, 0);
    let mut detected = None;
    let mut restarted = None;
    let mut first_sample = None;
    m.until(
        &format!("{service} back after signal {signal}"),
        WATCHDOG,
        |m| {
            let _ = m.state.poll_latest();
            // The launcher's own stamp of when it noticed.
            if let Some(e) = m.entry(service)
                && detected.is_none()
                && e.last_exit_ns > t0_ns
            {
                detected = Some(Duration::from_nanos(e.last_exit_ns - t0_ns));
            }
            let new = m.pids.get(service).copied().filter(|&p| p != old);
            if restarted.is_none() && new.is_some() {
                restarted = Some(t0.elapsed());
            }
            if let Some(pid) = new
                && first_sample.is_none()
                && fresh(m, pid)
            {
                first_sample = Some(t0.elapsed());
            }
            detected.is_some() && restarted.is_some() && first_sample.is_some()
        },
    );
    let r = Recovery {
        killed_at_sim_s,
        detected: detected.unwrap_or_default(),
        restarted: restarted.unwrap_or_default(),
        first_sample: first_sample.unwrap_or_default(),
    };
    eprintln!("fault {service} (signal {signal}): {r:?}");
    // Noticed before it was back, and back long before anything timed out
    // (generous: the speed goals are measured, not asserted).
    assert!(r.detected <= r.restarted, "{service}: {r:?}");
    assert!(r.restarted < Duration::from_secs(5), "{service}: {r:?}");
    r
}

/// A sample newer than `since` on `topic`.
fn sample_after<T: agv_shared::msg::Sample>(sub: &Subscriber<T>, since: &mut u64) -> bool {
    let mut newer = false;
    let _ = sub.drain(|s| {
        newer |= s.header().stamp_ns > *since;
    });
    newer
}

/// The slowest the vehicle went in `from..to` s of the run.
fn slowest(report: &Report, from: f64, to: f64) -> f64 {
    report
        .trajectory
        .iter()
        .filter(|p| p[0] >= from && p[0] <= to)
        .map(|p| p[4])
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn every_service_killed_in_turn_during_a_mission_and_the_goal_is_still_reached() {
    let mut m = Mission::start("faults", "thesis-transversal", |t| t);
    let scans = Subscriber::polling(&m.node, &topics::SCAN_FRONT).unwrap();
    let navs = Subscriber::polling(&m.node, &topics::POSE_NAV).unwrap();
    let tracks = Subscriber::polling(&m.node, &topics::TRACKS).unwrap();
    let commands = Subscriber::polling(&m.node, &topics::DRIVE_COMMAND).unwrap();
    let wheels = Subscriber::polling(&m.node, &topics::WHEELS_STATE).unwrap();
    let mut faults = Vec::new();

    m.wait_for_sim_time(20.0);
    let mut since = (m.sim_s * 1e9) as u64;
    faults.push((
        "lms151",
        inject(&mut m, "lms151", libc::SIGKILL, |_, _| {
            sample_after::<ScanFrame>(&scans, &mut since)
        }),
    ));

    m.wait_for_sim_time(40.0);
    let mut since = (m.sim_s * 1e9) as u64;
    faults.push((
        "nav200",
        inject(&mut m, "nav200", libc::SIGKILL, |_, _| {
            sample_after::<NavPose>(&navs, &mut since)
        }),
    ));

    m.wait_for_sim_time(60.0);
    let mut since = (m.sim_s * 1e9) as u64;
    faults.push((
        "tracker",
        inject(&mut m, "tracker", libc::SIGKILL, |_, _| {
            sample_after::<TrackList>(&tracks, &mut since)
        }),
    ));

    // The person crosses the path ahead between about 80 s and 100 s.
    m.wait_for_sim_time(85.0);
    let _ = wheels.drain(|_| {});
    let mut since = (m.sim_s * 1e9) as u64;
    let planner_killed = Instant::now();
    let mut wheels_stopped: Option<Duration> = None;
    faults.push((
        "planner",
        inject(&mut m, "planner", libc::SIGKILL, |_, _| {
            let _ = wheels.drain(|w| {
                if wheels_stopped.is_none() && w.stop_reason() == Ok(StopReason::StaleCommand) {
                    wheels_stopped = Some(planner_killed.elapsed());
                }
            });
            sample_after::<DriveCommand>(&commands, &mut since)
        }),
    ));
    eprintln!("planner lost -> wheel loop stopping for a stale command after {wheels_stopped:?}");
    assert!(
        wheels_stopped.is_some(),
        "the wheel loop stopped without a planner"
    );

    m.wait_for_sim_time(115.0);
    let mut since = (m.sim_s * 1e9) as u64;
    faults.push((
        "wheels",
        inject(&mut m, "wheels", libc::SIGKILL, |_, _| {
            sample_after::<WheelState>(&wheels, &mut since)
        }),
    ));

    m.wait_for_sim_time(135.0);
    let mut since = (m.sim_s * 1e9) as u64;
    faults.push((
        "planner stopped",
        inject(&mut m, "planner", libc::SIGSTOP, |_, _| {
            sample_after::<DriveCommand>(&commands, &mut since)
        }),
    ));

    drop((scans, navs, tracks, commands, wheels));
    let (code, report) = m.finish();
    let report = report.expect("the world wrote its report");
    assert_eq!(code, Some(0), "{}", report.summary());
    assert!(
        report.reached_goal && !report.collided,
        "{}",
        report.summary()
    );
    assert!(report.min_clearance_m >= 0.2, "{}", report.summary());
    for (what, r) in &faults {
        // The loss of scans, tracks, commands or motor commands shows as a
        // stop. A NAV-200 back within the planner's 1 s NAV deadline is
        // bridged by odometry without slowing down (by design: longer gaps
        // slow the vehicle to 0.1 m/s).
        if *what == "nav200" {
            assert!(r.first_sample.as_secs_f64() * 5.0 < 1.0, "{what}: {r:?}");
            continue;
        }
        let v = slowest(&report, r.killed_at_sim_s, r.killed_at_sim_s + 5.0);
        assert!(v < 0.2, "{what}: still {v:.2} m/s after the kill: {r:?}");
    }
}

#[test]
fn a_critical_service_killed_past_its_limit_stops_the_system() {
    // The planner critical with two restarts allowed in a minute.
    let mut m = Mission::start("faults-limit", "launch-short", |t| {
        assert!(
            t.contains("restart = \"always\"\n"),
            "sim.toml changed: adapt the edit"
        );
        t.replace(
            "run = [\"planner\", \"--scenario\", \"{scenario}\"]\nafter = [\"tracker\"]\nrestart = \"always\"",
            "run = [\"planner\", \"--scenario\", \"{scenario}\"]\nafter = [\"tracker\"]\nrestart = \"always\"\ncritical = true\nmax_restarts = 2\nrestart_window_s = 60",
        )
    });
    m.wait_for_sim_time(15.0);
    for _ in 0..2 {
        inject(&mut m, "planner", libc::SIGKILL, |_, _| true);
    }
    let last = m.pid("planner");
    // SAFETY: kill(2) on the launcher's child.
    assert_eq!(unsafe { libc::kill(last as i32, libc::SIGKILL) }, 0);
    let (code, report) = m.finish();
    assert_eq!(code, Some(2), "escalation is a runtime fault");
    let report = report.expect("the world wrote its report on the way down");
    assert!(!report.collided, "{}", report.summary());
    let end = report.trajectory.last().expect("trajectory");
    assert!(end[4].abs() < 0.05, "stopped at the end: {end:?}");
}
