//! A private domain per test (like iceoryx2's `Test` fixture): children are
//! started from the real `agv` binary with `--domain`, killed on drop, and
//! the domain's shared memory is removed on drop. A watchdog (every read has
//! a timeout) keeps a broken test from hanging the suite.
#![allow(dead_code)]

use agv_shared::domain::Domain;
use std::io::{BufRead, BufReader};
use std::path::PathBuf;
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc::{Receiver, RecvTimeoutError, channel};
use std::time::{Duration, Instant};

/// Generous: CI machines are small and busy; a healthy run takes far less.
pub const WATCHDOG: Duration = Duration::from_secs(30);

pub fn agv_bin() -> &'static str {
    env!("CARGO_BIN_EXE_agv")
}

/// A domain private to one test.
pub struct TestDomain {
    pub name: String,
    pub domain: Domain,
    children: Vec<Child>,
}

impl TestDomain {
    pub fn new(test: &str) -> Self {
        static COUNTER: AtomicUsize = AtomicUsize::new(0);
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let mut name = format!("t{}-{n}-{test}", std::process::id());
        name.truncate(agv_shared::domain::MAX_DOMAIN_LEN);
        let domain = Domain::new(&name).expect("test domain name is valid");
        Self {
            name,
            domain,
            children: Vec::new(),
        }
    }

    /// `agv --domain <this> <args>`, not yet started.
    pub fn command(&self, args: &[&str]) -> Command {
        let mut cmd = Command::new(agv_bin());
        cmd.arg("--domain")
            .arg(&self.name)
            .args(args)
            .env_remove("AGV_DOMAIN")
            .env("RUST_LOG", "warn")
            .stdin(Stdio::null());
        cmd
    }

    /// Runs `agv <args>` to completion (bounded by the watchdog).
    pub fn run(&self, args: &[&str]) -> Finished {
        self.run_within(args, WATCHDOG)
    }

    /// Runs `agv <args>` to completion, bounded by `limit`: for whole
    /// missions, which take longer than one tool call.
    pub fn run_within(&self, args: &[&str], limit: Duration) -> Finished {
        let mut child = self
            .command(args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("spawn agv");
        let stdout = child.stdout.take().expect("stdout");
        let stderr = child.stderr.take().expect("stderr");
        let out = std::thread::spawn(move || std::io::read_to_string(stdout).unwrap_or_default());
        let err = std::thread::spawn(move || std::io::read_to_string(stderr).unwrap_or_default());
        let status = reap_within(child, &format!("agv {args:?}"), limit);
        Finished {
            status,
            stdout: out.join().unwrap_or_default(),
            stderr: err.join().unwrap_or_default(),
        }
    }

    /// Starts `agv <args>` in the background; its stdout lines arrive on the
    /// returned receiver. Killed when the domain is dropped.
    pub fn spawn(&mut self, args: &[&str]) -> Spawned {
        self.spawn_with_env(args, &[])
    }

    /// Like [`TestDomain::spawn`], under `wrapper` (a program that runs
    /// the command it is given, e.g. `prlimit --fsize=N`).
    pub fn spawn_under(&mut self, wrapper: &[&str], args: &[&str]) -> Spawned {
        let inner = self.command(args);
        let mut command = Command::new(wrapper[0]);
        command
            .args(&wrapper[1..])
            .arg(inner.get_program())
            .args(inner.get_args())
            .env_remove("AGV_DOMAIN")
            .env("RUST_LOG", "warn")
            .stdin(Stdio::null());
        self.spawn_command(command)
    }

    /// Like [`TestDomain::spawn`], with extra environment variables.
    pub fn spawn_with_env(&mut self, args: &[&str], env: &[(&str, &str)]) -> Spawned {
        let mut command = self.command(args);
        for (k, v) in env {
            command.env(k, v);
        }
        self.spawn_command(command)
    }

    fn spawn_command(&mut self, mut command: Command) -> Spawned {
        let mut child = command
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .expect("spawn agv");
        let stdout = child.stdout.take().expect("stdout");
        let (tx, rx) = channel();
        std::thread::spawn(move || {
            for line in BufReader::new(stdout).lines() {
                let Ok(line) = line else { break };
                if tx.send(line).is_err() {
                    break;
                }
            }
        });
        let pid = child.id();
        self.children.push(child);
        Spawned { pid, lines: rx }
    }

    /// Sends `signal` to a child started with `spawn` and reaps it.
    pub fn signal_and_reap(&mut self, pid: u32, signal: i32) -> ExitStatus {
        let index = self
            .children
            .iter()
            .position(|c| c.id() == pid)
            .expect("a child of this domain");
        let child = self.children.remove(index);
        // SAFETY: kill(2) on our own child's pid; it is not reaped yet, so
        // the pid cannot have been reused.
        let rc = unsafe { libc::kill(pid as i32, signal) };
        assert_eq!(rc, 0, "kill({pid}, {signal})");
        reap_within_watchdog(child, &format!("pid {pid} after signal {signal}"))
    }

    /// Waits, bounded by `limit`, for a child started with `spawn` to exit.
    pub fn wait_for_exit_within(&mut self, pid: u32, limit: Duration) -> ExitStatus {
        let index = self
            .children
            .iter()
            .position(|c| c.id() == pid)
            .expect("a child of this domain");
        let child = self.children.remove(index);
        reap_within(child, &format!("pid {pid}"), limit)
    }

    /// Waits (bounded) for a child started with `spawn` to exit by itself.
    pub fn wait_for_exit(&mut self, pid: u32) -> ExitStatus {
        self.wait_for_exit_within(pid, WATCHDOG)
    }

    /// `agv echo TOPIC --json --count N`: exactly `count` samples, parsed.
    pub fn echo_json<T: serde::de::DeserializeOwned>(&self, topic: &str, count: usize) -> Vec<T> {
        let n = count.to_string();
        let done = self.run(&["echo", topic, "--json", "--count", &n, "--timeout", "20s"]);
        assert!(done.status.success(), "agv echo {topic}: {}", done.stderr);
        let samples: Vec<T> = done
            .stdout
            .lines()
            .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("{topic}: {e}: {l}")))
            .collect();
        assert_eq!(samples.len(), count, "samples from agv echo {topic}");
        samples
    }

    /// Reads heartbeats until `service` reports more than `errors` errors;
    /// panics with `what` after the watchdog.
    pub fn wait_for_errors_above(&self, service: &str, errors: u64, what: &str) {
        let deadline = Instant::now() + WATCHDOG;
        loop {
            let beats: Vec<agv_shared::msg::Heartbeat> = self.echo_json("heartbeat", 10);
            let counted = beats
                .iter()
                .any(|b| b.service_name() == service && b.errors > errors);
            if counted {
                return;
            }
            assert!(Instant::now() < deadline, "{what}");
        }
    }

    /// Everything of this domain in /dev/shm and the runtime directory.
    pub fn leftovers(&self) -> Vec<PathBuf> {
        self.domain.leftovers()
    }

    /// Polls `agv topics --json` until `topic` shows at least the given
    /// publishers and subscribers.
    pub fn wait_for_presence(&self, topic: &str, publishers: u64, subscribers: u64) {
        let deadline = Instant::now() + WATCHDOG;
        loop {
            let done = self.run(&["topics", "--json", "--all"]);
            assert!(done.status.success(), "agv topics failed: {}", done.stderr);
            let found = done.stdout.lines().any(|line| {
                let v: serde_json::Value = serde_json::from_str(line).expect("topics --json line");
                v["topic"] == topic
                    && v["publishers"].as_u64().unwrap_or(0) >= publishers
                    && v["subscribers"].as_u64().unwrap_or(0) >= subscribers
            });
            if found {
                return;
            }
            assert!(
                Instant::now() < deadline,
                "{topic} never had {publishers} publisher(s) and {subscribers} subscriber(s)"
            );
            std::thread::sleep(Duration::from_millis(50));
        }
    }
}

