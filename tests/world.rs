use crate::util::*;
use agv_shared::msg::{BeamStatus, FusedPose, NavPose, NavStatus, ScanFrame};
use agv_sim::Scenario;
use agv_sim::raycast::Geometry;
use std::path::Path;

/// Plant, world and both drivers as separate processes on the thesis static
/// scenario, the vehicle at its start: the NAV fix agrees with the true pose
/// within 3 cm and 0.5 deg, and every scan beam agrees with a direct ray
/// cast from the true pose within five sigma of the range noise (or is
/// marked no-echo where the ray hits nothing).
#[test]
fn drivers_see_the_world_as_a_direct_raycast_does() {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/scenarios/thesis-static.toml");
    let scenario = Scenario::load(&file).expect("scenario");
    let mut sut = TestDomain::new("world-static");
    let device = format!("127.0.0.1:{}", free_port());
    let link = std::env::temp_dir().join(format!("{}.nav", sut.name));
    let link_arg = link.to_string_lossy().into_owned();
    let start = format!(
        "{},{},{}",
        scenario.start[0],
        scenario.start[1],
        scenario.start_heading_rad.to_degrees()
    );
    sut.spawn(&["run", "plant", &format!("--start={start}")]);
    let report = std::env::temp_dir().join(format!("{}.report.json", sut.name));
    let report_arg = report.to_string_lossy().into_owned();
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
    let _ = world.next_line(); // listening and linked
    sut.spawn(&["run", "lms151", "--device", &device]);
    sut.spawn(&["run", "nav200", "--port", &link_arg]);

    let truth: FusedPose = sut.echo_json("pose/true", 1)[0];

    let navs = sut.spawn(&["echo", "pose/nav", "--json"]);
    let mut valid = 0;
    while valid < 8 {
        let p: NavPose = serde_json::from_str(&navs.next_line()).expect("nav");
        if p.status != u8::from(NavStatus::Valid) {
            continue;
        }
        valid += 1;
        assert!(p.reflectors_used >= 3);
        let err = (p.x_m - truth.x_m).hypot(p.y_m - truth.y_m);
        assert!(err < 0.03, "NAV fix {err} m from the truth: {p:?}");
        assert!((p.heading_rad - truth.heading_rad).abs() < 0.5f64.to_radians());
    }

    let scans: Vec<ScanFrame> = sut.echo_json("scan/front", 3);
    let sigma = scenario.sensors.lms_range_noise_m as f32;
    let geometry = Geometry::at(&scenario.obstacles, None, 0.0);
    let (s, c) = truth.heading_rad.sin_cos();
    let origin = [truth.x_m + 0.45 * c, truth.y_m + 0.45 * s];
    for scan in &scans {
        assert_eq!(scan.count, 1081);
        let mut hits = 0;
        for i in 0..scan.len() {
            let angle = truth.heading_rad + f64::from(scan.angle_rad(i));
            match geometry
                .cast(origin, angle)
                .filter(|r| *r <= f64::from(scan.range_max_m))
            {
                Some(expected) => {
                    let got = scan
                        .valid_range_m(i)
                        .unwrap_or_else(|| panic!("beam {i}: no return, expected {expected}"));
                    assert!(
                        (got - expected as f32).abs() < 5.0 * sigma + 0.002,
                        "beam {i}: {got} vs {expected}"
                    );
                    hits += 1;
                }
                None => assert_ne!(
                    scan.beam_status[i],
                    u8::from(BeamStatus::Valid),
                    "beam {i} hit nothing"
                ),
            }
        }
        assert!(
            hits > 50,
            "the box ahead should fill many beams, got {hits}"
        );
    }

    // Stopping the world writes the run report: standing at the start is
    // no collision, the clearance is the gap to the first box, no goal.
    assert!(sut.signal_and_reap(world.pid, libc::SIGTERM).success());
    let text = std::fs::read_to_string(&report).expect("report written");
    let r: serde_json::Value = serde_json::from_str(&text).expect("json");
    assert_eq!(r["format"], 1);
    assert_eq!(r["scenario"], "thesis-static");
    assert_eq!(r["collided"], false);
    assert_eq!(r["reached_goal"], false);
    let clearance = r["min_clearance_m"].as_f64().expect("clearance");
    assert!(clearance > 5.0 && clearance < 10.0, "{clearance}");
    assert!(!r["trajectory"].as_array().expect("trajectory").is_empty());
    let _ = std::fs::remove_file(&link);
    let _ = std::fs::remove_file(&report);
}
