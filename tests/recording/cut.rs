//! Recordings that are not whole: cut short at several offsets (the
//! recorder killed, the disk full), and started mid-run.
use crate::util::harness::TestDomain;
use agv::record::file::Recording;
use std::path::{Path, PathBuf};

/// "tracker: N of M ..." and "planner: N of M ..." from `agv replay`.
fn replayed(stdout: &str) -> [(usize, usize); 2] {
    ["tracker:", "planner:"].map(|prefix| {
        let line = stdout
            .lines()
            .find(|l| l.starts_with(prefix))
            .unwrap_or_else(|| panic!("{stdout}"));
        let words: Vec<&str> = line.split_whitespace().collect();
        (words[1].parse().unwrap(), words[3].parse().unwrap())
    })
}

fn replay(d: &TestDomain, file: &Path) -> (String, [(usize, usize); 2]) {
    let out = d.run(&["replay", file.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}: {}\n{}",
        file.display(),
        out.stdout,
        out.stderr
    );
    let counts = replayed(&out.stdout);
    for (same, all) in counts {
        assert_eq!(same, all, "{}: {}", file.display(), out.stdout);
    }
    (out.stdout, counts)
}

fn scratch(d: &TestDomain, name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("agv-{name}-{}.mcap", d.name))
}

/// `file` (a complete recording) cut at 10, 50 and 90 % of its bytes:
/// each replays exactly as far as its complete chunks go, and `agv record
/// --recover` makes a complete copy of the same messages.
pub fn check_cut_short(d: &TestDomain, file: &Path) {
    let bytes = std::fs::read(file).unwrap();
    let mut previous = 0;
    for percent in [10, 50, 90] {
        let cut = scratch(d, &format!("cut{percent}"));
        std::fs::write(&cut, &bytes[..bytes.len() * percent / 100]).unwrap();
        let recording = Recording::open(&cut).unwrap();
        assert!(!recording.complete());
        let extent = recording.for_each(|_| {}).unwrap();
        let (stdout, [(lists, _), (commands, _)]) = replay(d, &cut);
        eprintln!(
            "cut at {percent} %: {extent:?}; {lists} track lists, {commands} commands replayed"
        );
        assert!(stdout.contains("recording cut short"), "{stdout}");
        assert!(lists > previous, "{lists} track lists at {percent} %");
        previous = lists;
        if percent == 50 {
            let recovered = scratch(d, "recovered");
            let _ = std::fs::remove_file(&recovered);
            let args = [
                "record",
                "--recover",
                cut.to_str().unwrap(),
                "-o",
                recovered.to_str().unwrap(),
            ];
            let out = d.run(&args);
            assert!(out.status.success(), "{}", out.stderr);
            let copy = Recording::open(&recovered).unwrap();
            assert!(copy.complete(), "the recovered copy is a complete file");
            assert_eq!(copy.for_each(|_| {}).unwrap().messages, extent.messages);
            let (_, counts) = replay(d, &recovered);
            assert_eq!(counts[0].1, lists);
            // The copy is never overwritten.
            let again = d.run(&args);
            assert_eq!(again.status.code(), Some(1), "{}", again.stderr);
            assert!(again.stderr.contains("must not exist"), "{}", again.stderr);
            std::fs::remove_file(&recovered).unwrap();
        }
        std::fs::remove_file(&cut).unwrap();
    }
}

/// `file` without its first `skip_s` seconds, as a recorder started then
/// would have written it: the replay skips what was decided on samples
/// before it and compares the rest.
pub fn check_mid_run(d: &TestDomain, file: &Path, skip_s: f64) {
    let source = std::fs::read(file).unwrap();
    let mid = scratch(d, "mid-run");
    {
        let mut w = mcap::Writer::new(std::io::BufWriter::new(
            std::fs::File::create(&mid).unwrap(),
        ))
        .unwrap();
        let summary = mcap::read::Summary::read(&source).unwrap().unwrap();
        let start = summary.stats.as_ref().unwrap().message_start_time;
        let from = start + (skip_s * 1e9) as u64;
        for (name, metadata) in Recording::open(file).unwrap().all_metadata().unwrap() {
            w.write_metadata(&mcap::records::Metadata { name, metadata })
                .unwrap();
        }
        for m in mcap::MessageStream::new(&source).unwrap() {
            let m = m.unwrap();
            if m.log_time >= from {
                w.write(&m).unwrap();
            }
        }
        w.finish().unwrap();
    }
    let (stdout, [(lists, all_lists), (commands, all_commands)]) = replay(d, &mid);
    eprintln!("mid-run from {skip_s} s: {stdout}");
    assert!(stdout.contains("recording starts mid-run"), "{stdout}");
    assert!(lists > 1000 && lists == all_lists, "{stdout}");
    assert!(commands > 1000 && commands == all_commands, "{stdout}");
    std::fs::remove_file(&mid).unwrap();
}
