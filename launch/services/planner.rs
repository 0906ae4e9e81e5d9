//! `agv run planner`: one planner cycle per track list (the tracker
//! publishes one per scan, so this is a cycle per scan, 25 Hz), with the
//! latest scan, fused pose and goal; publishes the drive command (mode,
//! speed, heading, mission state). Without track lists it still publishes,
//! every 20 ms: a stop, because a stale source means stop.
//!
//! The goal: the newest on the `goal` topic (`agv goal X Y`), else
//! `--goal X,Y`, else the scenario's (`--scenario`).
use crate::cli::{Common, PlannerArgs};
use crate::context::Context;
use crate::exit::{self, Failure, Outcome};
use agv_planner::planner::{Hold, PlannerConfig};
use agv_planner::{Inputs, Planner};
use agv_shared::clock::{Clock, Stamp};
use agv_shared::heartbeat::HeartbeatSender;
use agv_shared::msg::{Goal, ScanFrame, ServiceState, TrackList};
use agv_shared::params::Params;
use agv_shared::topics;
use agv_shared::transport::{Input, Publisher, Subscriber, Wake, wait_loop};
use core::ops::ControlFlow;
use core::time::Duration;

/// The planner's configuration and the goal it falls back on, from its
/// arguments (shared with `agv replay`, which must configure it the same).
pub fn configure(args: &PlannerArgs) -> Result<(PlannerConfig, Option<Goal>), Failure> {
    let params = match &args.params {
        Some(path) => Params::load(path).map_err(exit::config)?,
        None => Params::default(),
    };
    let scenario = match &args.scenario {
        Some(path) => Some(agv_sim::Scenario::load(path).map_err(exit::config)?),
        None => None,
    };
    let config = match &scenario {
        Some(s) => crate::reference::planner_config(s, &params),
        None => crate::reference::vehicle_planner_config(&params),
    };
    let fallback_goal = args
        .goal
        .or(scenario.as_ref().map(|s| (s.goal[0], s.goal[1])))
        .map(|(x, y)| Goal {
            x_m: x,
            y_m: y,
            tolerance_m: config.goal_tolerance_m as f32,
            ..Goal::default()
        });
    Ok((config, fallback_goal))
}

/// Runs until SIGINT/SIGTERM.
pub fn run(common: &Common, args: &PlannerArgs) -> Outcome {
    let (config, fallback_goal) = configure(args)?;
    let ctx = Context::open(common, "planner")?;
    let tracks = Subscriber::new(&ctx.node, &topics::TRACKS).map_err(exit::runtime)?;
    let scans = Subscriber::polling(&ctx.node, &topics::SCAN_FRONT).map_err(exit::runtime)?;
    let poses = Subscriber::polling(&ctx.node, &topics::POSE_FUSED).map_err(exit::runtime)?;
    let goals = Subscriber::polling(&ctx.node, &topics::GOAL).map_err(exit::runtime)?;
    let mut commands = Publisher::new(&ctx.node, &topics::DRIVE_COMMAND).map_err(exit::runtime)?;
    let mut heartbeat = HeartbeatSender::new(&ctx.node, "planner").map_err(exit::runtime)?;
    let mut planner = Planner::new(config);
    let mut scan: Box<ScanFrame> = Box::default();
    let mut have_scan = false;
    let mut list: Box<TrackList> = Box::default();
    let mut have_tracks = false;
    let mut goal = fallback_goal;
    let mut goal_from_topic = false;
    let mut pose = None;
    let valid_for = Duration::from_secs_f64(config.command_valid_s);
    let (mut cycles, mut errors) = (0u64, 0u64);
    let mut last_mission = None;
    let mut failure = None;
    tracing::info!(goal = ?goal.map(|g| (g.x_m, g.y_m)), "planner running");

    let mut last_cycle = std::time::Instant::now();
    wait_loop(
        &[(&tracks as &dyn Input, Some(Duration::from_millis(500)))],
        // Short, so a lost tracker is answered with a hold within a few
        // scan periods even at a time-scale; a tick within 20 ms of the
        // last cycle does nothing.
        Some(Duration::from_millis(20)),
        |wake| {
            if matches!(wake, Wake::Tick) && last_cycle.elapsed() < Duration::from_millis(20) {
                return ControlFlow::Continue(());
            }
            last_cycle = std::time::Instant::now();
            let mut inputs_ok = true;
            inputs_ok &= scans
                .drain(|s| {
                    *scan = *s;
                    have_scan = true;
                })
                .is_ok();
            inputs_ok &= goals
                .drain(|g| {
                    if g.x_m.is_finite() && g.y_m.is_finite() {
                        goal = Some(*g);
                        goal_from_topic = true;
                    }
                })
                .is_ok();
            match poses.poll_latest() {
                Ok(Some(p)) => pose = Some(p),
                Ok(None) => {}
                Err(e) => {
                    failure = Some(e);
                    return ControlFlow::Break(());
                }
            }
            if !inputs_ok {
                errors += 1;
            }
            match wake {
                Wake::Data(_) => {
                    if let Err(e) = tracks.drain(|t| {
                        *list = *t;
                        have_tracks = true;
                    }) {
                        failure = Some(e);
                        return ControlFlow::Break(());
                    }
                }
                Wake::Missed(_) => errors += 1,
                Wake::Tick | Wake::PublisherGone(_) => {}
            }
            let now = ctx.clock.now();
            let based_on = Inputs {
                scan: have_scan.then_some(&*scan),
                pose: pose.as_ref(),
                tracks: have_tracks.then_some(&*list),
                goal: goal.as_ref(),
            };
            let decision = planner.step(&based_on, now.ns());
            if last_mission != Some(decision.mission) {
                tracing::debug!(mission = decision.mission.as_str(), hold = ?decision.hold, "mission");
                last_mission = Some(decision.mission);
            }
            let command = decision.command(
                now.ns(),
                valid_for.as_nanos() as u64,
                &based_on,
                goal_from_topic,
            );
            if commands.publish(command, now).is_err() {
                errors += 1;
            }
            cycles += 1;
            let state = if decision.hold.is_some_and(|h| h != Hold::NoGoal) {
                ServiceState::Degraded
            } else {
                ServiceState::Running
            };
            let _ = heartbeat.beat(now, state, cycles, errors);
            ControlFlow::Continue(())
        },
    )
    .map_err(exit::runtime)?;
    // Leave the vehicle with an explicit stop rather than a command that
    // merely runs out.
    let now = ctx.clock.now();
    let stop = agv_shared::msg::DriveCommand {
        valid_until_ns: now.after(valid_for).ns(),
        origin: agv_shared::msg::CommandOrigin::Stop.into(),
        ..Default::default()
    };
    let _ = commands.publish(stop, Stamp(now.ns()));
    failure.map_or(Ok(()), |e| Err(exit::runtime(e)))
}
