//! The whole system as separate processes over iceoryx2 (`agv launch` with
//! `launch/sim.toml`) drives a scenario to its goal, exits 0, writes the
//! run report, and drives the way the in-process reference simulation does
//! (the thesis' simulation-versus-experiment check, Figs. 5.17-5.21).
use crate::util::harness::{TestDomain, one_mission_at_a_time};
use agv_sim::judge::Report;
use std::time::Duration;

/// Distance from `p` to the polyline through `path`'s positions.
fn distance_to_path(p: [f64; 2], path: &[[f64; 6]]) -> f64 {
    path.windows(2)
        .map(|w| {
            let (a, b) = ([w[0][1], w[0][2]], [w[1][1], w[1][2]]);
            let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
            let len2 = dx * dx + dy * dy;
            let u = if len2 > 0.0 {
                (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / len2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            (p[0] - a[0] - u * dx).hypot(p[1] - a[1] - u * dy)
        })
        .fold(f64::INFINITY, f64::min)
}

/// The farthest either driven path strays from the other (symmetric
/// Hausdorff distance of the two x-y polylines). The thesis compares
/// simulation and experiment as paths in the plane (Figs. 5.17-5.21):
/// where a vehicle pauses for a moment, comparing by time would count
/// the pause as distance.
fn path_gap(a: &[[f64; 6]], b: &[[f64; 6]]) -> f64 {
    let one_way = |from: &[[f64; 6]], to: &[[f64; 6]]| {
        from.iter()
            .map(|p| distance_to_path([p[1], p[2]], to))
            .fold(0.0, f64::max)
    };
    one_way(a, b).max(one_way(b, a))
}

/// A finished `agv launch` run.
pub struct Launched {
    /// The run's scratch directory (launch file, report, ...).
    pub dir: std::path::PathBuf,
    /// The world's report.
    pub report: Report,
}

/// `agv launch` on `scenario` with this test's own port and pty, `extra`
/// arguments added; asserts it exited 0 having reached the goal without a
/// collision.
pub fn launch_scenario(
    d: &TestDomain,
    scenario: &str,
    time_scale: &str,
    extra: &[&str],
) -> Launched {
    let root = env!("CARGO_MANIFEST_DIR");
    let dir = std::env::temp_dir().join(format!("agv-mission-{}", d.name));
    std::fs::create_dir_all(&dir).unwrap();
    let launch_file = crate::private_launch::private_sim_launch(&dir, |t| t);
    let path = format!("{root}/tests/scenarios/{scenario}.toml");
    let report = dir.join("launch.json");
    let mut args = vec![
        "launch",
        launch_file.to_str().unwrap(),
        "--scenario",
        &path,
        "--time-scale",
        time_scale,
        "--report",
        report.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let out = d.run_within(&args, Duration::from_secs(300));
    assert!(out.status.success(), "{}\n{}", out.stdout, out.stderr);
    let launched: Report =
        serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    assert_eq!(launched.mode, "launch");
    assert!(
        launched.reached_goal && !launched.collided,
        "{}",
        launched.summary()
    );
    assert!(
        out.stdout
            .contains(&format!("{scenario} (launch): goal reached")),
        "{}",
        out.stdout
    );
    Launched {
        dir,
        report: launched,
    }
}

/// `agv launch` on `scenario`, then `agv sim` on it: both reach the goal
/// without collision, the driven paths are within `within_m` of each other
/// and the arrival times within 10%.
/// With `recorded`, the run is also recorded and the recording checked
/// ([`crate::recording::check`]).
fn launch_drives_like_sim(scenario: &str, time_scale: &str, within_m: f64, recorded: bool) {
    let _alone = one_mission_at_a_time();
    let root = env!("CARGO_MANIFEST_DIR");
    let d = TestDomain::new(&format!("mission-{scenario}"));
    let recording = std::env::temp_dir().join(format!("agv-recording-{}.mcap", d.name));
    let record = ["--record", recording.to_str().unwrap()];
    let Launched {
        dir,
        report: launched,
    } = launch_scenario(
        &d,
        scenario,
        time_scale,
        if recorded { &record } else { &[] },
    );
    let path = format!("{root}/tests/scenarios/{scenario}.toml");
    let sim_report = dir.join("sim.json");
    let sim = d.run(&["sim", &path, "--report", sim_report.to_str().unwrap()]);
    assert!(sim.status.success(), "{}", sim.stderr);
    let reference: Report =
        serde_json::from_str(&std::fs::read_to_string(&sim_report).unwrap()).unwrap();
    let gap = path_gap(&launched.trajectory, &reference.trajectory);
    // Launched services come up in order, each after its dependencies'
    // first heartbeat, while the plant's clock already runs: arrival times
    // are compared from the moment each vehicle sets off.
    let (start_l, start_r) = (moving_from(&launched), moving_from(&reference));
    let arrival = |r: &Report, start: f64| r.time_to_goal_s.map(|t| t - start);
    let (arrived_l, arrived_r) = (arrival(&launched, start_l), arrival(&reference, start_r));
    let shown = |t: Option<f64>| t.map_or("never".to_owned(), |t| format!("{t:.1} s"));
    eprintln!(
        "{scenario}: launched and simulated paths at most {gap:.3} m apart; \
         goal {} and {} after setting off",
        shown(arrived_l),
        shown(arrived_r)
    );
    assert!(
        gap < within_m,
        "{scenario}: launched and simulated paths {gap:.2} m apart"
    );
    if let (Some(l), Some(r)) = (arrived_l, arrived_r) {
        // A pause or two of a few seconds (a turn on the spot, waiting
        // for a person) is the most one system may spend beyond the other.
        assert!((l - r).abs() < 0.1 * r, "arrival {l:.1} s against {r:.1} s");
    }
    if recorded {
        crate::streams::compare(&recording, std::path::Path::new(&path));
        crate::recording::check(&d, &recording, &launched);
        std::fs::remove_file(&recording).unwrap();
    }
    std::fs::remove_dir_all(&dir).unwrap();
    assert!(d.leftovers().is_empty(), "{:?}", d.leftovers());
}

/// When the vehicle first moves faster than 2 cm/s, s.
fn moving_from(r: &Report) -> f64 {
    r.trajectory
        .iter()
        .find(|p| p[4].abs() > 0.02)
        .map_or(0.0, |p| p[0])
}

#[test]
fn launch_drives_the_short_mission_like_sim() {
    launch_drives_like_sim("launch-short", "5", 0.5, false);
}

/// The thesis' simulation-versus-experiment check (Figs. 5.17, 5.19, 5.21)
/// as processes against the reference simulation, at 4x (a 200 s mission
/// in about 55 s).
#[test]
fn launch_drives_thesis_static_like_sim() {
    launch_drives_like_sim("thesis-static", "4", 0.5, false);
}

/// Recorded too: the recording of a thesis scenario is read back and
/// replayed.
#[test]
fn launch_drives_thesis_transversal_like_sim() {
    launch_drives_like_sim("thesis-transversal", "4", 0.5, true);
}

#[test]
fn launch_drives_thesis_longitudinal_like_sim() {
    launch_drives_like_sim("thesis-longitudinal", "4", 0.5, false);
}

/// The narrow passages as processes (issue #17): the cart followed in the
/// aisle, the person head-on in the corridor stood aside for, parallel,
/// the narrow door driven through centred, with the same checks as
/// `agv sim`'s.
#[test]
fn launch_follows_in_the_aisle_stands_aside_in_the_corridor_and_threads_the_door() {
    let _alone = one_mission_at_a_time();
    for (scenario, check) in [
        (
            "aisle-slow-cart",
            crate::util::passages::assert_followed_the_cart as fn(&Report),
        ),
        (
            "corridor-head-on",
            crate::util::passages::assert_stood_aside_parallel,
        ),
        (
            "door-narrow",
            crate::util::passages::assert_through_the_narrow_door,
        ),
    ] {
        let d = TestDomain::new(&format!("mission-{scenario}"));
        let launched = launch_scenario(&d, scenario, "4", &[]);
        eprintln!("{}", launched.report.summary());
        check(&launched.report);
        std::fs::remove_dir_all(&launched.dir).unwrap();
        assert!(d.leftovers().is_empty(), "{:?}", d.leftovers());
    }
}
