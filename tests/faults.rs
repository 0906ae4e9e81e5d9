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
use crate::util::harness::{TestDomain, WATCHDOG};
use agv_shared::msg::{
    DriveCommand, DriveMode, Heartbeat, LauncherState, MissionState, StopReason, WheelState,
};
use agv_shared::topics;
use agv_shared::transport::Subscriber;
use agv_sim::judge::Report;
use std::collections::HashMap;
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// A mission under test: the launcher, the test's view of the domain.
pub(crate) struct Mission {
    _alone: std::sync::MutexGuard<'static, ()>,
    pub(crate) domain: TestDomain,
    /// The launcher's stdout, kept open (a dropped reader is a broken pipe
    /// for everything that prints).
    _output: crate::util::harness::Spawned,
    dir: PathBuf,
    report: PathBuf,
    pub(crate) launcher: u32,
    pub(crate) node: iceoryx2::prelude::Node<iceoryx2::prelude::ipc::Service>,
    beats: Subscriber<Heartbeat>,
    state: Subscriber<LauncherState>,
    wheel_states: Subscriber<WheelState>,
    commands: Subscriber<DriveCommand>,
    pids: HashMap<String, u32>,
    pub(crate) sim_s: f64,
    /// Safety reactions seen: (simulated time s, what).
    reactions: Vec<(f64, &'static str)>,
}

impl Mission {
    /// Launches `scenario` with `launch/sim.toml` on this test's own port
    /// and pty link, `edit` applied to the file's text.
    pub(crate) fn start(name: &str, scenario: &str, edit: impl Fn(String) -> String) -> Self {
        Self::start_with(name, scenario, edit, &[])
    }

