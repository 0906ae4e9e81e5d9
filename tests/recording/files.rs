//! Recording on the vehicle: split files within a directory budget, and a
//! full disk that stops the recording, not the vehicle. Each test records a
//! launched short mission with `agv record` beside `agv launch`.
use crate::mission::launch_scenario;
use crate::util::harness::TestDomain;
use agv::record::file::{RECORDING_METADATA, Recording};
use agv_shared::msg::{Heartbeat, ServiceState};
use std::path::{Path, PathBuf};
use std::process::Command;

/// A fresh directory for one test's files.
fn test_dir(d: &TestDomain, what: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("agv-{what}-{}", d.name));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Starts `agv record` with `args` and waits until it beats.
fn start_recorder(d: &mut TestDomain, args: &[&str]) -> u32 {
    // On the launch's simulated clock, as its own recorder is: the
    // files' log times are then the mission's.
    let mut all = vec!["--clock", "sim", "record"];
    all.extend_from_slice(args);
    let recorder = d.spawn(&all);
    d.wait_for_presence("scan/front", 0, 1);
    recorder.pid
}

/// The series `run-NNNN.mcap` in `dir`, in order.
fn series(dir: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.file_name().unwrap().to_string_lossy().starts_with("run-"))
        .collect();
    files.sort();
    files
}

