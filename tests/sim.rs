//! The reference simulation judged on the thesis scenarios and on our own:
//! the planner must reach every goal without a collision and with room to
//! spare, behave as the thesis did with a crossing and an oncoming person,
//! and the same seed must give the same trajectory.
use agv::reference;
use agv_shared::msg::MissionState;
use agv_shared::params::Params;
use agv_sim::Scenario;
use agv_sim::judge::Report;
use std::path::PathBuf;

use crate::util::harness::TestDomain;
use crate::util::passages;

fn scenario(name: &str) -> Scenario {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/scenarios")
        .join(format!("{name}.toml"));
    Scenario::load(&path).expect("scenario loads")
}

fn run(name: &str) -> (Report, MissionState) {
    reference::run(&scenario(name), &Params::default(), |_| {}).expect("servo design")
}

/// Goal reached, nothing touched, at least 0.2 m from everything.
fn assert_success(name: &str) -> Report {
    let (r, mission) = run(name);
    assert!(r.reached_goal, "{}", r.summary());
    assert!(!r.collided, "{}", r.summary());
    assert!(r.min_clearance_m >= 0.2, "{}", r.summary());
    assert!(r.sim_time_s < r.trajectory.last().map_or(0.0, |p| p[0]) + 0.2);
    assert!(
        matches!(mission, MissionState::Driving | MissionState::Arrived),
        "{mission}"
    );
    r
}

/// Issue #5's accuracy: the moving person tracked within 5 cm and 5 cm/s
/// (RMS, after each track's first second), no identity switch, no false
/// track.
fn assert_tracked_within_5_cm(r: &Report) {
    let t = r.tracking.as_ref().expect("the run scores its tracks");
    let (pos, vel) = (
        t.position_rmse_m.expect("the person was tracked"),
        t.velocity_rmse_mps.expect("the person was tracked"),
    );
    assert!(pos < 0.05 && vel < 0.05, "{pos:.3} m, {vel:.3} m/s");
    assert_eq!((t.id_switches, t.false_tracks), (0, 0), "{t:?}");
}

/// The trajectory samples between two times.
fn between(r: &Report, from: f64, to: f64) -> impl Iterator<Item = &[f64; 6]> {
    r.trajectory
        .iter()
        .filter(move |p| p[0] >= from && p[0] <= to)
}

#[test]
fn thesis_static_goes_round_both_boxes() {
    let r = assert_success("thesis-static");
    // Round the first box below it (its lower edge is y = 0) and the
    // second above it (its upper edge is y = -2).
    let near = |x: f64| {
        r.trajectory
            .iter()
            .min_by(|a, b| (a[1] - x).abs().total_cmp(&(b[1] - x).abs()))
            .map(|p| p[2])
            .expect("trajectory")
    };
    assert!(near(-18.0) < -0.3, "below box 1: y = {}", near(-18.0));
    assert!(near(12.0) > -1.7, "above box 2: y = {}", near(12.0));
}

#[test]
fn thesis_transversal_gives_way_to_the_crossing_person() {
    let r = assert_success("thesis-transversal");
    // The person crosses y = 0 at x = 0 around t = 98 s: the vehicle slows
    // down or stops for it, then goes on at cruise speed.
    let slowest = between(&r, 78.0, 110.0)
        .map(|p| p[4])
        .fold(f64::INFINITY, f64::min);
    assert!(
        r.stops > 0 || slowest < 0.2,
        "no stop and no dip: slowest {slowest} m/s"
    );
    let later = between(&r, 120.0, 180.0).map(|p| p[4]).fold(0.0, f64::max);
    assert!(later > 0.24, "back to cruise: {later}");
    assert_tracked_within_5_cm(&r);
}

#[test]
fn thesis_longitudinal_steers_round_the_oncoming_person() {
    let r = assert_success("thesis-longitudinal");
    let widest = r.trajectory.iter().map(|p| p[2].abs()).fold(0.0, f64::max);
    assert!(widest > 0.8, "steered aside by {widest} m only");
    // Seen head-on, beside and leaving the field of view behind.
    assert_tracked_within_5_cm(&r);
}

#[test]
fn clutter_is_threaded() {
    assert_success("clutter");
}

#[test]
fn three_people_at_once() {
    assert_success("people");
}

#[test]
fn the_u_shaped_bay_does_not_trap_it() {
    assert_success("u-trap");
}

#[test]
fn the_aisle_with_a_pallet_and_a_person() {
    assert_success("corridor");
}

#[test]
fn in_the_aisle_the_slow_cart_is_followed_at_a_headway_not_driven_round() {
    passages::assert_followed_the_cart(&assert_success("aisle-slow-cart"));
}

#[test]
fn in_the_corridor_it_stands_aside_parallel_for_the_person_head_on() {
    passages::assert_stood_aside_parallel(&assert_success("corridor-head-on"));
}

#[test]
fn a_person_who_walks_into_the_corridor_and_stands_is_passed_not_parked_before() {
    let r = assert_success("corridor-person-stands");
    // The person stands at (3, 0.6) from 35 s: static geometry, passed
    // with room, never waited for.
    passages::assert_never_stood_in_the_path(&r, 0.6, |t| 13.0 - 0.4 * (t - 10.0).clamp(0.0, 25.0));
    assert!(r.waiting_s < 1.0, "{}", r.summary());
}

