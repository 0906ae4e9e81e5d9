//! The reference simulation (`agv sim`): the world, the plant, the sensor
//! devices, the tracker, the planner and the wheel loop in one process, on
//! simulated time, as fast as the CPU allows: the yardstick `agv launch`
//! is compared against. It is a scheduler over the services' own nodes
//! (`agv_wheels::node`, `agv_tracker::node`, `agv_planner::node`) and the
//! drivers' own conversions ([`devices`]), handing samples over on an
//! in-process [`bus`]; it makes no sample itself. Deterministic: time
//! advances in fixed 1 ms steps and every noise source is seeded from the
//! scenario as in the launched world.
//!
//! Rates as launched: wheel loop and plant at 1 kHz, scans at the LMS-151's
//! 25 Hz (each answered by the tracker and the planner at once), NAV-200
//! fixes on its 125 ms measurement cycle, the wheel state and fused pose at
//! 100 Hz, the judge at 100 Hz.
pub mod bus;
pub mod devices;

use agv_planner::PlannerConfig;
use agv_planner::node::PlannerNode;
use agv_shared::msg::{Goal, MissionState};
use agv_shared::params::Params;
use agv_shared::topics;
use agv_sim::Scenario;
use agv_sim::judge::{Judge, Report};
use agv_sim::sensors::Encoders;
use agv_sim::tracking::TrackingScore;
use agv_tracker::node::TrackerNode;
use agv_tracker::tracker::TrackerConfig;
use agv_wheels::controller::{LoopConfig, WheelController};
use agv_wheels::kinematics::{DiffDrive, Pose2, wrap_angle};
use agv_wheels::lqr::DesignError;
use agv_wheels::model::MotorModel;
use agv_wheels::node::{LoopTiming, PERIOD_NS, PUBLISH_EVERY, WheelsNode};
use agv_wheels::plant::Plant;
use bus::{NoTap, Tap, Wire};

/// The judge looks at the true state at 100 Hz.
const JUDGE_EVERY: u64 = 10;

/// What the progress callback is shown, about once per simulated second.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Progress {
    /// Simulated time, s.
    pub t_s: f64,
    /// The scenario's time limit, s.
    pub limit_s: f64,
    /// True pose.
    pub x: f64,
    /// True pose.
    pub y: f64,
    /// Forward speed, m/s.
    pub v: f64,
    /// Distance to the goal, m.
    pub to_goal_m: f64,
    /// Tracks in the last list.
    pub tracks: u32,
    /// The planner's mission state.
    pub mission: MissionState,
}

/// Runs `scenario` to the goal or its time limit.
pub fn run(
    scenario: &Scenario,
    params: &Params,
    progress: impl FnMut(&Progress),
) -> Result<(Report, MissionState), DesignError> {
    run_tapped(scenario, params, progress, &mut NoTap)
}

/// The nodes and devices of one run.
struct Vehicle {
    plant: Plant,
    encoders: Encoders,
    wheels: Box<WheelsNode>,
    tracker: Box<TrackerNode>,
    planner: Box<PlannerNode>,
    lms: devices::Lms,
    nav: devices::Nav,
}

impl Vehicle {
    fn new(scenario: &Scenario, params: &Params) -> Result<Self, DesignError> {
        let start = Pose2 {
            x: scenario.start[0],
            y: scenario.start[1],
            heading: scenario.start_heading_rad,
        };
        let plant = Plant::new(
            MotorModel::from_params(&params.motor),
            DiffDrive::from_params(&params.vehicle),
            start,
        );
        let mut controller = WheelController::new(params, LoopConfig::from_params(&params.wheels))?;
        controller.set_pose(0, start.x, start.y, start.heading);
        let config = PlannerConfig::from_params(params);
        let goal = Goal {
            x_m: scenario.goal[0],
            y_m: scenario.goal[1],
            tolerance_m: config.goal_tolerance_m as f32,
            ..Goal::default()
        };
        Ok(Self {
            plant,
            encoders: Encoders::of(scenario),
            wheels: Box::new(WheelsNode::new(controller)),
            tracker: Box::new(TrackerNode::new(
                TrackerConfig::from_params(&params.tracker),
                params.tracker.pose_tolerance_ms * 1_000_000,
            )),
            planner: Box::new(PlannerNode::new(config, Some(goal))),
            lms: devices::Lms::new(scenario, params),
            nav: devices::Nav::new(scenario, params),
        })
    }
}

/// The in-process topics.
struct Wires {
    scan: Wire<agv_shared::msg::ScanFrame>,
    nav: Wire<agv_shared::msg::NavPose>,
    fused: Wire<agv_shared::msg::FusedPose>,
    truth: Wire<agv_shared::msg::FusedPose>,
    tracks: Wire<agv_shared::msg::TrackList>,
    command: Wire<agv_shared::msg::DriveCommand>,
    state: Wire<agv_shared::msg::WheelState>,
}