#[test]
fn recording_splits_into_complete_files_within_the_budget() {
    let _alone = crate::util::harness::one_mission_at_a_time();
    let mut d = TestDomain::new("record-split");
    let dir = test_dir(&d, "split");
    let output = dir.join("run.mcap");
    // An earlier run's file of the series: numbered on after, and old
    // enough for the age budget to delete it.
    std::fs::write(dir.join("run-0000.mcap"), b"an earlier run").unwrap();
    let touched = Command::new("touch")
        .args(["-d", "2 days ago"])
        .arg(dir.join("run-0000.mcap"))
        .status()
        .unwrap();
    assert!(touched.success());
    let pid = start_recorder(
        &mut d,
        &[
            "-o",
            output.to_str().unwrap(),
            "--max-size",
            "200kB",
            "--keep-size",
            "1MB",
            "--keep-age",
            "1d",
        ],
    );
    // The earlier run's file is past the age budget: deleted at the start,
    // before any file is full.
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(10);
    while dir.join("run-0000.mcap").exists() {
        assert!(
            std::time::Instant::now() < deadline,
            "the old file was kept"
        );
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    let launched = launch_scenario(&d, "launch-short", "4", &[]);
    let status = d.signal_and_reap(pid, libc::SIGINT);
    assert!(status.success(), "recorder: {status:?}");

    let files = series(&dir);
    eprintln!("{} files kept: {files:?}", files.len());
    assert!(files.len() >= 3, "{files:?}");
    let total: u64 = files
        .iter()
        .map(|f| std::fs::metadata(f).unwrap().len())
        .sum();
    // The budget is kept after each file is complete: at most one file
    // beyond it.
    assert!(total <= 1_000_000 + 300_000, "{total} bytes kept");
    let mut last_log_ns = 0;
    let mut first_index = None;
    for file in &files {
        let recording = Recording::open(file).unwrap();
        assert!(recording.complete(), "{}: not complete", file.display());
        let bytes = std::fs::metadata(file).unwrap().len();
        assert!(
            bytes < 200_000 + 250_000,
            "{}: {bytes} bytes",
            file.display()
        );
        let notes = recording.metadata(RECORDING_METADATA).unwrap();
        let index: u64 = notes["segment"].parse().unwrap();
        assert!(index >= 1, "numbered on after the earlier run's file");
        let expected = *first_index.get_or_insert(index)
            + files.iter().position(|f| f == file).unwrap() as u64;
        assert_eq!(index, expected, "{}: the series has a gap", file.display());
        // In order, and each file starts where the one before ended.
        let (mut first, mut last) = (u64::MAX, 0);
        let extent = recording
            .for_each(|m| {
                first = first.min(m.log_ns);
                last = last.max(m.log_ns);
            })
            .unwrap();
        assert!(extent.messages > 100, "{}: {extent:?}", file.display());
        assert!(
            first >= last_log_ns,
            "{}: overlaps the file before",
            file.display()
        );
        last_log_ns = last;
    }
    // The last file has the end of the mission.
    assert!(
        last_log_ns as f64 * 1e-9 > launched.report.sim_time_s - 2.0,
        "the last file ends at {:.1} s of a {:.1} s mission",
        last_log_ns as f64 * 1e-9,
        launched.report.sim_time_s
    );
    std::fs::remove_dir_all(&dir).unwrap();
    std::fs::remove_dir_all(&launched.dir).unwrap();
    // The launcher cleans the domain only when nothing else is in it; the
    // recorder outlived it.
    let cleaned = d.run(&["clean"]);
    assert!(cleaned.status.success(), "{}", cleaned.stderr);
    assert!(d.leftovers().is_empty(), "{:?}", d.leftovers());
}

/// A small filesystem for the recorder to fill: a tmpfs where the test may
/// mount one (root), unmounted when dropped.
struct SmallDisk {
    dir: PathBuf,
    mounted: bool,
}

impl SmallDisk {
    fn new(dir: PathBuf, bytes: u64) -> Self {
        let mounted = Command::new("mount")
            .args(["-t", "tmpfs", "-o", &format!("size={bytes}"), "tmpfs"])
            .arg(&dir)
            .stderr(std::process::Stdio::null())
            .status()
            .is_ok_and(|s| s.success());
        Self { dir, mounted }
    }
}

impl Drop for SmallDisk {
    fn drop(&mut self) {
        if self.mounted {
            let unmounted = Command::new("umount").arg(&self.dir).status();
            assert!(
                unmounted.is_ok_and(|s| s.success()),
                "umount {}",
                self.dir.display()
            );
        }
    }
}

#[test]
fn a_full_disk_stops_the_recording_not_the_vehicle() {
    let _alone = crate::util::harness::one_mission_at_a_time();
    let mut d = TestDomain::new("record-full-disk");
    let dir = test_dir(&d, "full-disk");
    const DISK_BYTES: u64 = 600_000;
    let disk = SmallDisk::new(dir.clone(), DISK_BYTES);
    let output = dir.join("run.mcap");
    let output_arg = output.to_str().unwrap().to_owned();
    // Without a mount (not root), the kernel's file size limit gives the
    // same kind of failure: a write refused part-way through the run.
    let pid = if disk.mounted {
        start_recorder(&mut d, &["-o", &output_arg])
    } else {
        eprintln!("no tmpfs (not root?): RLIMIT_FSIZE instead");
        let limit = format!("--fsize={DISK_BYTES}");
        let child = d.spawn_under(
            &["prlimit", &limit],
            &["--clock", "sim", "record", "-o", &output_arg],
        );
        d.wait_for_presence("scan/front", 0, 1);
        child.pid
    };
    // The mission runs to its goal while the disk fills.
    let launched = launch_scenario(&d, "launch-short", "4", &[]);
    // The recorder is still there, and says it stopped recording.
    let beats: Vec<Heartbeat> = d.echo_json("heartbeat", 20);
    let recorder: Vec<&Heartbeat> = beats
        .iter()
        .filter(|b| b.service_name() == "recorder")
        .collect();
    assert!(!recorder.is_empty(), "no recorder heartbeat");
    assert!(
        recorder
            .iter()
            .all(|b| b.state == u8::from(ServiceState::Degraded)),
        "{recorder:?}"
    );
    let status = d.signal_and_reap(pid, libc::SIGINT);
    assert_eq!(status.code(), Some(2), "recorder: {status:?}");
    // What reached the disk is readable: the complete chunks.
    let recording = Recording::open(&output).unwrap();
    let extent = recording.for_each(|_| {}).unwrap();
    eprintln!("full disk: {extent:?}");
    assert!(!extent.complete);
    assert!(extent.messages > 1000, "{extent:?}");
    assert!(launched.report.reached_goal);
    drop(disk);
    std::fs::remove_dir_all(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
    std::fs::remove_dir_all(&launched.dir).unwrap();
    // The launcher cleans the domain only when nothing else is in it; the
    // recorder outlived it.
    let cleaned = d.run(&["clean"]);
    assert!(cleaned.status.success(), "{}", cleaned.stderr);
    assert!(d.leftovers().is_empty(), "{:?}", d.leftovers());
}
