use crate::util::*;
use agv_shared::msg::Heartbeat;
use std::collections::HashMap;
use std::time::{Duration, Instant};

/// Heartbeat deadlines are 1 s here, not the 300 ms of launch/sim.toml, so
/// that a busy CI machine running tests in parallel cannot fake a hang.
const LAUNCH: &str = r#"
[launch]
clock = "sim"
time_scale = 5.0
shutdown_timeout_ms = 2000

[[service]]
name = "plant"
run = ["plant", "--time-scale", "5"]
restart = "always"

[[service]]
name = "wheels"
run = ["wheels", "--no-mlock"]
after = ["plant"]
restart = "always"
backoff_ms = 10
heartbeat_timeout_ms = 1000

[[service]]
name = "scan-pattern"
run = ["scan-pattern", "--uniform-range", "10"]
after = ["plant"]
restart = "on-failure"
backoff_ms = 10
max_restarts = 2
restart_window_s = 60
heartbeat_timeout_ms = 1000
critical = true
"#;

/// Reads heartbeats until `service` beats from a pid other than `not`;
/// returns that pid and how long it took.
fn wait_for_beat(beats: &Spawned, service: &str, not: Option<u32>) -> (u32, Duration) {
    let started = Instant::now();
    loop {
        let b: Heartbeat = serde_json::from_str(&beats.next_line()).expect("heartbeat");
        if b.service_name() == service && Some(b.pid) != not {
            return (b.pid, started.elapsed());
        }
        assert!(started.elapsed() < WATCHDOG, "{service} never beat (again)");
    }
}

fn alive(pid: u32) -> bool {
    // SAFETY: signal 0 only checks for existence.
    unsafe { libc::kill(pid as i32, 0) == 0 }
}

/// The launcher starts the services in order, restarts a SIGKILLed wheel
/// loop, finds a SIGSTOPped service by its missing heartbeat, kills and
/// restarts it, and shuts the whole system down (exit 2) when a critical
/// service is killed past its restart limit, leaving no process and no
/// shared memory behind.
#[test]
fn launcher_restarts_dead_and_hung_services_and_escalates_past_the_limit() {
    let mut sut = TestDomain::new("launcher");
    let file = std::env::temp_dir().join(format!("{}.launch.toml", sut.name));
    std::fs::write(&file, LAUNCH).expect("launch file");
    let launcher = sut.spawn(&["launch", &file.to_string_lossy()]);
    let beats = sut.spawn(&["echo", "heartbeat", "--json"]);
    let mut pids: HashMap<&str, u32> = HashMap::new();
    for name in ["plant", "wheels", "scan-pattern"] {
        pids.insert(name, wait_for_beat(&beats, name, None).0);
    }

    // SIGKILL the wheel loop: a new one beats soon after.
    let wheels = pids["wheels"];
    unsafe { libc::kill(wheels as i32, libc::SIGKILL) };
    let (new_wheels, back_after) = wait_for_beat(&beats, "wheels", Some(wheels));
    assert_ne!(new_wheels, wheels);
    eprintln!("wheels back {back_after:?} after SIGKILL");
    // `agv status --json` shows the new pid and the launcher's restart.
    let status = sut.run(&["status", "--json"]);
    let doc: serde_json::Value = serde_json::from_str(status.stdout.trim()).expect("status json");
    let listed = doc["services"].as_array().expect("services");
    assert!(
        listed
            .iter()
            .any(|s| s["name"] == "wheels" && s["pid"] == new_wheels),
        "{doc}"
    );
    assert!(
        doc["launcher"]["restarts"].as_u64().expect("restarts") >= 1,
        "{doc}"
    );
    // Per service, from the launcher's own state: the wheel loop came back
    // once, the plant never left.
    let entry = |name: &str| {
        listed
            .iter()
            .find(|s| s["name"] == name)
            .unwrap_or_else(|| panic!("{name} listed: {doc}"))
            .clone()
    };
    assert_eq!(entry("wheels")["restarts"], 1, "{doc}");
    assert_eq!(entry("wheels")["supervised"], "up", "{doc}");
    assert_eq!(entry("plant")["restarts"], 0, "{doc}");

    // SIGSTOP the scan pattern: found hung, killed, restarted.
    let pattern = pids["scan-pattern"];
    unsafe { libc::kill(pattern as i32, libc::SIGSTOP) };
    let (new_pattern, hung_after) = wait_for_beat(&beats, "scan-pattern", Some(pattern));
    assert!(
        !alive(pattern)
            || std::fs::read_to_string(format!("/proc/{pattern}/stat"))
                .map_or(true, |s| s.contains(") Z"))
    );
    eprintln!("scan-pattern back {hung_after:?} after SIGSTOP");

    // The hang used one of its two restarts; a SIGKILL uses the other, and
    // the next death is one too many.
    unsafe { libc::kill(new_pattern as i32, libc::SIGKILL) };
    let (last_pattern, _) = wait_for_beat(&beats, "scan-pattern", Some(new_pattern));
    unsafe { libc::kill(last_pattern as i32, libc::SIGKILL) };
    let status = sut.wait_for_exit(launcher.pid);
    assert_eq!(status.code(), Some(2), "escalation exits non-zero");
    std::thread::sleep(Duration::from_millis(200));
    for pid in [pids["plant"], new_wheels] {
        assert!(!alive(pid), "pid {pid} outlived the launcher");
    }
    let _ = std::fs::remove_file(&file);
}

