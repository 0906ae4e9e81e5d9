//! Fail-safe behaviour of real processes under bad input and misuse (issue
//! #14): a user's file at the NAV link, a second launcher, a domain
//! directory others can write, read-only tools leaving nothing behind, a
//! real-time set-up that fails, the launcher's end-of-run clean beside a
//! live process, the systemd unit's hardening.
use crate::util::*;
use std::os::unix::fs::PermissionsExt;
use std::path::PathBuf;
use std::time::{Duration, Instant};

fn scenario(name: &str) -> String {
    format!("{}/tests/scenarios/{name}.toml", env!("CARGO_MANIFEST_DIR"))
}

fn scratch(sut: &TestDomain, what: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("agv-safety-{}-{what}", sut.name));
    std::fs::create_dir_all(&dir).expect("scratch dir");
    dir
}

#[test]
fn a_users_file_at_the_nav_link_is_refused_and_kept() {
    let sut = TestDomain::new("navlink-file");
    let dir = scratch(&sut, "navlink");
    let precious = dir.join("thesis-notes.txt");
    std::fs::write(&precious, "do not delete").unwrap();
    let out = sut.run(&[
        "run",
        "world",
        "--scenario",
        &scenario("launch-short"),
        "--lms-listen",
        "127.0.0.1:0",
        "--nav-link",
        precious.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1), "{}", out.stderr);
    assert!(out.stderr.contains("thesis-notes.txt"), "{}", out.stderr);
    assert_eq!(std::fs::read_to_string(&precious).unwrap(), "do not delete");
    assert!(sut.leftovers().is_empty(), "{:?}", sut.leftovers());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A launch of one scan-pattern service on the wall clock, until SIGINT.
fn idle_launch_file(sut: &TestDomain) -> PathBuf {
    let file = scratch(sut, "launch").join("idle.toml");
    std::fs::write(
        &file,
        "[launch]\nclock = \"wall\"\nshutdown_timeout_ms = 1000\n\n[[service]]\nname = \"scan-pattern\"\nrun = [\"scan-pattern\", \"--rate-hz\", \"10\"]\n",
    )
    .unwrap();
    file
}

#[test]
fn a_second_launcher_in_a_running_domain_is_refused_and_the_first_keeps_running() {
    let mut sut = TestDomain::new("launch-twice");
    let file = idle_launch_file(&sut);
    let first = sut.spawn(&["launch", file.to_str().unwrap()]);
    sut.wait_for_presence("scan/front", 1, 0);
    let second = sut.run(&["launch", file.to_str().unwrap()]);
    assert_eq!(second.status.code(), Some(1), "{}", second.stderr);
    assert!(
        second
            .stderr
            .contains(&format!("running launcher (pid {})", first.pid)),
        "{}",
        second.stderr
    );
    // The first system is untouched: its scanner still publishes.
    let scans = sut.run(&["echo", "scan/front", "--count", "2", "--timeout", "5s"]);
    assert!(scans.status.success(), "{}", scans.stderr);
    assert!(sut.signal_and_reap(first.pid, libc::SIGINT).success());
    assert!(sut.leftovers().is_empty(), "{:?}", sut.leftovers());
    let _ = std::fs::remove_dir_all(file.parent().unwrap());
}

#[test]
fn the_launchers_clean_leaves_the_memory_of_a_live_process_alone() {
    let mut sut = TestDomain::new("launch-clean");
    let file = idle_launch_file(&sut);
    let launcher = sut.spawn(&["launch", file.to_str().unwrap()]);
    sut.wait_for_presence("scan/front", 1, 0);
    let watcher = sut.spawn(&["echo", "heartbeat", "--json"]);
    watcher.next_line();
    assert!(sut.signal_and_reap(launcher.pid, libc::SIGINT).success());
    // The watcher's node and the topics it holds are still there.
    assert!(!sut.leftovers().is_empty(), "the launcher pulled them away");
    let clean = sut.run(&["clean"]);
    assert_eq!(
        clean.status.code(),
        Some(1),
        "refused while in use: {}",
        clean.stderr
    );
    sut.signal_and_reap(watcher.pid, libc::SIGTERM);
    let clean = sut.run(&["clean"]);
    assert!(clean.status.success(), "{}", clean.stderr);
    assert!(sut.leftovers().is_empty(), "{:?}", sut.leftovers());
    let _ = std::fs::remove_dir_all(file.parent().unwrap());
}

#[test]
fn a_domain_directory_others_may_write_is_refused() {
    let sut = TestDomain::new("domain-open");
    let root = sut.domain.root_dir().to_owned();
    std::fs::create_dir(&root).unwrap();
    std::fs::set_permissions(&root, std::fs::Permissions::from_mode(0o777)).unwrap();
    let out = sut.run(&["run", "scan-pattern", "--count", "1"]);
    assert_eq!(out.status.code(), Some(1), "{}", out.stderr);
    assert!(
        out.stderr.contains(&root.display().to_string()),
        "{}",
        out.stderr
    );
    assert!(out.stderr.contains("777"), "{}", out.stderr);
    let launch = sut.run(&["launch", "--scenario", &scenario("launch-short")]);
    assert_eq!(launch.status.code(), Some(1), "{}", launch.stderr);
    assert!(launch.stderr.contains("777"), "{}", launch.stderr);
    // Owned by someone else (only root can set that up).
    // SAFETY: geteuid cannot fail.
    if unsafe { libc::geteuid() } == 0 {
        std::fs::set_permissions(&root, std::fs::Permissions::from_mode(0o700)).unwrap();
        std::os::unix::fs::chown(&root, Some(65534), Some(65534)).unwrap();
        let out = sut.run(&["run", "scan-pattern", "--count", "1"]);
        assert_eq!(out.status.code(), Some(1), "{}", out.stderr);
        assert!(out.stderr.contains("owned by uid 65534"), "{}", out.stderr);
    }
    std::fs::remove_dir_all(&root).unwrap();
}

#[test]
fn read_only_tools_leave_no_domain_behind() {
    let sut = TestDomain::new("tools-leave");
    for args in [
        &["status"][..],
        &["topics", "--all"],
        &["echo", "scan/front", "--timeout", "200ms"],
        &["hz", "scan/front", "--duration", "200ms"],
    ] {
        let out = sut.run(args);
        assert!(!out.stderr.contains("panicked"), "{args:?}: {}", out.stderr);
        assert!(
            sut.leftovers().is_empty(),
            "agv {args:?} left {:?}",
            sut.leftovers()
        );
    }
}

/// Runs the wheel loop without CAP_SYS_NICE (`setpriv`), so SCHED_FIFO is
/// refused; `None` where setpriv is not installed.
fn wheels_without_sys_nice(sut: &TestDomain, extra: &[&str]) -> Option<std::process::Command> {
    let setpriv = ["/usr/bin/setpriv", "/bin/setpriv"]
        .into_iter()
        .find(|p| std::path::Path::new(p).exists())?;
    let mut cmd = std::process::Command::new(setpriv);
    cmd.args([
        "--inh-caps=-sys_nice",
        "--bounding-set=-sys_nice",
        agv_bin(),
    ])
    .args([
        "--domain",
        &sut.name,
        "run",
        "wheels",
        "--no-mlock",
        "--rt-priority",
        "50",
    ])
    .args(extra)
    .env_remove("AGV_DOMAIN")
    .env("RUST_LOG", "warn")
    .stdin(std::process::Stdio::null());
    Some(cmd)
}

#[test]
fn a_failed_real_time_set_up_is_an_error_unless_degraded_is_allowed() {
    let sut = TestDomain::new("rt-degraded");
    let Some(mut strict) = wheels_without_sys_nice(&sut, &[]) else {
        eprintln!("setpriv not installed: cannot take CAP_SYS_NICE away; skipped");
        return;
    };
    let out = strict.output().expect("run wheels");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("real-time set-up failed"), "{stderr}");
    assert!(stderr.contains("--allow-degraded-rt"), "{stderr}");

    let mut lenient = wheels_without_sys_nice(&sut, &["--allow-degraded-rt"]).unwrap();
    let mut child = lenient.spawn().expect("run wheels");
    let deadline = Instant::now() + WATCHDOG;
    let degraded = loop {
        let status = sut.run(&["status", "--json"]);
        let doc: serde_json::Value = serde_json::from_str(status.stdout.trim()).unwrap();
        if let Some(w) = doc.get("wheels").filter(|w| !w.is_null()) {
            break w["rt_degraded"].clone();
        }
        assert!(Instant::now() < deadline, "no wheel state in agv status");
        std::thread::sleep(Duration::from_millis(100));
    };
    assert_eq!(degraded, serde_json::Value::Bool(true));
    let human = sut.run(&["status"]);
    assert!(human.stdout.contains("DEGRADED"), "{}", human.stdout);
    // SAFETY: kill(2) on our own child.
    unsafe { libc::kill(child.id() as i32, libc::SIGTERM) };
    assert!(child.wait().unwrap().success());
}

