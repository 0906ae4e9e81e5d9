//! The planner and its node, by behaviour: what a maintainer must not
//! break. Each test builds the inputs a process would have (a scan, a
//! fused pose, a track list, a goal) and looks at the decision.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use agv_planner::node::PlannerNode;
use agv_planner::planner::Hold;
use agv_planner::{Inputs, Planner, PlannerConfig};
use agv_shared::msg::{
    BeamStatus, CommandOrigin, DriveMode, FusedPose, Goal, Header, MissionState, PoseStatus,
    SCAN_CAPACITY, ScanFrame, TrackList, inputs,
};

const S: u64 = 1_000_000_000;

/// A 270 deg scan at `stamp_ns` with no echo anywhere: nothing in range.
fn empty_scan(seq: u64, stamp_ns: u64) -> Box<ScanFrame> {
    let mut scan = Box::<ScanFrame>::default();
    scan.header = Header { seq, stamp_ns };
    scan.scan_frequency_hz = 25.0;
    scan.start_angle_rad = (-135f32).to_radians();
    scan.angle_step_rad = 0.25f32.to_radians();
    scan.range_max_m = 20.0;
    scan.mount_x_m = 0.45;
    scan.count = SCAN_CAPACITY as u32;
    scan.beam_status = [BeamStatus::NoEcho as u8; SCAN_CAPACITY];
    scan
}

/// The same scan with a wall across the way: every beam within 30 deg of
/// straight ahead returns at `range_m`.
fn wall_ahead(seq: u64, stamp_ns: u64, range_m: f32) -> Box<ScanFrame> {
    let mut scan = empty_scan(seq, stamp_ns);
    for i in 0..SCAN_CAPACITY {
        let angle = scan.start_angle_rad + i as f32 * scan.angle_step_rad;
        if angle.abs() < 30f32.to_radians() {
            scan.beam_status[i] = BeamStatus::Valid as u8;
            scan.ranges_m[i] = range_m / angle.cos();
        }
    }
    scan
}

/// At the origin facing +x, at rest, with a fresh NAV-200 fix.
fn pose_at(stamp_ns: u64) -> FusedPose {
    FusedPose {
        header: Header { seq: 0, stamp_ns },
        status: PoseStatus::Tracking.into(),
        last_nav_stamp_ns: stamp_ns,
        ..FusedPose::default()
    }
}

fn tracks_of(scan: &ScanFrame, pose: &FusedPose) -> Box<TrackList> {
    let mut list = Box::<TrackList>::default();
    list.header = scan.header;
    list.scan_seq = scan.header.seq;
    list.pose_stamp_ns = pose.header.stamp_ns;
    list
}

fn goal_at(x_m: f64, y_m: f64) -> Goal {
    Goal {
        x_m,
        y_m,
        tolerance_m: 0.25,
        ..Goal::default()
    }
}

/// Fresh inputs at `now`.
struct World {
    scan: Box<ScanFrame>,
    pose: FusedPose,
    tracks: Box<TrackList>,
    goal: Goal,
}

impl World {
    fn at(now: u64) -> Self {
        let scan = empty_scan(1, now);
        let pose = pose_at(now);
        let tracks = tracks_of(&scan, &pose);
        Self {
            scan,
            pose,
            tracks,
            goal: goal_at(10.0, 0.0),
        }
    }

    fn inputs(&self) -> Inputs<'_> {
        Inputs {
            scan: Some(&self.scan),
            pose: Some(&self.pose),
            tracks: Some(&self.tracks),
            goal: Some(&self.goal),
            leg: Default::default(),
        }
    }
}

#[test]
fn without_a_goal_the_vehicle_is_idle_and_held() {
    let mut planner = Planner::new(PlannerConfig::default());
    let w = World::at(S);
    let d = planner.step(
        &Inputs {
            goal: None,
            ..w.inputs()
        },
        S,
    );
    assert_eq!(
        (d.mission, d.mode, d.hold),
        (MissionState::Idle, DriveMode::Stop, Some(Hold::NoGoal))
    );
    let nan = goal_at(f64::NAN, 0.0);
    let d = planner.step(
        &Inputs {
            goal: Some(&nan),
            ..w.inputs()
        },
        S,
    );
    assert_eq!(d.hold, Some(Hold::NoGoal));
}

