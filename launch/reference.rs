//! The reference simulation (`agv sim`): the world, the plant, the sensor
//! models, the tracker, the planner and the wheel controller in one
//! process, on simulated time, as fast as the CPU allows. The same
//! algorithms as the services, the same sensor geometry and noise as the
//! emulators, no protocol round trip and no shared memory: the yardstick
//! `agv launch` is compared against. Deterministic: time advances in fixed
//! 1 ms steps and every noise source is seeded from the scenario.
//!
//! Rates as on the vehicle: wheel loop and plant at 1 kHz, scans (and with
//! them tracker and planner) at 25 Hz, NAV-200 fixes at 10 Hz, the fused
//! pose as the wheel loop publishes it at 100 Hz.
use agv_nav200::locate::{measure, quality, solve};
use agv_planner::{Inputs as PlannerInputs, Planner, PlannerConfig};
use agv_shared::msg::{
    DriveCommand, FusedPose, Goal, Header, MissionState, MotorFeedback, NavPose, NavStatus,
    PoseStatus, ScanFrame, TrackList,
};
use agv_shared::noise::Noise;
use agv_shared::params::Params;
use agv_sim::Scenario;
use agv_sim::judge::{Judge, Report};
use agv_sim::sensors::{SCAN_BEAMS, ScannerMount, nav_bearing_sigma, scan_frame};
use agv_sim::tracking::TrackingScore;
use agv_tracker::segment::Pose as TrackerPose;
use agv_tracker::tracker::{Tracker, TrackerConfig};
use agv_wheels::controller::{Inputs as WheelInputs, LoopConfig, WheelController};
use agv_wheels::kinematics::{DiffDrive, Pose2, wrap_angle};
use agv_wheels::lqr::DesignError;
use agv_wheels::model::MotorModel;
use agv_wheels::plant::Plant;

const STEP_NS: u64 = 1_000_000;
const SCAN_EVERY: u64 = 40;
const NAV_EVERY: u64 = 100;
const POSE_EVERY: u64 = 10;
/// The judge looks at the true state at 100 Hz.
const JUDGE_EVERY: u64 = 10;

