use crate::util::*;
use agv::sim::scan_pattern::pattern;
use agv_shared::clock::MonotonicClock;
use agv_shared::msg::ScanFrame;

const SERIAL: u32 = 0x00C0_FFEE;

/// Reads `n` consecutive samples of one publisher incarnation from `echo`,
/// checking each against the pattern, field by field. Samples from an
/// earlier incarnation still in the pipe are skipped until the sequence
/// number restarts, when `after_restart` is set. Returns the last seq.
fn expect_consecutive_pattern_scans(echo: &Spawned, n: usize, after_restart: bool) -> u64 {
    let mut previous: Option<ScanFrame> = None;
    let mut waiting_for_restart = after_restart;
    let mut last_seen_seq = None;
    let mut checked = 0;
    while checked < n {
        let line = echo.next_line();
        let scan: ScanFrame = serde_json::from_str(&line).expect("echo --json prints a ScanFrame");
        if waiting_for_restart {
            let restarted = last_seen_seq.is_some_and(|last| scan.header.seq < last)
                || (last_seen_seq.is_none() && scan.header.seq < 5);
            last_seen_seq = Some(scan.header.seq);
            if !restarted {
                continue;
            }
            waiting_for_restart = false;
        }
        // Every field except the stamp is a function of seq.
        let mut expected = pattern(scan.header.seq, SERIAL);
        expected.header = scan.header;
        assert_eq!(
            scan, expected,
            "scan {} differs from the pattern",
            scan.header.seq
        );
        // Stamps are CLOCK_MONOTONIC of the publisher: same clock here.
        let now = MonotonicClock::now_ns();
        assert!(scan.header.stamp_ns <= now && now - scan.header.stamp_ns < 60_000_000_000);
        if let Some(prev) = previous {
            assert_eq!(
                scan.header.seq,
                prev.header.seq + 1,
                "gap in sequence numbers"
            );
            assert!(
                scan.header.stamp_ns > prev.header.stamp_ns,
                "stamps go backwards"
            );
        }
        previous = Some(scan);
        checked += 1;
    }
    previous.expect("n > 0").header.seq
}

/// Two real processes in a private domain: a scan publisher and `agv echo`.
/// Every received field matches what was sent and sequence numbers have no
/// gaps; after the publisher is SIGKILLed, a new publisher process takes
/// over the topic and the same subscriber goes on receiving. Afterwards
/// `agv clean` leaves nothing of the domain in /dev/shm.
#[test]
fn scans_cross_processes_intact_and_survive_publisher_sigkill() {
    let mut sut = TestDomain::new("ipc-sigkill");
    let echo = sut.spawn(&["echo", "scan/front", "--json"]);
    sut.wait_for_presence("scan/front", 0, 1);

    let serial = SERIAL.to_string();
    let first = sut.spawn(&[
        "run",
        "scan-pattern",
        "--rate-hz",
        "50",
        "--serial",
        &serial,
    ]);
    expect_consecutive_pattern_scans(&echo, 60, false);

    let status = sut.signal_and_reap(first.pid, libc::SIGKILL);
    assert_eq!(
        std::os::unix::process::ExitStatusExt::signal(&status),
        Some(libc::SIGKILL)
    );

    let second = sut.spawn(&[
        "run",
        "scan-pattern",
        "--rate-hz",
        "50",
        "--serial",
        &serial,
    ]);
    expect_consecutive_pattern_scans(&echo, 60, true);

    // Orderly stops: both exit 0 on SIGTERM.
    assert!(sut.signal_and_reap(second.pid, libc::SIGTERM).success());
    assert!(sut.signal_and_reap(echo.pid, libc::SIGTERM).success());

    let cleaned = sut.run(&["clean"]);
    assert!(cleaned.status.success(), "agv clean: {}", cleaned.stderr);
    assert_eq!(sut.leftovers(), Vec::<std::path::PathBuf>::new());
}

/// Two domains with the same topic names at once: each subscriber only
/// ever sees its own domain's publisher (told apart by the serial number).
#[test]
fn domains_with_the_same_topics_never_see_each_other() {
    let mut a = TestDomain::new("iso-a");
    let mut b = TestDomain::new("iso-b");
    a.spawn(&["run", "scan-pattern", "--rate-hz", "100", "--serial", "1"]);
    b.spawn(&["run", "scan-pattern", "--rate-hz", "100", "--serial", "2"]);
    for (domain, serial) in [(&a, 1), (&b, 2)] {
        let scans: Vec<ScanFrame> = domain.echo_json("scan/front", 50);
        let serials: Vec<u32> = scans.iter().map(|s| s.device_serial).collect();
        assert!(
            serials.iter().all(|&s| s == serial),
            "domain {} saw {serials:?}",
            domain.name
        );
    }
}

/// With `--clock sim`, a service stamps its samples in the simulator's
/// time: scans published 20 ms apart in wall time at time-scale 20 are
/// about 400 ms apart in their stamps, and every stamp is a whole tick.
#[test]
fn services_stamp_in_the_simulated_clock() {
    let mut sut = TestDomain::new("simclock");
    sut.spawn(&["run", "sim-clock", "--time-scale", "20", "--tick", "5ms"]);
    let ticks: Vec<agv_shared::msg::ClockTick> = sut.echo_json("clock", 10);
    for pair in ticks.windows(2) {
        // Consecutive ticks (the first may be history): exactly one tick apart.
        if pair[1].header.seq == pair[0].header.seq + 1 {
            assert_eq!(pair[1].header.stamp_ns - pair[0].header.stamp_ns, 5_000_000);
        }
        assert_eq!(pair[1].time_scale, 20.0);
    }

    sut.spawn(&["--clock", "sim", "run", "scan-pattern", "--rate-hz", "50"]);
    let scans: Vec<ScanFrame> = sut.echo_json("scan/front", 10);
    let stamps: Vec<u64> = scans.iter().map(|s| s.header.stamp_ns).collect();
    assert!(stamps.iter().all(|s| s % 5_000_000 == 0), "{stamps:?}");
    let span_ns = stamps[stamps.len() - 1] - stamps[1];
    // 8 wall intervals of 20 ms at 20x are 3.2 s simulated; a wall clock
    // would give 0.16 s. Bounds are generous for a loaded machine.
    assert!(
        span_ns > 1_000_000_000,
        "stamps span only {span_ns} ns: {stamps:?}"
    );
}