#[test]
fn a_free_way_drives_straight_to_the_goal() {
    let mut planner = Planner::new(PlannerConfig::default());
    let w = World::at(S);
    let d = planner.step(&w.inputs(), S);
    assert_eq!(
        (d.mission, d.mode, d.hold),
        (MissionState::Driving, DriveMode::Drive, None)
    );
    assert!(d.heading.abs() < 1e-6, "heading {}", d.heading);
    assert!(d.speed > 0.0, "speed {}", d.speed);
}

#[test]
fn stale_tracks_hold_the_vehicle() {
    let mut planner = Planner::new(PlannerConfig::default());
    let mut w = World::at(S);
    w.tracks.header.stamp_ns = S - S * 6 / 10;
    let d = planner.step(&w.inputs(), S);
    assert_eq!(
        (d.mission, d.mode, d.hold),
        (MissionState::Waiting, DriveMode::Stop, Some(Hold::Tracks))
    );
    let d = planner.step(
        &Inputs {
            tracks: None,
            ..w.inputs()
        },
        S,
    );
    assert_eq!(d.hold, Some(Hold::Tracks));
}

#[test]
fn a_stale_or_uninitialised_pose_holds_the_vehicle() {
    let mut planner = Planner::new(PlannerConfig::default());
    let mut w = World::at(S);
    w.pose.header.stamp_ns = S - S / 2;
    assert_eq!(planner.step(&w.inputs(), S).hold, Some(Hold::Pose));
    let mut w = World::at(S);
    w.pose.status = PoseStatus::Uninitialised.into();
    assert_eq!(planner.step(&w.inputs(), S).hold, Some(Hold::Pose));
    let mut w = World::at(S);
    w.pose.x_m = f64::INFINITY;
    assert_eq!(planner.step(&w.inputs(), S).hold, Some(Hold::Pose));
}

#[test]
fn a_stale_scan_holds_the_vehicle() {
    let mut planner = Planner::new(PlannerConfig::default());
    let mut w = World::at(S);
    w.scan.header.stamp_ns = S - S / 2;
    assert_eq!(planner.step(&w.inputs(), S).hold, Some(Hold::Scan));
}

#[test]
fn without_a_nav_fix_for_a_second_the_vehicle_drives_at_dead_reckoning_speed() {
    let config = PlannerConfig::default();
    let mut planner = Planner::new(config);
    let mut w = World::at(3 * S);
    w.pose.last_nav_stamp_ns = S;
    let d = planner.step(&w.inputs(), 3 * S);
    assert_eq!(d.mode, DriveMode::Drive);
    assert!(
        d.speed <= config.dead_reckoning_mps + 1e-9,
        "speed {}",
        d.speed
    );
}

#[test]
fn at_rest_within_the_tolerance_is_arrived_and_a_new_goal_clears_it() {
    let mut planner = Planner::new(PlannerConfig::default());
    let mut w = World::at(S);
    w.goal = goal_at(0.1, 0.0);
    assert_eq!(planner.step(&w.inputs(), S).mission, MissionState::Arrived);
    // Arrived holds, whatever the inputs do next ...
    assert_eq!(
        planner
            .step(
                &Inputs {
                    tracks: None,
                    ..w.inputs()
                },
                S
            )
            .mission,
        MissionState::Arrived
    );
    // ... until another goal.
    w.goal = goal_at(10.0, 0.0);
    assert_eq!(planner.step(&w.inputs(), S).mission, MissionState::Driving);
}

#[test]
fn a_wall_across_the_way_turns_the_vehicle_off_the_straight_line() {
    let mut planner = Planner::new(PlannerConfig::default());
    let mut w = World::at(S);
    w.scan = wall_ahead(1, S, 2.0);
    w.tracks = tracks_of(&w.scan, &w.pose);
    let d = planner.step(&w.inputs(), S);
    assert_eq!(d.mission, MissionState::Avoiding);
    assert!(
        d.heading.abs() > 10f64.to_radians(),
        "heading {:.1} deg",
        d.heading.to_degrees()
    );
}

#[test]
fn commands_name_their_inputs_and_are_valid_for_the_configured_time() {
    let config = PlannerConfig::default();
    let mut planner = Planner::new(config);
    let w = World::at(S);
    let inputs_used = w.inputs();
    let command = planner
        .step(&inputs_used, S)
        .command(S, 300_000_000, &inputs_used, true);
    assert_eq!(command.valid_until_ns, S + 300_000_000);
    assert_eq!(
        command.inputs,
        inputs::SCAN | inputs::POSE | inputs::TRACKS | inputs::GOAL
    );
    assert_eq!((command.source_stamp_ns, command.pose_stamp_ns), (S, S));
    assert_eq!(command.origin(), CommandOrigin::Planner);
}

