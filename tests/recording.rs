//! A recording made by `agv launch --record` (of the thesis' transversal
//! scenario, in `mission.rs`) reads back with the `mcap` crate, every topic
//! on it at its rate with valid schemas, and `agv replay` reproduces every
//! recorded track list and drive command exactly, and reports differences
//! when the planner is configured otherwise.
/// Cut short, started mid-run.
mod cut;
/// Split files, a directory budget, a full disk.
mod files;
/// The JSON channels against Foxglove's official schemas.
pub mod foxglove;

use crate::util::harness::TestDomain;
use agv::record::file::{RECORDER_METADATA, Recording};
use agv_shared::msg::{DriveCommand, FusedPose, ScanFrame, TrackList, WheelState};
use agv_sim::judge::Report;
use std::path::Path;

/// Samples per second of simulated time on `topic`, from its publish
/// stamps, and how many there were.
fn rate(recording: &Recording, topic: &str) -> (f64, usize) {
    let mut stamps = Vec::new();
    recording
        .for_each(|m| {
            if m.topic == topic {
                stamps.push(m.publish_ns);
            }
        })
        .unwrap();
    let (first, last) = (stamps.first().copied(), stamps.last().copied());
    let span_s = last.zip(first).map_or(0.0, |(l, f)| (l - f) as f64 * 1e-9);
    let n = stamps.len();
    (
        if span_s > 0.0 {
            (n - 1) as f64 / span_s
        } else {
            0.0
        },
        n,
    )
}

/// The first message on the JSON channel `topic`.
fn first_json(recording: &Recording, topic: &str) -> serde_json::Value {
    let mut first = None;
    recording
        .for_each(|m| {
            if m.topic == topic && first.is_none() {
                first = Some(serde_json::from_slice(m.data).unwrap());
            }
        })
        .unwrap();
    first.unwrap_or_else(|| panic!("no message on {topic}"))
}

/// The file's chunks are zstd-compressed, and the run takes at most
/// `MAX_BYTES_PER_SIM_S`.
fn assert_compressed(file: &Path, report: &Report) {
    let bytes = std::fs::read(file).unwrap();
    let summary = mcap::read::Summary::read(&bytes).unwrap().unwrap();
    assert!(
        summary.chunk_indexes.len() > 10,
        "{} chunks",
        summary.chunk_indexes.len()
    );
    let (mut compressed, mut uncompressed) = (0u64, 0u64);
    for chunk in &summary.chunk_indexes {
        assert_eq!(chunk.compression, "zstd");
        compressed += chunk.compressed_size;
        uncompressed += chunk.uncompressed_size;
    }
    let per_s = bytes.len() as f64 / report.sim_time_s;
    eprintln!(
        "recording: {} bytes, {:.1} kB per simulated second; chunks {:.1}x compressed",
        bytes.len(),
        per_s / 1e3,
        uncompressed as f64 / compressed as f64
    );
    assert!(
        per_s < MAX_BYTES_PER_SIM_S,
        "{per_s:.0} bytes per simulated second"
    );
}

/// What a recording of a thesis mission may take (issue #18: about 100 kB
/// per simulated second; measured 2026-12-18: see BENCHMARKS.md).
const MAX_BYTES_PER_SIM_S: f64 = 100e3;

