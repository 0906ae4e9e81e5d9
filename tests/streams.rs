//! The launched system's sample streams against the reference
//! simulation's on the same scenario: the simulation that vouches for the
//! launched vehicle must publish what it publishes. Compared per topic:
//! rates, the spacing of stamps, the fields that must agree exactly (scan
//! geometry, command validity, the inputs a command names) and the ranges
//! of the rest; and in both, every track list pairs with a scan and a pose
//! of the same stream.
use agv::record::file::Recording;
use agv::reference::bus::Tap;
use agv_shared::msg::{
    CommandOrigin, DriveCommand, FusedPose, NavPose, NavStatus, PoseStatus, Sample, ScanFrame,
    TrackList, inputs,
};
use agv_shared::params::Params;
use agv_shared::topics::Topic;
use std::any::Any;
use std::path::Path;

/// One system's streams.
#[derive(Default)]
struct Streams {
    scans: Vec<ScanFrame>,
    nav: Vec<NavPose>,
    fused: Vec<FusedPose>,
    tracks: Vec<TrackList>,
    commands: Vec<DriveCommand>,
}

impl Tap for Streams {
    fn take<T: Sample + serde::Serialize>(&mut self, topic: &'static Topic<T>, sample: &T) {
        let any = sample as &dyn Any;
        match topic.name {
            "scan/front" => self.scans.extend(any.downcast_ref::<ScanFrame>()),
            "pose/nav" => self.nav.extend(any.downcast_ref::<NavPose>()),
            "pose/fused" => self.fused.extend(any.downcast_ref::<FusedPose>()),
            "tracks" => self.tracks.extend(any.downcast_ref::<TrackList>()),
            "drive/command" => self.commands.extend(any.downcast_ref::<DriveCommand>()),
            _ => {}
        }
    }
}

fn read<T: Sample + serde::de::DeserializeOwned>(r: &Recording, topic: &str) -> Vec<T> {
    r.samples(topic)
        .unwrap()
        .into_iter()
        .map(|(_, s)| s)
        .collect()
}

fn recorded(file: &Path) -> Streams {
    let r = Recording::open(file).unwrap();
    Streams {
        scans: read(&r, "scan/front"),
        nav: read(&r, "pose/nav"),
        fused: read(&r, "pose/fused"),
        tracks: read(&r, "tracks"),
        commands: read(&r, "drive/command"),
    }
}

/// The median spacing of `stamps`, s.
fn spacing_s(mut stamps: Vec<u64>) -> f64 {
    stamps.sort_unstable();
    let mut gaps: Vec<u64> = stamps.windows(2).map(|w| w[1] - w[0]).collect();
    gaps.sort_unstable();
    gaps.get(gaps.len() / 2).map_or(0.0, |g| *g as f64 * 1e-9)
}

/// Samples per simulated second.
fn rate_hz(stamps: &[u64]) -> f64 {
    let (Some(first), Some(last)) = (stamps.iter().min(), stamps.iter().max()) else {
        return 0.0;
    };
    (stamps.len() - 1) as f64 / ((last - first) as f64 * 1e-9)
}

fn fraction<T>(items: &[T], pred: impl Fn(&T) -> bool) -> f64 {
    items.iter().filter(|i| pred(i)).count() as f64 / items.len().max(1) as f64
}

/// Every track list names a scan of the stream (sequence number and stamp)
/// and a fused pose of it (stamp) within 100 ms of the scan.
fn pairs_hold(s: &Streams) -> f64 {
    fraction(&s.tracks, |t| {
        let scan = s
            .scans
            .iter()
            .any(|sc| sc.header.seq == t.scan_seq && sc.header.stamp_ns == t.header.stamp_ns);
        let pose = s.fused.iter().any(|p| p.header.stamp_ns == t.pose_stamp_ns);
        scan && pose && t.pose_stamp_ns.abs_diff(t.header.stamp_ns) <= 100_000_000
    })
}

/// The spacing of `stamps` at the 10th and 90th percentile, s.
fn spread_s(mut stamps: Vec<u64>) -> (f64, f64) {
    stamps.sort_unstable();
    let mut gaps: Vec<u64> = stamps.windows(2).map(|w| w[1] - w[0]).collect();
    gaps.sort_unstable();
    let at = |q: f64| {
        gaps.get((q * gaps.len() as f64) as usize)
            .map_or(0.0, |g| *g as f64 * 1e-9)
    };
    (at(0.1), at(0.9))
}

/// Both at `hz` within 5 %; the simulation's stamps exactly one period
/// apart; the launched system's spread printed (its stamps are taken on
/// receipt, with the scheduling's jitter in them).
fn compare_rates(what: &str, launched: Vec<u64>, simulated: Vec<u64>, hz: f64) {
    let (l, s) = (rate_hz(&launched), rate_hz(&simulated));
    let (gl, gs) = (spread_s(launched), spacing_s(simulated));
    eprintln!(
        "{what}: launched {l:.2} Hz (spacing p10-p90 {:.4}-{:.4} s), simulated {s:.2} Hz ({gs:.4} s)",
        gl.0, gl.1
    );
    for (system, rate) in [("launched", l), ("simulated", s)] {
        assert!(
            (rate - hz).abs() < 0.05 * hz,
            "{what}: {system} {rate:.2} Hz, expected {hz}"
        );
    }
    assert!(
        (gs - 1.0 / hz).abs() < 1e-3,
        "{what}: simulated spacing {gs:.4} s"
    );
}