/// Where the LMS-151 sits (the launch files' default).
pub const LMS_MOUNT: ScannerMount = ScannerMount {
    x_m: 0.45,
    y_m: 0.0,
};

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
    mut progress: impl FnMut(&Progress),
) -> Result<(Report, MissionState), DesignError> {
    let wall = std::time::Instant::now();
    let start = Pose2 {
        x: scenario.start[0],
        y: scenario.start[1],
        heading: scenario.start_heading_rad,
    };
    let mut plant = Plant::new(
        MotorModel::from_params(&params.motor),
        DiffDrive::from_params(&params.vehicle),
        start,
    );
    let mut wheels = WheelController::new(params, LoopConfig::default())?;
    wheels.set_pose(0, start.x, start.y, start.heading);
    let mut tracker = Tracker::new(TrackerConfig::default());
    let mut planner = Planner::new(planner_config(scenario, params));
    let mut judge = Judge::new(
        scenario,
        params.vehicle.footprint_length_m,
        params.vehicle.footprint_width_m,
        "sim",
    );
    let mut score = TrackingScore::default();
    let reflectors: Vec<(f64, f64)> = scenario.reflectors.iter().map(|r| (r[0], r[1])).collect();
    let bearing_sigma = nav_bearing_sigma(scenario);
    // Same seeds as the world service: scans from the seed, NAV from
    // seed + 1; the encoders from seed + 2.
    let mut scan_noise = Noise::new(scenario.seed);
    let mut nav_noise = Noise::new(scenario.seed.wrapping_add(1));
    let mut encoder_noise = Noise::new(scenario.seed.wrapping_add(2));
    let goal = Goal {
        x_m: scenario.goal[0],
        y_m: scenario.goal[1],
        tolerance_m: scenario.goal_tolerance as f32,
        ..Goal::default()
    };

    let mut ranges = Box::new([0u16; SCAN_BEAMS]);
    let mut scan: Box<ScanFrame> = Box::default();
    let mut tracks: Box<TrackList> = Box::default();
    let mut have_scan = false;
    let mut nav: Option<NavPose> = None;
    let mut last_fix: Option<[f64; 3]> = None;
    let mut fused: Option<FusedPose> = None;
    let mut command: Option<DriveCommand> = None;
    let mut mission = MissionState::Idle;
    let mut seq = 0u64;
    let mut k = 0u64;
    loop {
        let now = k * STEP_NS;
        let t_s = now as f64 * 1e-9;
        let truth = plant.pose();
        let true_pose = (truth.x, truth.y, wrap_angle(truth.heading));
        if k.is_multiple_of(SCAN_EVERY) {
            seq += 1;
            scan_frame(
                scenario,
                LMS_MOUNT,
                true_pose,
                t_s,
                &mut scan_noise,
                &mut ranges,
                &mut scan,
            );
            scan.header = Header { seq, stamp_ns: now };
            have_scan = true;
            if let Some(p) = fused {
                let pose = TrackerPose {
                    x: p.x_m,
                    y: p.y_m,
                    heading: p.heading_rad,
                };
                tracker.step(&scan, pose, t_s, &mut tracks);
                tracks.header = Header { seq, stamp_ns: now };
                tracks.scan_seq = seq;
                tracks.pose_stamp_ns = p.header.stamp_ns;
                for t in tracks.tracks() {
                    tracing::trace!(
                        t_s,
                        id = t.id,
                        state = t.state,
                        class = t.class,
                        x = t.position_m[0],
                        y = t.position_m[1],
                        vx = t.velocity_mps[0],
                        vy = t.velocity_mps[1],
                        extent = t.extent_m[0],
                        "track"
                    );
                }
                score.observe(&scenario.obstacles, &tracks, t_s);
                judge.set_tracking(score.report());
            }
            let based_on = PlannerInputs {
                scan: Some(&scan),
                pose: fused.as_ref(),
                tracks: fused.is_some().then_some(&*tracks),
                goal: Some(&goal),
            };
            let decision = planner.step(&based_on, now);
            mission = decision.mission;
            tracing::debug!(
                t_s,
                x = truth.x,
                y = truth.y,
                speed = decision.speed,
                heading = decision.heading,
                mission = decision.mission.as_str(),
                behaviour = ?decision.behaviour,
                action = ?decision.action,
                hold = ?decision.hold,
                ttc = ?decision.time_to_collision_s,
                movers = decision.movers,
                "planner"
            );
            let mut cmd = decision.command(now, (0.3e9) as u64, &based_on, false);
            cmd.header.seq = seq;
            command = Some(cmd);
        }
        if k.is_multiple_of(NAV_EVERY) {
            let noise = &mut nav_noise;
            let obs = measure(&reflectors, truth.x, truth.y, truth.heading, || {
                noise.gaussian(bearing_sigma)
            });
            let fix = solve(&obs, last_fix);
            last_fix = fix.map(|f| [f.x, f.y, f.heading]);
            nav = Some(match fix {
                Some(f) => NavPose {
                    header: Header {
                        seq: k,
                        stamp_ns: now,
                    },
                    // The device reports mm.
                    x_m: (f.x * 1000.0).round() / 1000.0,
                    y_m: (f.y * 1000.0).round() / 1000.0,
                    heading_rad: wrap_angle(f.heading),
                    quality: quality(&f),
                    reflectors_used: f.used as u8,
                    status: NavStatus::Valid.into(),
                    ..NavPose::default()
                },
                None => NavPose {
                    header: Header {
                        seq: k,
                        stamp_ns: now,
                    },
                    status: NavStatus::NoPosition.into(),
                    ..NavPose::default()
                },
            });
        }
        let measured = plant.wheels();
        let relative = scenario.sensors.encoder_noise;
        let feedback = MotorFeedback {
            header: Header {
                seq: k,
                stamp_ns: now,
            },
            left_radps: (measured.left * (1.0 + encoder_noise.gaussian(relative))) as f32,
            right_radps: (measured.right * (1.0 + encoder_noise.gaussian(relative))) as f32,
            ..MotorFeedback::default()
        };
        let output = wheels.update(
            now,
            &WheelInputs {
                command: command.as_ref(),
                feedback: Some(&feedback),
                scan: have_scan.then_some(&*scan),
                nav: nav.as_ref(),
            },
        );
        if k.is_multiple_of(POSE_EVERY) {
            let (estimate, _) = wheels.fusion().estimate();
            fused = Some(FusedPose {
                header: Header {
                    seq: k,
                    stamp_ns: now,
                },
                x_m: estimate[0],
                y_m: estimate[1],
                heading_rad: wrap_angle(estimate[2]),
                v_mps: output.v,
                omega_radps: output.omega,
                status: PoseStatus::Tracking.into(),
                last_nav_stamp_ns: wheels.fusion().last_fix_ns(),
                ..FusedPose::default()
            });
        }
        let (v, omega) = plant.twist();
        if k.is_multiple_of(JUDGE_EVERY) {
            judge.observe(t_s, truth.x, truth.y, wrap_angle(truth.heading), v, omega);
            // Over at the goal, at the time limit, or once the planner has
            // given up and the vehicle stands.
            let given_up = mission == MissionState::Unreachable && v.abs() < 0.01;
            if judge.finished() || given_up {
                break;
            }
        }
        if k.is_multiple_of(1000) {
            progress(&Progress {
                t_s,
                limit_s: scenario.time_limit_s,
                x: truth.x,
                y: truth.y,
                v,
                to_goal_m: (scenario.goal[0] - truth.x).hypot(scenario.goal[1] - truth.y),
                tracks: tracks.count,
                mission,
            });
        }
        let (left, right) = if output.enabled {
            (output.voltages.left, output.voltages.right)
        } else {
            (0.0, 0.0)
        };
        plant.step(left, right, STEP_NS as f64 * 1e-9);
        k += 1;
    }
    Ok((judge.report(wall.elapsed().as_secs_f64()), mission))
}

/// The planner's settings for the vehicle: its footprint and limits.
pub fn vehicle_planner_config(params: &Params) -> PlannerConfig {
    let v = &params.vehicle;
    let mut config = PlannerConfig::default();
    config.footprint.half_length = v.footprint_length_m / 2.0;
    config.footprint.half_width = v.footprint_width_m / 2.0;
    config.cruise_mps = config.cruise_mps.min(v.max_speed_mps);
    config.policy.max_speed_mps = v.max_speed_mps;
    config.policy.accel_mps2 = v.max_accel_mps2;
    config.policy.decel_mps2 = v.stop_decel_mps2;
    config.policy.turn_rate_radps = v.max_turn_rate_radps;
    config
}

/// The planner's settings for a scenario on the vehicle: its cruise speed,
/// top speed, goal tolerance and planning range.
pub fn planner_config(scenario: &Scenario, params: &Params) -> PlannerConfig {
    let v = &params.vehicle;
    let mut config = vehicle_planner_config(params);
    config.cruise_mps = scenario.cruise_speed.min(v.max_speed_mps);
    config.goal_tolerance_m = scenario.goal_tolerance;
    config.range_m = scenario.sensors.lms_max_range_m;
    config.policy.max_speed_mps = scenario.max_speed.min(v.max_speed_mps);
    config
}