/// Checks the recording `file` of the run `report` (in `d`'s domain).
pub fn check(d: &TestDomain, file: &Path, report: &Report) {
    let recording = Recording::open(file).unwrap();

    // Every topic at its rate in simulated time, over the whole mission.
    for (topic, hz) in [
        ("scan/front", 25.0),
        ("pose/fused", 100.0),
        ("pose/nav", 8.0),
        ("pose/true", 100.0),
        ("tracks", 25.0),
        ("wheels/state", 100.0),
        ("/scan", 25.0),
        ("/tracks", 25.0),
        ("/pose/fused", 100.0),
    ] {
        let (measured, n) = rate(&recording, topic);
        eprintln!("{topic}: {n} messages, {measured:.1} Hz");
        assert!(
            (measured - hz).abs() < 0.1 * hz,
            "{topic}: {measured:.1} Hz, expected {hz}"
        );
        assert!(
            n as f64 > 0.9 * hz * report.sim_time_s,
            "{topic}: {n} messages in a {:.0} s mission",
            report.sim_time_s
        );
    }
    // The planner answers the track lists (the newest, when two arrived
    // before it woke).
    let (_, commands) = rate(&recording, "drive/command");
    let (_, lists) = rate(&recording, "tracks");
    assert!(
        commands as f64 >= 0.95 * lists as f64,
        "{commands} commands for {lists} track lists"
    );

    // Exact channels decode as the samples they name; views carry the
    // schemas Foxglove knows, and satisfy them.
    let channels = recording.channels().unwrap();
    for c in &channels {
        let expected = if c.topic.starts_with('/') {
            "json"
        } else {
            "postcard"
        };
        assert_eq!(c.encoding, expected, "{}", c.topic);
    }
    let schema_of = |topic: &str| {
        channels
            .iter()
            .find(|c| c.topic == topic)
            .map(|c| c.schema.clone())
    };
    for (topic, schema) in [
        ("/scan", "foxglove.LaserScan"),
        ("/tf", "foxglove.FrameTransform"),
        ("/pose/fused", "foxglove.PoseInFrame"),
        ("/pose/true", "foxglove.PoseInFrame"),
        ("/pose/nav", "foxglove.PoseInFrame"),
        ("/tracks", "foxglove.SceneUpdate"),
        ("/agv/scan/front", "agv::ScanFrame.v1"),
        ("/agv/tracks", "agv::TrackList.v2"),
        ("/agv/pose/fused", "agv::FusedPose.v1"),
        ("/agv/drive/command", "agv::DriveCommand.v2"),
        ("/agv/wheels/state", "agv::WheelState.v1"),
    ] {
        assert_eq!(schema_of(topic).as_deref(), Some(schema), "{topic}");
    }
    let checked = foxglove::check(&recording, 50);
    eprintln!("schema-checked messages per channel: {checked:?}");
    for c in channels.iter().filter(|c| c.encoding == "json") {
        assert!(
            checked.get(&c.topic).copied().unwrap_or(0) >= 2,
            "{}: {checked:?}",
            c.topic
        );
    }
    assert_compressed(file, report);
    // The check fails on what the recorder wrote before issue #18: scene
    // entities without the primitive lists Foxglove requires.
    let mut old = first_json(&recording, "/tracks");
    let official = foxglove::official("foxglove.SceneUpdate").unwrap();
    assert!(foxglove::errors(&official, &old).is_empty());
    for entity in old["entities"].as_array_mut().unwrap() {
        for list in ["cubes", "spheres", "lines", "triangles", "models"] {
            entity.as_object_mut().unwrap().remove(list);
        }
    }
    assert!(!foxglove::errors(&official, &old).is_empty());
    assert_eq!(
        recording.samples::<ScanFrame>("scan/front").unwrap()[0]
            .1
            .count,
        1081
    );
    assert!(
        !recording
            .samples::<FusedPose>("pose/fused")
            .unwrap()
            .is_empty()
    );
    assert!(!recording.samples::<TrackList>("tracks").unwrap().is_empty());
    assert!(
        !recording
            .samples::<DriveCommand>("drive/command")
            .unwrap()
            .is_empty()
    );
    assert!(
        !recording
            .samples::<WheelState>("wheels/state")
            .unwrap()
            .is_empty()
    );
    let scan_view = first_json(&recording, "/scan");
    assert_eq!(scan_view["ranges"].as_array().unwrap().len(), 1081);
    assert_eq!(scan_view["frame_id"], "laser");
    // The emulated scanner sends no remission: no 1 081 zeros per scan.
    assert_eq!(scan_view["intensities"], serde_json::json!([]));

    // Nothing the replay needs went missing.
    let counts = recording.metadata(RECORDER_METADATA).unwrap();
    for topic in ["scan/front", "pose/fused", "tracks", "drive/command"] {
        assert_eq!(counts[&format!("{topic}.lost")], "0", "{topic}: {counts:?}");
        assert_eq!(
            counts[&format!("{topic}.dropped")],
            "0",
            "{topic}: {counts:?}"
        );
    }

    // Replay: exact with the recorded configuration ...
    let replay = d.run(&["replay", file.to_str().unwrap()]);
    assert!(
        replay.status.success(),
        "{}\n{}",
        replay.stdout,
        replay.stderr
    );
    // A recording from the start is compared whole, bit for bit.
    for lenient in ["mid-run", "skipped", "cut short"] {
        assert!(!replay.stdout.contains(lenient), "{}", replay.stdout);
    }
    let as_recorded = |line: &str| {
        // "planner: N of N drive commands as recorded"
        let words: Vec<&str> = line.split_whitespace().collect();
        (words[1].to_owned(), words[3].to_owned())
    };
    for prefix in ["tracker:", "planner:"] {
        let line = replay
            .stdout
            .lines()
            .find(|l| l.starts_with(prefix))
            .unwrap_or_else(|| panic!("{}", replay.stdout));
        let (same, all) = as_recorded(line);
        assert_eq!(same, all, "{line}");
        assert!(all.parse::<usize>().unwrap() > 1000, "{line}");
    }
    // Cut short and started mid-run: what is there replays.
    cut::check_cut_short(d, file);
    cut::check_mid_run(d, file, 45.0);
    // ... and differences, exit 2, for a planner sent elsewhere.
    let changed = d.run(&["replay", file.to_str().unwrap(), "--goal", "24,3"]);
    assert_eq!(changed.status.code(), Some(2), "{}", changed.stdout);
    assert!(
        changed.stdout.contains("differs: drive command at"),
        "{}",
        changed.stdout
    );
}