    /// [`Self::start`] with more arguments for `agv launch`.
    pub(crate) fn start_with(
        name: &str,
        scenario: &str,
        edit: impl Fn(String) -> String,
        extra: &[&str],
    ) -> Self {
        let alone = crate::util::harness::one_mission_at_a_time();
        let root = env!("CARGO_MANIFEST_DIR");
        let mut domain = TestDomain::new(name);
        let dir = std::env::temp_dir().join(format!("agv-{}", domain.name));
        std::fs::create_dir_all(&dir).unwrap();
        let file = crate::private_launch::private_sim_launch(&dir, edit);
        let report = dir.join("report.json");
        let scenario = format!("{root}/tests/scenarios/{scenario}.toml");
        let mut args = vec![
            "launch",
            file.to_str().unwrap(),
            "--scenario",
            &scenario,
            "--report",
            report.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        let output = domain.spawn(&args);
        let launcher = output.pid;
        let node = domain.domain.node("fault-test").expect("test node");
        let beats = Subscriber::polling(&node, &topics::HEARTBEAT).unwrap();
        let state = Subscriber::polling(&node, &topics::LAUNCHER_STATE).unwrap();
        let wheel_states = Subscriber::polling(&node, &topics::WHEELS_STATE).unwrap();
        let commands = Subscriber::polling(&node, &topics::DRIVE_COMMAND).unwrap();
        Self {
            _alone: alone,
            domain,
            _output: output,
            dir,
            report,
            launcher,
            node,
            beats,
            state,
            wheel_states,
            commands,
            pids: HashMap::new(),
            sim_s: 0.0,
            reactions: Vec::new(),
        }
    }

    /// Takes in heartbeats: every service's latest pid, the simulated time
    /// (the plant's beats are stamped with it).
    pub(crate) fn poll(&mut self) {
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
        let reactions = &mut self.reactions;
        self.wheel_states
            .drain(|w| {
                let what = match w.stop_reason() {
                    Ok(StopReason::StaleScan) => "wheel loop: stale scan",
                    Ok(StopReason::StaleCommand) => "wheel loop: stale command",
                    _ => return,
                };
                reactions.push((w.header.stamp_ns as f64 * 1e-9, what));
            })
            .unwrap();
        self.commands
            .drain(|c| {
                let at = c.header.stamp_ns as f64 * 1e-9;
                if c.mode() == DriveMode::Stop && c.mission() == MissionState::Waiting {
                    reactions.push((at, "planner: hold"));
                } else if c.mode() == DriveMode::Drive && c.speed_mps <= 0.1 + 1e-6 {
                    reactions.push((at, "planner: slow"));
                }
            })
            .unwrap();
    }

    /// Whether `what` was seen between `from` and `to` s.
    fn reacted(&self, what: &str, from: f64, to: f64) -> bool {
        self.reactions
            .iter()
            .any(|(t, w)| *w == what && *t >= from && *t <= to)
    }

    /// Polls every millisecond until `done`, bounded.
    pub(crate) fn until(
        &mut self,
        what: &str,
        limit: Duration,
        mut done: impl FnMut(&mut Self) -> bool,
    ) {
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

    pub(crate) fn wait_for_sim_time(&mut self, t_s: f64) {
        self.until(
            &format!("simulated time {t_s} s"),
            Duration::from_secs(120),
            |m| m.sim_s >= t_s,
        );
    }

    pub(crate) fn pid(&mut self, service: &str) -> u32 {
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

    /// Waits for the launcher to finish; asserts exit 0 with the goal
    /// reached and no collision; the report.
    pub(crate) fn finish_at_goal(self) -> Report {
        let (code, report) = self.finish();
        let report = report.expect("the world wrote its report");
        assert_eq!(code, Some(0), "{}", report.summary());
        assert!(
            report.reached_goal && !report.collided,
            "{}",
            report.summary()
        );
        report
    }

    /// Waits for the launcher to finish; its exit code.
    pub(crate) fn finish(mut self) -> (Option<i32>, Option<Report>) {
        let status = self
            .domain
            .wait_for_exit_within(self.launcher, Duration::from_secs(150));
        let report = std::fs::read_to_string(&self.report)
            .ok()
            .and_then(|t| serde_json::from_str(&t).ok());
        drop(self.beats);
        drop(self.state);
        drop(self.wheel_states);
        drop(self.commands);
        drop(self.node);
        // The launcher leaves the shared memory alone while this test's node
        // is alive (it never pulls memory from under a live process); the
        // test, last out, cleans without force: that fails if any process
        // of the system still lives.
        let clean = self.domain.run(&["clean"]);
        assert!(clean.status.success(), "agv clean: {}", clean.stderr);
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
/// process's first heartbeat, to its first sample on its output topic; and
/// how long (simulated) its output topic was silent.
#[derive(Debug)]
struct Recovery {
    killed_at_sim_s: f64,
    detected: Duration,
    restarted: Duration,
    first_sample: Duration,
    silent_sim_s: f64,
}

impl Recovery {
    /// Every step in order, all bounded.
    fn check(&self, service: &str) {
        assert!(self.detected <= self.restarted, "{service}: {self:?}");
        assert!(self.restarted <= self.first_sample, "{service}: {self:?}");
        assert!(
            self.first_sample < Duration::from_secs(5),
            "{service}: {self:?}"
        );
    }
}

/// SIGKILLs (or SIGSTOPs) `service` now and follows its recovery;
/// `newest` drains the service's output topic and gives the newest stamp
/// (simulated ns) it saw.
fn inject(
    m: &mut Mission,
    service: &str,
    signal: i32,
    mut newest: impl FnMut() -> Option<u64>,
) -> Recovery {
    let old = m.pid(service);
    m.until("launcher state", WATCHDOG, |m| {
        let _ = m.state.poll_latest();
        m.entry(service).is_some()
    });
    let mut last_before = 0;
    m.until(&format!("{service} publishing"), WATCHDOG, |_| {
        newest().inspect(|&t| last_before = t).is_some()
    });
    let killed_at_sim_s = m.sim_s;
    let t0 = Instant::now();
    let t0_ns = agv_shared::clock::MonotonicClock::now_ns();
    // SAFETY: kill(2) on a pid the launcher supervises (its child).
    assert_eq!(unsafe { libc::kill(old as i32, signal) }, 0);
    // What was already on its way before the signal landed.
    if let Some(t) = newest() {
        last_before = last_before.max(t);
    }
    let mut detected = None;
    let mut restarted = None;
    let mut first_sample: Option<(Duration, u64)> = None;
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
            let stamp = newest();
            if new.is_some()
                && first_sample.is_none()
                && let Some(t) = stamp.filter(|&t| t > last_before)
            {
                first_sample = Some((t0.elapsed(), t));
            }
            detected.is_some() && restarted.is_some() && first_sample.is_some()
        },
    );
    let (first, first_stamp) = first_sample.unwrap_or_default();
    let r = Recovery {
        killed_at_sim_s,
        detected: detected.unwrap_or_default(),
        restarted: restarted.unwrap_or_default(),
        first_sample: first,
        silent_sim_s: first_stamp.saturating_sub(last_before) as f64 * 1e-9,
    };
    // Let the reactions to the gap arrive.
    let until = Instant::now() + Duration::from_millis(300);
    m.until("settling", WATCHDOG, |_| Instant::now() >= until);
    eprintln!("fault {service} (signal {signal}): {r:?}");
    // Noticed before it was back, and back long before anything timed out
    // (generous: the speed goals are measured, not asserted).
    r.check(service);
    r
}

/// The newest stamp `sub` delivers now, if any.
fn newest_stamp<T: agv_shared::msg::Sample>(sub: &Subscriber<T>) -> Option<u64> {
    let mut newest = None;
    let _ = sub.drain(|s| newest = Some(s.header().stamp_ns));
    newest
}

/// Asserts that a silence longer than `deadline_s` drew one of `reactions`.
fn assert_reacted(m: &Mission, what: &str, r: &Recovery, deadline_s: f64, reactions: &[&str]) {
    let from = r.killed_at_sim_s - 0.5;
    let to = r.killed_at_sim_s + r.silent_sim_s + 1.0;
    let seen: Vec<&&str> = reactions
        .iter()
        .filter(|w| m.reacted(w, from, to))
        .collect();
    eprintln!(
        "{what}: silent {:.2} s (deadline {deadline_s} s), reactions seen: {seen:?}",
        r.silent_sim_s
    );
    if r.silent_sim_s > deadline_s + 0.1 {
        assert!(
            !seen.is_empty(),
            "{what} silent {:.2} s but none of {reactions:?}: {r:?}",
            r.silent_sim_s
        );
    }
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

/// One target killed (or stopped) `at_s` into the short mission: detected,
/// answered by its consumers within `deadline_s`, restarted, and the goal
/// still reached. One test per target, so one failure hides no other.
fn one_fault<T: agv_shared::msg::Sample>(
    name: &str,
    topic: &'static agv_shared::topics::Topic<T>,
    target: &str,
    signal: i32,
    deadline_s: f64,
    reactions: &[&str],
) -> (Recovery, Report) {
    let mut m = Mission::start(name, "launch-short", |t| t);
    let sub = Subscriber::polling(&m.node, topic).unwrap();
    m.wait_for_sim_time(15.0);
    let r = inject(&mut m, target, signal, || newest_stamp::<T>(&sub));
    assert_reacted(&m, target, &r, deadline_s, reactions);
    drop(sub);
    let report = m.finish_at_goal();
    assert!(report.min_clearance_m >= 0.2, "{}", report.summary());
    (r, report)
}

#[test]
fn a_killed_lms151_driver_stops_the_vehicle_on_a_stale_scan_and_comes_back() {
    one_fault(
        "fault-lms",
        &topics::SCAN_FRONT,
        "lms151",
        libc::SIGKILL,
        0.2,
        &["wheel loop: stale scan"],
    );
}

#[test]
fn a_killed_nav200_driver_slows_the_vehicle_to_dead_reckoning_and_comes_back() {
    one_fault(
        "fault-nav",
        &topics::POSE_NAV,
        "nav200",
        libc::SIGKILL,
        1.0,
        &["planner: slow"],
    );
}

#[test]
fn a_killed_tracker_makes_the_planner_hold_and_comes_back() {
    // The planner holds; if it had not cycled yet, its last command
    // expires first and the wheel loop stops on it.
    one_fault(
        "fault-tracker",
        &topics::TRACKS,
        "tracker",
        libc::SIGKILL,
        0.5,
        &["planner: hold", "wheel loop: stale command"],
    );
}

#[test]
fn a_stopped_planner_is_killed_as_hung_and_its_commands_expire() {
    one_fault(
        "fault-planner-stop",
        &topics::DRIVE_COMMAND,
        "planner",
        libc::SIGSTOP,
        0.3,
        &["wheel loop: stale command"],
    );
}

#[test]
fn a_killed_wheel_loop_leaves_the_motors_at_0_v_until_it_is_back() {
    let (r, report) = one_fault(
        "fault-wheels",
        &topics::WHEELS_STATE,
        "wheels",
        libc::SIGKILL,
        f64::INFINITY,
        &[],
    );
    // Without its wheel loop the plant gets no motor commands and applies
    // 0 V: the vehicle loses speed until the new loop takes over.
    let at_kill = slowest(&report, r.killed_at_sim_s - 0.2, r.killed_at_sim_s);
    let after = slowest(
        &report,
        r.killed_at_sim_s,
        r.killed_at_sim_s + r.silent_sim_s + 0.5,
    );
    eprintln!("wheels: {at_kill:.3} m/s at the kill, {after:.3} m/s at the slowest after");
    assert!(
        after < at_kill - 0.02,
        "no loss of speed without the wheel loop"
    );
}

/// The planner killed while the thesis' person crosses the path ahead
/// (between about 80 s and 100 s): the wheel loop stops on the stale
/// command, the new planner resumes, no collision.
#[test]
fn a_planner_killed_while_a_person_crosses_leaves_the_vehicle_safe() {
    let mut m = Mission::start("fault-planner", "thesis-transversal", |t| t);
    let commands = Subscriber::polling(&m.node, &topics::DRIVE_COMMAND).unwrap();
    m.wait_for_sim_time(85.0);
    let r = inject(&mut m, "planner", libc::SIGKILL, || {
        newest_stamp::<DriveCommand>(&commands)
    });
    assert_reacted(&m, "planner", &r, 0.3, &["wheel loop: stale command"]);
    drop(commands);
    let report = m.finish_at_goal();
    assert!(report.min_clearance_m >= 0.2, "{}", report.summary());
}

#[test]
fn a_critical_service_killed_past_its_limit_stops_the_system() {
    // The planner critical with two restarts allowed in a minute.
    let mut m = Mission::start("faults-limit", "launch-short", |t| {
        assert!(
            t.contains("after = [\"tracker\"]\nrestart = \"always\""),
            "sim.toml changed: adapt the edit"
        );
        t.replace(
            "after = [\"tracker\"]\nrestart = \"always\"",
            "after = [\"tracker\"]\nrestart = \"always\"\ncritical = true\nmax_restarts = 2\nrestart_window_s = 60",
        )
    });
    m.wait_for_sim_time(15.0);
    let commands = Subscriber::polling(&m.node, &topics::DRIVE_COMMAND).unwrap();
    for _ in 0..2 {
        inject(&mut m, "planner", libc::SIGKILL, || {
            newest_stamp::<DriveCommand>(&commands)
        });
    }
    drop(commands);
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
