//! The whole system as separate processes over iceoryx2 (`agv launch` with
//! `launch/sim.toml`) drives a scenario to its goal, exits 0, writes the
//! run report, and drives the way the in-process reference simulation does
//! (the thesis' simulation-versus-experiment check, Figs. 5.17-5.21).
use crate::util::harness::{TestDomain, free_port, one_mission_at_a_time};
use agv_sim::judge::Report;
use std::time::Duration;

/// Position on a trajectory ([t, x, y, ...] at 10 Hz) at time `t`.
fn at(trajectory: &[[f64; 6]], t: f64) -> Option<[f64; 2]> {
    let i = trajectory.partition_point(|p| p[0] < t);
    let (a, b) = (trajectory.get(i.checked_sub(1)?)?, trajectory.get(i)?);
    let w = if b[0] > a[0] {
        (t - a[0]) / (b[0] - a[0])
    } else {
        0.0
    };
    Some([a[1] + w * (b[1] - a[1]), a[2] + w * (b[2] - a[2])])
}

/// `agv launch` on `scenario` (this test's own port and pty), then `agv
/// sim` on it: both reach the goal without collision, and the launched
/// vehicle is within `within_m` of the simulated one at every instant.
fn launch_drives_like_sim(scenario: &str, time_scale: &str, within_m: f64) {
    let _alone = one_mission_at_a_time();
    let root = env!("CARGO_MANIFEST_DIR");
    let d = TestDomain::new(&format!("mission-{scenario}"));
    let dir = std::env::temp_dir().join(format!("agv-mission-{}", d.name));
    std::fs::create_dir_all(&dir).unwrap();
    let port = free_port();
    let launch = std::fs::read_to_string(format!("{root}/launch/sim.toml"))
        .unwrap()
        .replace("127.0.0.1:2111", &format!("127.0.0.1:{port}"))
        .replace("/tmp/agv-nav200", dir.join("nav200").to_str().unwrap());
    let launch_file = dir.join("sim.toml");
    std::fs::write(&launch_file, launch).unwrap();
    let path = format!("{root}/tests/scenarios/{scenario}.toml");
    let report = dir.join("launch.json");
    let out = d.run_within(
        &[
            "launch",
            launch_file.to_str().unwrap(),
            "--scenario",
            &path,
            "--time-scale",
            time_scale,
            "--report",
            report.to_str().unwrap(),
        ],
        Duration::from_secs(300),
    );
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

    let sim_report = dir.join("sim.json");
    let sim = d.run(&["sim", &path, "--report", sim_report.to_str().unwrap()]);
    assert!(sim.status.success(), "{}", sim.stderr);
    let reference: Report =
        serde_json::from_str(&std::fs::read_to_string(&sim_report).unwrap()).unwrap();
    // Compared from the moment each starts to move: the launched vehicle
    // waits for its services to come up (in order, each after its
    // dependencies' first heartbeat) while the plant's clock already runs.
    let (start_l, start_r) = (moving_from(&launched), moving_from(&reference));
    let end = (launched.sim_time_s - start_l).min(reference.sim_time_s - start_r);
    let mut worst = 0.0f64;
    let mut t = 0.0;
    while t < end {
        if let (Some(a), Some(b)) = (
            at(&launched.trajectory, start_l + t),
            at(&reference.trajectory, start_r + t),
        ) {
            worst = worst.max((a[0] - b[0]).hypot(a[1] - b[1]));
        }
        t += 0.5;
    }
    eprintln!(
        "{scenario}: launch and sim at most {worst:.3} m apart over {end:.0} s (moving from {start_l:.2} s and {start_r:.2} s)"
    );
    assert!(
        worst < within_m,
        "{scenario}: launch and sim trajectories {worst:.2} m apart"
    );
    assert!(
        end > 0.9 * reference.sim_time_s,
        "both ran the mission: {end} s"
    );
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
#[ignore = "timing-sensitive under CI load: cargo test --release --test missions -- --ignored"]
fn launch_drives_the_short_mission_like_sim() {
    launch_drives_like_sim("launch-short", "5", 0.5);
}

/// The thesis' simulation-versus-experiment check (Figs. 5.17, 5.19, 5.21)
/// as processes against the reference simulation. Ignored by default: in
/// the dev build `cargo test` makes, the launched system falls behind its
/// 4x clock over the 200 s missions (its vehicle stops and waits where the
/// reference drives, once the person walked into it), while the release
/// binary drives them within 0.12, 0.07 and 0.34 m of `agv sim`. Run with
/// `cargo test --release --test missions -- --ignored`.
#[test]
#[ignore = "needs a release build: cargo test --release --test missions -- --ignored"]
fn launch_drives_thesis_static_like_sim() {
    launch_drives_like_sim("thesis-static", "4", 0.5);
}

#[test]
#[ignore = "needs a release build: cargo test --release --test missions -- --ignored"]
fn launch_drives_thesis_transversal_like_sim() {
    launch_drives_like_sim("thesis-transversal", "4", 0.5);
}

#[test]
#[ignore = "needs a release build: cargo test --release --test missions -- --ignored"]
fn launch_drives_thesis_longitudinal_like_sim() {
    launch_drives_like_sim("thesis-longitudinal", "4", 0.5);
}
