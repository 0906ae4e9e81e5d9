use crate::util::*;
use agv_shared::msg::{TrackClass, TrackList};
use std::path::Path;
use std::time::{Duration, Instant};

/// The whole sensor chain as processes: plant, world (person crossing 8 m
/// ahead at 0.3 m/s), LMS-151 and NAV-200 drivers, the wheel loop (fused
/// pose) and the tracker. The person is tracked as one moving track; the
/// world's run report scores it against the truth (issue #5's bounds:
/// 5 cm and 5 cm/s RMS after each track's first second), with no identity
/// switch and no false track.
#[test]
fn a_crossing_person_is_tracked_through_the_whole_sensor_chain() {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/scenarios/person-crossing.toml");
    let mut sut = TestDomain::new("tracker-chain");
    let device = format!("127.0.0.1:{}", free_port());
    let link = std::env::temp_dir().join(format!("{}.nav", sut.name));
    let report = std::env::temp_dir().join(format!("{}.report.json", sut.name));
    let (link_arg, report_arg) = (
        link.to_string_lossy().into_owned(),
        report.to_string_lossy().into_owned(),
    );
    sut.spawn(&["run", "plant", "--start", "0,0,0"]);
    let world = sut.spawn(&[
        "run",
        "world",
        "--scenario",
        &file.to_string_lossy(),
        "--lms-listen",
        &device,
        "--nav-link",
        &link_arg,
        "--report",
        &report_arg,
    ]);
    let _ = world.next_line();
    sut.spawn(&["run", "lms151", "--device", &device]);
    sut.spawn(&["run", "nav200", "--port", &link_arg]);
    sut.spawn(&["run", "wheels", "--no-mlock", "--start", "0,0,0"]);
    sut.spawn(&["run", "tracker"]);

    let tracks = sut.spawn(&["echo", "tracks", "--json"]);
    let deadline = Instant::now() + WATCHDOG;
    loop {
        let list: TrackList = serde_json::from_str(&tracks.next_line()).expect("tracks");
        let moving = list
            .tracks()
            .iter()
            .filter(|t| t.class == u8::from(TrackClass::Moving))
            .count();
        if moving == 1 && list.tracks()[0].age_s > 3.0 {
            assert_eq!(list.count, 1, "only the person: {list:?}");
            break;
        }
        assert!(
            Instant::now() < deadline,
            "the person was never tracked as moving"
        );
    }
    std::thread::sleep(Duration::from_secs(1));
    assert!(sut.signal_and_reap(world.pid, libc::SIGTERM).success());
    let text = std::fs::read_to_string(&report).expect("report");
    let r: serde_json::Value = serde_json::from_str(&text).expect("json");
    let t = &r["tracking"];
    let pos = t["position_rmse_m"].as_f64().expect("position rmse");
    let vel = t["velocity_rmse_mps"].as_f64().expect("velocity rmse");
    assert!(pos < 0.05, "position RMSE {pos} m");
    assert!(vel < 0.05, "velocity RMSE {vel} m/s");
    assert_eq!(t["id_switches"], 0);
    assert_eq!(t["false_tracks"], 0);
    assert!(t["samples"].as_u64().expect("samples") > 20);
    let _ = std::fs::remove_file(&link);
    let _ = std::fs::remove_file(&report);
}
