use crate::util::*;
use agv::sim::scan_pattern::pattern;
use agv_shared::msg::ScanFrame;
use std::os::unix::fs::PermissionsExt;

/// `agv topics` lists a live publisher with its type; without publishers the
/// topic is gone from the default listing.
#[test]
fn topics_lists_live_publishers() {
    let mut sut = TestDomain::new("topics");
    let empty = sut.run(&["topics", "--json"]);
    assert!(empty.status.success(), "{}", empty.stderr);
    assert_eq!(empty.stdout.trim(), "");

    let publisher = sut.spawn(&["run", "scan-pattern", "--rate-hz", "50"]);
    sut.wait_for_presence("scan/front", 1, 0);
    let listed = sut.run(&["topics", "--json"]);
    let lines: Vec<serde_json::Value> = listed
        .stdout
        .lines()
        .map(|l| serde_json::from_str(l).expect("json"))
        .collect();
    let scan = lines
        .iter()
        .find(|v| v["topic"] == "scan/front")
        .expect("scan/front listed");
    assert_eq!(scan["type"], "agv::ScanFrame.v1");
    assert_eq!(scan["publishers"], 1);
    assert!(lines.iter().any(|v| v["topic"] == "heartbeat"));
    let human = sut.run(&["topics"]);
    assert!(human.stdout.contains("scan/front"), "{}", human.stdout);

    assert!(sut.signal_and_reap(publisher.pid, libc::SIGTERM).success());
    let after = sut.run(&["topics", "--json"]);
    assert!(!after.stdout.contains("scan/front"), "{}", after.stdout);
}

/// `agv echo --count N --json` prints exactly N complete samples and exits
/// 0; the human form shows the header and shortened arrays.
#[test]
fn echo_prints_complete_samples() {
    let mut sut = TestDomain::new("echo");
    let publisher = sut.spawn(&["run", "scan-pattern", "--rate-hz", "50", "--serial", "7"]);
    let scans: Vec<ScanFrame> = sut.echo_json("scan/front", 5);
    for scan in &scans {
        let mut expected = pattern(scan.header.seq, 7);
        expected.header = scan.header;
        assert_eq!(*scan, expected);
    }
    let human = sut.run(&["echo", "scan/front", "--count", "1", "--timeout", "20s"]);
    assert!(human.status.success(), "{}", human.stderr);
    assert!(
        human.stdout.starts_with("--- agv::ScanFrame.v1 seq "),
        "{}",
        human.stdout
    );
    assert!(human.stdout.contains("1081 in all"), "{}", human.stdout);

    // The service's heartbeat names it and its pid.
    let beat: serde_json::Value = sut.echo_json::<serde_json::Value>("heartbeat", 1).remove(0);
    assert_eq!(beat["service"], "scan-pattern");
    assert_eq!(beat["pid"], publisher.pid);
    assert_eq!(beat["state"], 1, "running");
}

/// `agv hz` measures the publisher's rate (50 Hz, bounds generous for a
/// busy CI machine) and reports lost samples (none or almost none).
#[test]
fn hz_reports_the_publishing_rate() {
    let mut sut = TestDomain::new("hz");
    sut.spawn(&["run", "scan-pattern", "--rate-hz", "50"]);
    let done = sut.run(&["hz", "scan/front", "--json", "--duration", "3s"]);
    assert!(done.status.success(), "{}", done.stderr);
    let last: serde_json::Value =
        serde_json::from_str(done.stdout.lines().last().expect("a report")).expect("json");
    let rate = last["rate_hz"].as_f64().expect("a rate");
    assert!((30.0..70.0).contains(&rate), "rate {rate}");
    // A subscriber that stalls past its queue (4 samples, 80 ms here)
    // loses samples by design; a healthy run loses none or almost none.
    assert!(last["lost"].as_u64().is_some_and(|l| l <= 2), "{last}");
    assert!(last["age_ms"].as_f64().expect("age") >= 0.0);
}

/// Bad names are configuration errors (exit 1) that say what is wrong.
#[test]
fn bad_topic_and_domain_names_are_clear_errors() {
    let sut = TestDomain::new("badnames");
    let done = sut.run(&["echo", "scan/back", "--count", "1"]);
    assert_eq!(done.status.code(), Some(1));
    assert!(
        done.stderr.contains("unknown topic \"scan/back\""),
        "{}",
        done.stderr
    );
    assert!(done.stderr.contains("scan/front"), "{}", done.stderr);

    let mut cmd = std::process::Command::new(agv_bin());
    let out = cmd
        .args(["--domain", "no such/domain", "topics"])
        .output()
        .expect("run");
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("invalid domain name"));
}

/// The domain's shared memory is owner-only; `agv clean` refuses while a
/// process is alive, `--force` removes everything, and a clean after the
/// process is gone leaves nothing.
#[test]
fn clean_is_complete_and_refuses_live_domains() {
    let mut sut = TestDomain::new("clean");
    let publisher = sut.spawn(&["run", "scan-pattern", "--rate-hz", "50"]);
    sut.wait_for_presence("scan/front", 1, 0);

    let leftovers = sut.leftovers();
    assert!(leftovers.len() > 2, "{leftovers:?}");
    for path in &leftovers {
        let mode = std::fs::metadata(path).expect("stat").permissions().mode();
        let others = if path.is_dir() { 0o022 } else { 0o077 };
        assert_eq!(mode & others, 0, "{} has mode {mode:o}", path.display());
    }

    let refused = sut.run(&["clean"]);
    assert_eq!(refused.status.code(), Some(1));
    assert!(refused.stderr.contains("in use"), "{}", refused.stderr);

    // SIGKILL: the publisher cannot clean up after itself.
    sut.signal_and_reap(publisher.pid, libc::SIGKILL);
    let cleaned = sut.run(&["clean"]);
    assert!(cleaned.status.success(), "{}", cleaned.stderr);
    assert!(
        cleaned.stdout.contains("1 dead node(s) cleaned"),
        "{}",
        cleaned.stdout
    );
    assert_eq!(sut.leftovers(), Vec::<std::path::PathBuf>::new());
}
