use crate::util::*;
use agv_shared::msg::{BeamStatus, Heartbeat, ScanFrame};
use std::time::Instant;

/// A loopback port nobody is using right now (each test its own).
/// Reads scans from `echo` until one has every beam at `range_m`.
fn wait_for_range(echo: &Spawned, range_m: f32) -> ScanFrame {
    let deadline = Instant::now() + WATCHDOG;
    loop {
        let scan: ScanFrame = serde_json::from_str(&echo.next_line()).expect("scan");
        if scan.ranges_m[..scan.len()]
            .iter()
            .all(|r| (r - range_m).abs() < 1e-4)
        {
            return scan;
        }
        assert!(Instant::now() < deadline, "never saw scans at {range_m} m");
    }
}

/// The driver starts before the device exists (it retries), logs in,
/// configures 25 Hz at 0.25 deg and streams; garbage and cut-short frames
/// on the wire are counted and survived; when the device dies and a new one
/// comes up on the same port, the driver reconnects and scans resume.
#[test]
fn driver_survives_a_missing_device_garbage_and_a_device_restart() {
    let mut sut = TestDomain::new("lms151-restart");
    let device = format!("127.0.0.1:{}", free_port());
    sut.spawn(&["run", "lms151", "--device", &device]);
    let echo = sut.spawn(&["echo", "scan/front", "--json"]);
    std::thread::sleep(std::time::Duration::from_millis(300));
    let first = sut.spawn(&[
        "run",
        "lms151-emulator",
        "--listen",
        &device,
        "--uniform-range",
        "4.5",
        "--garbage-every",
        "3",
    ]);

    let scan = wait_for_range(&echo, 4.5);
    assert_eq!(scan.count, 1081);
    assert_eq!(scan.scan_frequency_hz, 25.0);
    assert!((scan.start_angle_rad - (-135f32).to_radians()).abs() < 1e-6);
    assert!((scan.angle_step_rad - 0.25f32.to_radians()).abs() < 1e-7);
    assert!(
        scan.beam_status[..1081]
            .iter()
            .all(|&s| s == u8::from(BeamStatus::Valid))
    );
    // A few more scans through the garbage, in sequence.
    let mut last = scan.header.seq;
    for _ in 0..10 {
        let next: ScanFrame = serde_json::from_str(&echo.next_line()).expect("scan");
        assert_eq!(next.header.seq, last + 1, "a scan was lost to the garbage");
        last = next.header.seq;
    }
    let beat: Heartbeat = sut.echo_json("heartbeat", 1)[0];
    assert_eq!(beat.service_name(), "lms151");
    assert!(
        beat.errors > 0,
        "garbage and the initial connection failures are counted"
    );

    sut.signal_and_reap(first.pid, libc::SIGKILL);
    let second = sut.spawn(&[
        "run",
        "lms151-emulator",
        "--listen",
        &device,
        "--uniform-range",
        "6",
    ]);
    wait_for_range(&echo, 6.0);

    // Silence: the device freezes (SIGSTOP) with the connection open. The
    // driver's silence timeout drops the session (counted); when the device
    // thaws, a new session streams again.
    let errors_before = beat.errors;
    // SAFETY: signals to our own child.
    unsafe { libc::kill(second.pid as i32, libc::SIGSTOP) };
    std::thread::sleep(std::time::Duration::from_millis(1500));
    unsafe { libc::kill(second.pid as i32, libc::SIGCONT) };
    let thawed_ns = agv_shared::clock::MonotonicClock::now_ns();
    sut.wait_for_errors_above("lms151", errors_before, "the silence was never counted");
    let deadline = Instant::now() + WATCHDOG;
    // Scans from before the freeze may still be in the pipe: wait for one
    // measured after the thaw.
    loop {
        let scan = wait_for_range(&echo, 6.0);
        if scan.header.stamp_ns > thawed_ns {
            assert_eq!(scan.count, 1081);
            break;
        }
        assert!(
            Instant::now() < deadline,
            "scans never resumed after the thaw"
        );
    }
}
