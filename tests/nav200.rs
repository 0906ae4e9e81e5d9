use crate::util::*;
use agv_shared::msg::{FusedPose, NavPose, NavStatus};
use std::time::Instant;

fn next_pose(echo: &Spawned) -> NavPose {
    serde_json::from_str(&echo.next_line()).expect("nav pose")
}

fn wait_for_status(echo: &Spawned, status: NavStatus) -> NavPose {
    let deadline = Instant::now() + WATCHDOG;
    loop {
        let p = next_pose(echo);
        if p.status == u8::from(status) {
            return p;
        }
        assert!(Instant::now() < deadline, "never saw status {status}");
    }
}

/// Plant (the true pose), the NAV-200 emulator on a pseudo-terminal (with
/// junk injected before every fourth reply) and the driver as separate
/// processes: fixes come at about 8 Hz and agree with the truth within 3 cm
/// and 0.5 deg; when the device dies the driver reports timeouts instead of
/// stale fixes, and when a new one appears on the same path it recovers.
#[test]
fn nav_fixes_match_the_truth_and_survive_a_device_restart() {
    let mut sut = TestDomain::new("nav200");
    let link = std::env::temp_dir().join(format!("{}.nav200", sut.name));
    let link_arg = link.to_string_lossy().into_owned();
    sut.spawn(&["run", "plant", "--start", "3,-2,30"]);
    let emulator = sut.spawn(&[
        "run",
        "nav200-emulator",
        "--link",
        &link_arg,
        "--garbage-every",
        "4",
    ]);
    let _ = emulator.next_line(); // "nav200 emulator on ..." once the link exists
    sut.spawn(&["run", "nav200", "--port", &link_arg]);
    let echo = sut.spawn(&["echo", "pose/nav", "--json"]);

    let truth: FusedPose = sut.echo_json("pose/true", 1)[0];
    wait_for_status(&echo, NavStatus::Valid);
    let mut stamps = Vec::new();
    for _ in 0..16 {
        let p = next_pose(&echo);
        assert_eq!(p.status, u8::from(NavStatus::Valid), "{p:?}");
        assert!(
            (p.x_m - truth.x_m).hypot(p.y_m - truth.y_m) < 0.03,
            "{p:?} vs {truth:?}"
        );
        let dh = (p.heading_rad - truth.heading_rad).abs();
        assert!(dh < 0.5f64.to_radians(), "heading off by {dh} rad");
        assert!(p.reflectors_used >= 3 && p.quality <= 100);
        stamps.push(p.header.stamp_ns);
    }
    let mut gaps: Vec<u64> = stamps.windows(2).map(|w| w[1] - w[0]).collect();
    gaps.sort();
    let median_s = gaps[gaps.len() / 2] as f64 * 1e-9;
    assert!(
        (0.08..0.2).contains(&median_s),
        "fixes every {median_s} s, not ~8 Hz"
    );

    // The junk was seen and counted (bad checksums), and survived above.
    sut.wait_for_errors_above("nav200", 0, "the driver never counted the injected junk");

    sut.signal_and_reap(emulator.pid, libc::SIGKILL);
    wait_for_status(&echo, NavStatus::Timeout);
    let restarted = sut.spawn(&["run", "nav200-emulator", "--link", &link_arg]);
    let _ = restarted.next_line();
    wait_for_status(&echo, NavStatus::Valid);
    let _ = std::fs::remove_file(&link);
}