// The node.

fn node() -> PlannerNode {
    PlannerNode::new(PlannerConfig::default(), Some(goal_at(10.0, 0.0)))
}

#[test]
fn a_track_list_is_decided_with_the_scan_and_pose_it_came_from_not_newer_ones() {
    let mut n = node();
    let (scan, pose) = (empty_scan(4, S), pose_at(S - 5_000_000));
    n.on_scan(&scan);
    n.on_pose(&pose);
    // A newer scan and pose arrive before the tracker's list for the old.
    n.on_scan(&wall_ahead(5, S + 40_000_000, 2.0));
    n.on_pose(&pose_at(S + 35_000_000));
    n.on_tracks(&tracks_of(&scan, &pose));
    let c = n.tick(S + 45_000_000);
    assert_eq!(
        c.command.source_stamp_ns, S,
        "decided on the tracks' own scan"
    );
    assert_eq!(
        c.command.pose_stamp_ns,
        S - 5_000_000,
        "and on the tracks' own pose"
    );
    assert_eq!(c.decision.mode, DriveMode::Drive);
}

#[test]
fn a_track_list_whose_scan_is_gone_holds_the_vehicle() {
    let mut n = node();
    let pose = pose_at(S);
    n.on_pose(&pose);
    n.on_scan(&empty_scan(9, S + 40_000_000));
    n.on_tracks(&tracks_of(&empty_scan(8, S), &pose));
    assert_eq!(n.tick(S + 45_000_000).decision.hold, Some(Hold::Scan));
}

#[test]
fn without_track_lists_the_node_holds_for_them() {
    let mut n = node();
    n.on_scan(&empty_scan(1, S));
    n.on_pose(&pose_at(S));
    assert_eq!(n.tick(S).decision.hold, Some(Hold::Tracks));
}

#[test]
fn a_goal_sample_replaces_the_fallback_and_a_non_finite_one_is_refused() {
    let mut n = node();
    assert!(n.on_goal(&goal_at(3.0, 4.0)));
    assert!(!n.on_goal(&goal_at(f64::NAN, 1.0)));
    assert!(!n.on_goal(&goal_at(1.0, f64::INFINITY)));
    let goal = n.goal().expect("a goal");
    assert_eq!((goal.x_m, goal.y_m), (3.0, 4.0));
    let (scan, pose) = (empty_scan(1, S), pose_at(S));
    n.on_scan(&scan);
    n.on_pose(&pose);
    n.on_tracks(&tracks_of(&scan, &pose));
    assert_ne!(
        n.tick(S).command.inputs & inputs::GOAL,
        0,
        "the command names the goal sample"
    );
}

#[test]
fn node_commands_are_valid_for_the_configured_time_and_the_last_is_an_explicit_stop() {
    let config = PlannerConfig {
        command_valid_s: 0.2,
        ..PlannerConfig::default()
    };
    let mut n = PlannerNode::new(config, Some(goal_at(10.0, 0.0)));
    let c = n.tick(S).command;
    assert_eq!(c.valid_until_ns - c.header.stamp_ns, 200_000_000);
    let stop = n.stop_command(2 * S);
    assert_eq!(
        (stop.origin(), stop.valid_until_ns),
        (CommandOrigin::Stop, 2 * S + 200_000_000)
    );
}

#[test]
fn a_track_list_older_than_the_scans_kept_holds_rather_than_pairing_wrongly() {
    let mut n = node();
    let (old, pose) = (empty_scan(1, S), pose_at(S));
    n.on_scan(&old);
    n.on_pose(&pose);
    // Eight newer scans push the old one out of the ring.
    for k in 2..10u64 {
        n.on_scan(&empty_scan(k, S + k * 40_000_000));
    }
    n.on_tracks(&tracks_of(&old, &pose));
    assert_eq!(n.tick(S + 50_000_000).decision.hold, Some(Hold::Scan));
    // The newest eight are all still there.
    let newest = empty_scan(9, S + 9 * 40_000_000);
    n.on_pose(&pose_at(S + 9 * 40_000_000));
    n.on_tracks(&tracks_of(&newest, &pose_at(S + 9 * 40_000_000)));
    assert_eq!(n.tick(S + 9 * 40_000_000).decision.hold, None);
}