/// Compares the recording `file` of a launched run of `scenario` with the
/// reference simulation of it.
pub fn compare(file: &Path, scenario: &Path) {
    let launched = recorded(file);
    let scenario = agv_sim::Scenario::load(scenario).unwrap();
    let mut simulated = Streams::default();
    agv::reference::run_tapped(&scenario, &Params::default(), |_| {}, &mut simulated).unwrap();
    let scan_stamps = |s: &Streams| {
        s.scans
            .iter()
            .map(|x| x.header.stamp_ns)
            .collect::<Vec<_>>()
    };
    compare_rates(
        "scan/front",
        scan_stamps(&launched),
        scan_stamps(&simulated),
        25.0,
    );
    let nav = |s: &Streams| s.nav.iter().map(|x| x.header.stamp_ns).collect::<Vec<_>>();
    compare_rates("pose/nav", nav(&launched), nav(&simulated), 8.0);
    let fused = |s: &Streams| {
        s.fused
            .iter()
            .map(|x| x.header.stamp_ns)
            .collect::<Vec<_>>()
    };
    compare_rates("pose/fused", fused(&launched), fused(&simulated), 100.0);
    let tracks = |s: &Streams| {
        s.tracks
            .iter()
            .map(|x| x.header.stamp_ns)
            .collect::<Vec<_>>()
    };
    compare_rates("tracks", tracks(&launched), tracks(&simulated), 25.0);

    // The scan's geometry: field by field, bit for bit.
    let geometry = |s: &ScanFrame| {
        (
            s.count,
            s.start_angle_rad.to_bits(),
            s.angle_step_rad.to_bits(),
            s.range_max_m.to_bits(),
            s.mount_x_m.to_bits(),
            s.mount_y_m.to_bits(),
            s.scan_frequency_hz.to_bits(),
        )
    };
    let (l, s) = (&launched.scans[0], &simulated.scans[0]);
    assert_eq!(geometry(l), geometry(s), "scan geometry differs");
    assert!(
        launched
            .scans
            .iter()
            .chain(&simulated.scans)
            .all(|x| geometry(x) == geometry(s))
    );
    // Ranges: every valid return within the range limit, in both.
    for (system, scans) in [
        ("launched", &launched.scans),
        ("simulated", &simulated.scans),
    ] {
        let beyond = scans
            .iter()
            .flat_map(|x| x.ranges_m[..x.count as usize].iter())
            .filter(|r| **r > s.range_max_m)
            .count();
        assert_eq!(beyond, 0, "{system}: returns beyond the range limit");
    }
    // NAV-200: valid fixes nearly always, in both.
    let valid = |s: &Streams| fraction(&s.nav, |n| n.status == u8::from(NavStatus::Valid));
    eprintln!(
        "pose/nav valid: launched {:.3}, simulated {:.3}",
        valid(&launched),
        valid(&simulated)
    );
    assert!(valid(&launched) > 0.95 && valid(&simulated) > 0.95);
    // The fused pose tracks (fixes arrive) nearly always, in both.
    let tracking = |s: &Streams| fraction(&s.fused, |p| p.status == u8::from(PoseStatus::Tracking));
    eprintln!(
        "pose/fused tracking: launched {:.3}, simulated {:.3}",
        tracking(&launched),
        tracking(&simulated)
    );
    assert!(tracking(&launched) > 0.95 && tracking(&simulated) > 0.95);
    // Pairing: every track list names its scan and pose, in both.
    eprintln!(
        "tracks paired: launched {:.3}, simulated {:.3}",
        pairs_hold(&launched),
        pairs_hold(&simulated)
    );
    assert!(pairs_hold(&launched) > 0.99 && pairs_hold(&simulated) > 0.99);
    // Planner commands: the same validity, the same kinds of inputs named.
    let planned = |s: &Streams| -> Vec<DriveCommand> {
        s.commands
            .iter()
            .filter(|c| c.origin() == CommandOrigin::Planner)
            .copied()
            .collect()
    };
    let (pl, ps) = (planned(&launched), planned(&simulated));
    let validity = |c: &DriveCommand| c.valid_until_ns - c.header.stamp_ns;
    assert!(
        pl.iter()
            .chain(&ps)
            .all(|c| validity(c) == validity(&ps[0])),
        "command validity differs"
    );
    let all = inputs::SCAN | inputs::POSE | inputs::TRACKS;
    let full = |cs: &[DriveCommand]| fraction(cs, |c| c.inputs & all == all);
    eprintln!(
        "commands naming all their inputs: launched {:.3}, simulated {:.3}",
        full(&pl),
        full(&ps)
    );
    assert!(full(&pl) > 0.9 && full(&ps) > 0.9);
}