/// Waits for `child` to exit; kills it and panics (naming `what`) after the
/// watchdog.
fn reap_within_watchdog(child: Child, what: &str) -> ExitStatus {
    reap_within(child, what, WATCHDOG)
}

fn reap_within(mut child: Child, what: &str, limit: Duration) -> ExitStatus {
    let deadline = Instant::now() + limit;
    loop {
        if let Some(status) = child.try_wait().expect("wait") {
            return status;
        }
        if Instant::now() > deadline {
            let _ = child.kill();
            let _ = child.wait();
            panic!("{what} did not exit within {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// Whole missions (eight processes each, lock-stepped to a simulated clock)
/// run one at a time: two at once on a 2-core machine starve each other's
/// planners until their commands expire, and the vehicle stops where the
/// scenario does not expect it. Hold the guard for the mission.
pub fn one_mission_at_a_time() -> std::sync::MutexGuard<'static, ()> {
    static MISSIONS: std::sync::Mutex<()> = std::sync::Mutex::new(());
    // A panicking mission test poisons it; the next may still run.
    MISSIONS.lock().unwrap_or_else(|e| e.into_inner())
}

/// A loopback TCP port nobody uses right now (each test its own).
pub fn free_port() -> u16 {
    let listener = std::net::TcpListener::bind("127.0.0.1:0").expect("bind");
    listener.local_addr().expect("addr").port()
}

impl Drop for TestDomain {
    fn drop(&mut self) {
        for child in &mut self.children {
            let _ = child.kill();
            let _ = child.wait();
        }
        let _ = self.domain.clean(true);
    }
}

/// A finished `agv` run.
pub struct Finished {
    pub status: ExitStatus,
    pub stdout: String,
    pub stderr: String,
}

/// A background `agv` process.
pub struct Spawned {
    pub pid: u32,
    pub lines: Receiver<String>,
}

impl Spawned {
    /// The next stdout line, or a panic after the watchdog.
    pub fn next_line(&self) -> String {
        match self.lines.recv_timeout(WATCHDOG) {
            Ok(line) => line,
            Err(RecvTimeoutError::Timeout) => {
                panic!("no output from pid {} within {WATCHDOG:?}", self.pid)
            }
            Err(RecvTimeoutError::Disconnected) => panic!("pid {} closed its output", self.pid),
        }
    }
}
