//! `agv plot` on real outputs: a run report of `agv sim`, two overlaid, and
//! a controller profile of `agv profile`; bad inputs are refused with exit 1.
use crate::util::harness::TestDomain;

fn scratch(d: &TestDomain) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("agv-plot-{}", d.name));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn a_run_report_becomes_a_trajectory_figure_and_two_an_overlay() {
    let d = TestDomain::new("plot-run");
    let dir = scratch(&d);
    let root = env!("CARGO_MANIFEST_DIR");
    let scenario = format!("{root}/tests/scenarios/thesis-transversal.toml");
    let report = dir.join("sim.json");
    let other = dir.join("sim-seed.json");
    for (file, seed) in [(&report, None), (&other, Some("7"))] {
        let mut args = vec![
            "sim",
            &scenario,
            "--quiet",
            "--report",
            file.to_str().unwrap(),
        ];
        if let Some(s) = seed {
            args.extend(["--seed", s]);
        }
        let out = d.run(&args);
        assert!(out.status.success(), "{}", out.stderr);
    }
    let svg = dir.join("run.svg");
    let out = d.run(&[
        "plot",
        report.to_str().unwrap(),
        "--scenario",
        &scenario,
        "-o",
        svg.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", out.stderr);
    let text = std::fs::read_to_string(&svg).unwrap();
    for expected in [
        "thesis-transversal: sim (goal in",
        "x (m)",
        "y (m)",
        "time (s)",
        "speed (m/s)",
        "moving obstacle&#39;s path",
        ">start<",
        ">goal<",
        "<polyline",
    ] {
        assert!(
            text.contains(expected) || text.contains(&expected.replace("&#39;", "'")),
            "{expected}"
        );
    }
    // Start, goal and the person (a disc drawn to scale, not a 5 px marker).
    assert!(text.matches("<circle").count() >= 3);
    assert!(
        text.matches(r#" r="5""#).count() == 2,
        "start and goal markers"
    );

    let overlay = dir.join("overlay.svg");
    let out = d.run(&[
        "plot",
        report.to_str().unwrap(),
        other.to_str().unwrap(),
        "--scenario",
        &scenario,
        "-o",
        overlay.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", out.stderr);
    let text = std::fs::read_to_string(&overlay).unwrap();
    assert!(text.contains("sim versus sim"), "{text:.300}");
    assert!(
        text.contains("stroke-dasharray"),
        "the second run is dashed"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_controller_profile_becomes_the_servo_figure() {
    let d = TestDomain::new("plot-profile");
    let dir = scratch(&d);
    let profile = dir.join("profile.json");
    let out = d.run(&["profile", "--report", profile.to_str().unwrap()]);
    assert!(out.status.success(), "{}", out.stderr);
    let svg = dir.join("controller.svg");
    let out = d.run(&[
        "plot",
        profile.to_str().unwrap(),
        "-o",
        svg.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", out.stderr);
    let text = std::fs::read_to_string(&svg).unwrap();
    for expected in [
        "Wheel voltages",
        "voltage (V)",
        "Speed",
        "Heading",
        "heading (deg)",
        "Errors",
        "reference",
        "vehicle",
    ] {
        assert!(text.contains(expected), "{expected}");
    }
    assert_eq!(
        text.matches("<polyline").count(),
        8,
        "two lines in each of four panels"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn plot_refuses_what_it_cannot_draw() {
    let d = TestDomain::new("plot-bad");
    let dir = scratch(&d);
    let junk = dir.join("junk.json");
    std::fs::write(&junk, r#"{"hello": 1}"#).unwrap();
    let out = d.run(&[
        "plot",
        junk.to_str().unwrap(),
        "-o",
        dir.join("x.svg").to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1), "{}", out.stderr);
    assert!(
        out.stderr.contains("neither a run report"),
        "{}",
        out.stderr
    );
    let out = d.run(&[
        "plot",
        junk.to_str().unwrap(),
        "-o",
        dir.join("x.png").to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1), "{}", out.stderr);
    assert!(out.stderr.contains("SVG only"), "{}", out.stderr);
    std::fs::remove_dir_all(&dir).unwrap();
}