/// SIGTERM to the launcher: the vehicle is commanded to stop, the services
/// stop in reverse order, the launcher exits 0 and the domain's shared
/// memory is gone.
#[test]
fn sigterm_stops_everything_and_cleans_the_domain() {
    let mut sut = TestDomain::new("launcher-term");
    let file = std::env::temp_dir().join(format!("{}.launch.toml", sut.name));
    std::fs::write(&file, LAUNCH).expect("launch file");
    let launcher = sut.spawn(&["launch", &file.to_string_lossy()]);
    let beats = sut.spawn(&["echo", "heartbeat", "--json"]);
    let mut pids = Vec::new();
    for name in ["plant", "wheels", "scan-pattern"] {
        pids.push(wait_for_beat(&beats, name, None).0);
    }
    let status = sut.signal_and_reap(launcher.pid, libc::SIGTERM);
    assert!(status.success(), "{status:?}");
    for pid in pids {
        assert!(!alive(pid), "pid {pid} outlived the launcher");
    }
    let beats_pid = beats.pid;
    sut.signal_and_reap(beats_pid, libc::SIGKILL);
    let _ = sut.run(&["clean"]);
    assert_eq!(sut.leftovers(), Vec::<std::path::PathBuf>::new());
    let _ = std::fs::remove_file(&file);
}

/// Under systemd (`Type=notify`): READY=1 once every service is up, STATUS=
/// lines, WATCHDOG=1 at half the watchdog period, STOPPING=1 on SIGTERM.
#[test]
fn systemd_hears_ready_status_watchdog_and_stopping() {
    use std::os::unix::net::UnixDatagram;
    let mut sut = TestDomain::new("launcher-sd");
    let file = std::env::temp_dir().join(format!("{}.launch.toml", sut.name));
    std::fs::write(&file, LAUNCH).expect("launch file");
    let socket_path = std::env::temp_dir().join(format!("{}.notify", sut.name));
    let _ = std::fs::remove_file(&socket_path);
    let socket = UnixDatagram::bind(&socket_path).expect("notify socket");
    socket.set_read_timeout(Some(WATCHDOG)).unwrap();
    let launcher = sut.spawn_with_env(
        &["launch", &file.to_string_lossy()],
        &[
            ("NOTIFY_SOCKET", socket_path.to_str().unwrap()),
            ("WATCHDOG_USEC", "400000"),
        ],
    );
    let mut messages: Vec<String> = Vec::new();
    let mut buf = [0u8; 512];
    let started = Instant::now();
    let mut watchdogs_after_ready = 0;
    while watchdogs_after_ready < 3 {
        let n = socket
            .recv(&mut buf)
            .expect("a notification within the watchdog");
        let text = String::from_utf8_lossy(&buf[..n]).into_owned();
        if messages.iter().any(|m| m.starts_with("READY=1")) && text == "WATCHDOG=1" {
            watchdogs_after_ready += 1;
        }
        messages.push(text);
        assert!(started.elapsed() < WATCHDOG, "{messages:?}");
    }
    let ready = messages
        .iter()
        .find(|m| m.starts_with("READY=1"))
        .expect("READY=1");
    assert!(ready.contains("STATUS=3/3 services up"), "{ready}");
    assert!(
        messages.iter().any(|m| m.starts_with("STATUS=")),
        "{messages:?}"
    );
    let status = sut.signal_and_reap(launcher.pid, libc::SIGTERM);
    assert!(status.success(), "{status:?}");
    let mut stopping = false;
    socket
        .set_read_timeout(Some(Duration::from_millis(200)))
        .unwrap();
    while let Ok(n) = socket.recv(&mut buf) {
        stopping |= String::from_utf8_lossy(&buf[..n]).starts_with("STOPPING=1");
    }
    assert!(stopping, "STOPPING=1 on SIGTERM");
    let _ = std::fs::remove_file(&socket_path);
    let _ = std::fs::remove_file(&file);
}

/// A dependency that fails for good before its dependant ever started
/// ends the launch (exit 2) naming both, instead of waiting forever.
#[test]
fn a_dependency_that_never_comes_up_ends_the_launch() {
    let sut = TestDomain::new("launcher-stranded");
    let file = std::env::temp_dir().join(format!("{}.launch.toml", sut.name));
    std::fs::write(
        &file,
        r#"
[launch]
clock = "wall"
shutdown_timeout_ms = 1000

# Its arguments parse (the launcher checks that before starting anything);
# it fails when it runs: the scenario file is not there.
[[service]]
name = "world"
run = ["world", "--scenario", "/nonexistent/agv-scenario.toml"]
restart = "never"

[[service]]
name = "scan-pattern"
run = ["scan-pattern"]
after = ["world"]
"#,
    )
    .expect("launch file");
    let out = sut.run_within(
        &["launch", &file.to_string_lossy()],
        Duration::from_secs(30),
    );
    assert_eq!(out.status.code(), Some(2), "{}", out.stderr);
    assert!(
        out.stderr
            .contains("scan-pattern cannot start: world stopped for good"),
        "{}",
        out.stderr
    );
    assert_eq!(sut.leftovers(), Vec::<std::path::PathBuf>::new());
    let _ = std::fs::remove_file(&file);
}