impl Wires {
    fn new() -> Self {
        Self {
            scan: Wire::new(&topics::SCAN_FRONT),
            nav: Wire::new(&topics::POSE_NAV),
            fused: Wire::new(&topics::POSE_FUSED),
            truth: Wire::new(&topics::POSE_TRUE),
            tracks: Wire::new(&topics::TRACKS),
            command: Wire::new(&topics::DRIVE_COMMAND),
            state: Wire::new(&topics::WHEELS_STATE),
        }
    }
}

/// Runs `scenario` (tuned by the scenario, as launched) with every
/// published sample shown to `tap`.
pub fn run_tapped(
    scenario: &Scenario,
    params: &Params,
    mut progress: impl FnMut(&Progress),
    tap: &mut impl Tap,
) -> Result<(Report, MissionState), DesignError> {
    let wall = std::time::Instant::now();
    let params = agv_sim::tuning::params_for(scenario, params);
    let mut v = Vehicle::new(scenario, &params)?;
    let mut wires = Wires::new();
    let mut judge = Judge::new(
        scenario,
        params.vehicle.footprint_length_m,
        params.vehicle.footprint_width_m,
        "sim",
    );
    let mut score = TrackingScore::default();
    let mut mission = MissionState::Idle;
    let mut tracks_listed = 0u32;
    for k in 0u64.. {
        let now = k * PERIOD_NS;
        let t_s = now as f64 * 1e-9;
        let pose = v.plant.pose();
        let truth = ((pose.x, pose.y, wrap_angle(pose.heading)), t_s);
        // The plant's feedback for this step, then the devices.
        let wheels = v.plant.wheels();
        let feedback = v.encoders.feedback((wheels.left, wheels.right), 0, now);
        v.wheels.on_feedback(&feedback);
        if let Some(scan) = v.lms.poll(scenario, truth, now) {
            let scan = wires.scan.carry(*scan, tap);
            v.wheels.on_scan(&scan);
            v.planner.on_scan(&scan);
            if let Ok(list) = v.tracker.on_scan(&scan) {
                let list = wires.tracks.carry(*list, tap);
                tracks_listed = list.count;
                score.observe(&scenario.obstacles, &list, t_s);
                judge.set_tracking(score.report());
                v.planner.on_tracks(&list);
            }
            let cycle = v.planner.tick(now);
            mission = cycle.decision.mission;
            trace_decision(t_s, &cycle.decision);
            let command = wires.command.carry(cycle.command, tap);
            v.wheels.on_command(&command);
        }
        if let Some(fix) = v.nav.poll(truth, now) {
            let fix = wires.nav.carry(fix, tap);
            v.wheels.on_nav(&fix);
        }
        let motor = v.wheels.tick(now, true);
        if (k + 1).is_multiple_of(PUBLISH_EVERY) {
            let fused = wires.fused.carry(v.wheels.fused_pose(now), tap);
            v.tracker.on_pose(&fused);
            v.planner.on_pose(&fused);
            wires
                .state
                .carry(v.wheels.state(now, &LoopTiming::default()), tap);
        }
        let (speed, _) = v.plant.twist();
        if k.is_multiple_of(JUDGE_EVERY) {
            let truth = wires.truth.carry(v.plant.truth(now), tap);
            judge.observe(
                t_s,
                truth.x_m,
                truth.y_m,
                truth.heading_rad,
                truth.v_mps,
                truth.omega_radps,
            );
            // Over at the goal, at the time limit, or once the planner has
            // given up and the vehicle stands.
            let given_up = mission == MissionState::Unreachable && speed.abs() < 0.01;
            if judge.finished() || given_up {
                break;
            }
        }
        if k.is_multiple_of(1000) {
            progress(&Progress {
                t_s,
                limit_s: scenario.time_limit_s,
                x: pose.x,
                y: pose.y,
                v: speed,
                to_goal_m: (scenario.goal[0] - pose.x).hypot(scenario.goal[1] - pose.y),
                tracks: tracks_listed,
                mission,
            });
        }
        let (left, right) = Plant::applied(Some(&motor), now);
        v.plant.step(left, right, PERIOD_NS as f64 * 1e-9);
    }
    Ok((judge.report(wall.elapsed().as_secs_f64()), mission))
}

fn trace_decision(t_s: f64, d: &agv_planner::Decision) {
    tracing::debug!(
        t_s,
        speed = d.speed,
        heading = d.heading,
        mission = d.mission.as_str(),
        behaviour = ?d.behaviour,
        action = ?d.action,
        hold = ?d.hold,
        ttc = ?d.time_to_collision_s,
        movers = d.movers,
        "planner"
    );
}