#[test]
fn through_the_door_straight_and_near_its_centre_after_the_person() {
    let r = assert_success("door-person");
    let person_x = |t: f64| 9.0 - 0.4 * (t - 20.0).clamp(0.0, 60.0);
    passages::assert_never_stood_in_the_path(&r, 0.2, person_x);
    // In the door (the wall is 0.4 m thick at x = 0, the door |y| < 1).
    let mut through = 0;
    for p in r.trajectory.iter().filter(|p| p[1].abs() < 0.5) {
        through += 1;
        assert!(p[2].abs() < 0.3, "off the door's centre at {p:?}");
        assert!(
            p[3].abs() < 15f64.to_radians(),
            "askew in the door at {p:?}"
        );
        assert!(
            person_x(p[0]) < p[1],
            "in the door before the person at {p:?}"
        );
    }
    assert!(through > 3, "drove through the door");
}

#[test]
fn a_door_just_wider_than_the_vehicle_is_driven_through_centred_and_straight() {
    passages::assert_through_the_narrow_door(&assert_success("door-narrow"));
}

#[test]
fn in_two_way_traffic_the_cart_ahead_is_followed_and_the_people_let_by() {
    passages::assert_two_way_traffic_handled(&assert_success("corridor-two-way"));
}

#[test]
fn someone_fast_through_the_door_is_stood_aside_for_on_open_floor_not_stood_before() {
    // At 1.2 m/s the thesis' policy has nothing safe left by 8 m; before,
    // the vehicle stood turned across the person's way until they walked
    // into it. It passes with 0.43 m; with other seeds and start times
    // with as little as 0.25 m, below the 0.3 m yielding keeps where there
    // is time (docs/planning.md).
    let r = assert_success("door-person-fast");
    let person_x = |t: f64| 9.0 - 1.2 * (t - 20.0).clamp(0.0, 60.0);
    passages::assert_never_stood_in_the_path(&r, 0.2, person_x);
    // It did stand aside (not merely pass before they came): at rest, a
    // metre or more off their line, while they were up to 8 m ahead.
    let stood_aside = r
        .trajectory
        .iter()
        .filter(|p| {
            let ahead = person_x(p[0]) - p[1];
            p[4].abs() < 0.02 && (p[2] - 0.2).abs() > 0.8 && (0.0..8.0).contains(&ahead)
        })
        .count();
    assert!(stood_aside > 10, "stood aside for {stood_aside} samples");
}

#[test]
fn behind_a_cart_that_stops_in_the_aisle_it_waits_inside_the_aisle() {
    let r = assert_success("aisle-cart-stops");
    for p in r.trajectory.iter().filter(|p| p[1].abs() < 12.0) {
        assert!(p[2].abs() < 1.2, "left the aisle at {p:?}: {}", r.summary());
    }
    // It waited behind the cart (20 s at x = 0) instead of driving round
    // the racks or back out (53 m before it kept the stopped cart).
    assert!(r.path_length_m < 31.0, "{}", r.summary());
    assert!(r.waiting_s > 10.0, "{}", r.summary());
}

#[test]
fn a_goal_in_a_closed_pen_is_reported_unreachable() {
    let (r, mission) = run("unreachable");
    assert_eq!(mission, MissionState::Unreachable, "{}", r.summary());
    assert!(!r.reached_goal && !r.collided, "{}", r.summary());
    assert!(r.min_clearance_m >= 0.2, "{}", r.summary());
}

#[test]
fn the_same_seed_gives_the_same_run() {
    let a = run("thesis-transversal").0;
    let b = run("thesis-transversal").0;
    assert_eq!(a.trajectory, b.trajectory);
    assert_eq!(a.tracking, b.tracking);
    let mut other = scenario("thesis-transversal");
    other.seed += 1;
    let c = reference::run(&other, &Params::default(), |_| {})
        .expect("design")
        .0;
    assert_ne!(a.trajectory, c.trajectory, "the seed reaches the noise");
}

#[test]
fn agv_sim_writes_the_report_and_says_how_it_went() {
    let d = TestDomain::new("sim-cli");
    let dir = std::env::temp_dir().join(format!("agv-sim-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let report = dir.join("report.json");
    let path = format!(
        "{}/tests/scenarios/thesis-static.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let out = d.run(&["sim", &path, "--report", report.to_str().unwrap()]);
    assert!(out.status.success(), "{}", out.stderr);
    assert!(
        out.stdout.contains("thesis-static (sim): goal reached"),
        "{}",
        out.stdout
    );
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    assert_eq!(r["format"], 1);
    assert_eq!(r["mode"], "sim");
    assert_eq!(r["reached_goal"], true);
    let ratio = r["time_ratio"].as_f64().expect("a time ratio");
    assert!((1.0..1.2).contains(&ratio), "{ratio}");
    assert!(r["waiting_s"].as_f64().is_some_and(|w| w >= 0.0), "{r}");
    assert!(
        out.stdout.contains("x the straight line at cruise") && out.stdout.contains("waited"),
        "{}",
        out.stdout
    );
    assert!(
        r["trajectory"].as_array().unwrap().len() > 1900,
        "10 Hz over 200 s"
    );

    let pen = format!(
        "{}/tests/scenarios/unreachable.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let out = d.run(&["sim", &pen]);
    assert_eq!(out.status.code(), Some(2), "goal not reached is exit 2");
    assert!(
        out.stdout.contains("[planner: unreachable]"),
        "{}",
        out.stdout
    );

    let bad = dir.join("bad.toml");
    std::fs::write(
        &bad,
        "format = 1\nname = \"x\"\n[agv]\nstart = [0.0, 0.0]\ngoal = [1.0]\n",
    )
    .unwrap();
    let out = d.run(&["sim", bad.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1), "a bad scenario is exit 1");
    assert!(
        out.stderr.contains("line 5"),
        "names the line: {}",
        out.stderr
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