#[test]
fn the_example_systemd_unit_is_hardened() {
    let root = env!("CARGO_MANIFEST_DIR");
    let analyze = std::path::Path::new("/usr/bin/systemd-analyze");
    if !analyze.exists() {
        eprintln!("systemd-analyze not installed: the unit's exposure is not checked here");
        return;
    }
    let out = std::process::Command::new(format!("{root}/.ci/check-unit"))
        .current_dir(root)
        .output()
        .expect("run .ci/check-unit");
    assert!(
        out.status.success(),
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Wheel states from a wheel loop with no plant (motor feedback missing:
/// it still reports its latches).
fn latches_of(sut: &TestDomain, n: usize) -> Vec<u8> {
    sut.echo_json::<agv_shared::msg::WheelState>("wheels/state", n)
        .iter()
        .map(|s| s.latches)
        .collect()
}

#[test]
fn an_older_release_still_publishing_cannot_undo_a_newer_stop() {
    let mut sut = TestDomain::new("stop-order");
    // A release asked first, still publishing (no wheel loop to confirm).
    let release = sut.spawn(&["release", "--wait", "20s"]);
    std::thread::sleep(Duration::from_millis(200));
    let stop = sut.run(&["stop", "--wait", "300ms"]);
    assert_eq!(
        stop.status.code(),
        Some(2),
        "no wheel loop yet: {}",
        stop.stderr
    );
    assert!(stop.stderr.contains("on record"), "{}", stop.stderr);
    // The wheel loop starts latched from the record and stays latched
    // while the older release keeps arriving.
    sut.spawn(&["run", "wheels", "--no-mlock"]);
    let seen = latches_of(&sut, 100);
    assert!(
        seen.iter()
            .all(|l| l & agv_shared::msg::LATCH_OPERATOR != 0),
        "released by the older request: {seen:?}"
    );
    sut.signal_and_reap(release.pid, libc::SIGTERM);
    // A release asked now does undo it.
    let now = sut.run(&["release"]);
    assert!(now.status.success(), "{}", now.stderr);
    assert!(!sut.domain.operator_stop_record().exists());
}

#[test]
fn an_operator_stop_on_record_outlives_a_clean_but_not_a_release() {
    let sut = TestDomain::new("stop-record");
    let stop = sut.run(&["stop", "--wait", "100ms"]);
    assert_eq!(stop.status.code(), Some(2), "{}", stop.stderr);
    let record = sut.domain.operator_stop_record();
    assert!(record.exists());
    let clean = sut.run(&["clean"]);
    assert!(clean.status.success(), "{}", clean.stderr);
    assert!(record.exists(), "a clean removed the operator's stop");
    let release = sut.run(&["release", "--wait", "100ms"]);
    assert_eq!(release.status.code(), Some(2), "{}", release.stderr);
    assert!(!record.exists());
    let clean = sut.run(&["clean"]);
    assert!(clean.status.success(), "{}", clean.stderr);
    assert!(sut.leftovers().is_empty(), "{:?}", sut.leftovers());
}
