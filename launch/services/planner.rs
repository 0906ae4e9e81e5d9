//! `agv run planner`: one planner cycle per track list (the tracker
//! publishes one per scan, so 25 Hz), run by the planner node
//! (`agv_planner::node`: inputs, pairing, the command). Without track lists
//! it still decides every 20 ms: a stop, because a stale source means stop.
//!
//! The goal: the newest on the `goal` topic (`agv goal X Y`), else
//! `--goal X,Y`, else the scenario's (`--scenario`); once the fleet
//! service has sent a route (`route`), routes alone decide, and the
//! progress along it goes out on `route/progress` every cycle.
use crate::args::{Common, PlannerArgs};
use crate::context::Context;
use crate::exit::{self, Failure, Outcome};
use agv_planner::node::PlannerNode;
use agv_planner::planner::{Hold, PlannerConfig};
use agv_shared::clock::{Clock, Stamp};
use agv_shared::heartbeat::HeartbeatSender;
use agv_shared::msg::{Goal, ServiceState};
use agv_shared::topics;
use agv_shared::transport::{Input, Publisher, Subscriber, Wake, wait_loop};
use core::ops::ControlFlow;
use core::time::Duration;
use std::time::Instant;

/// A planner cycle at least this often, tracks or not.
const TICK: Duration = Duration::from_millis(20);

/// The planner's configuration and the goal it falls back on, from its
/// arguments (shared with `agv replay`, which must configure it the same).
pub fn configure(args: &PlannerArgs) -> Result<(PlannerConfig, Option<Goal>), Failure> {
    let (params, scenario) =
        crate::params::for_scenario(args.params.as_deref(), args.scenario.as_deref())?;
    let config = PlannerConfig::from_params(&params);
    let fallback_goal = args
        .goal
        .or(scenario.as_ref().map(|s| (s.goal[0], s.goal[1])))
        .filter(|_| !args.fleet)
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
    let mut node = PlannerNode::new(config, fallback_goal);
    let ctx = Context::open(common, "planner")?;
    let tracks = Subscriber::new(&ctx.node, &topics::TRACKS).map_err(exit::runtime)?;
    let scans = Subscriber::polling(&ctx.node, &topics::SCAN_FRONT).map_err(exit::runtime)?;
    let poses = Subscriber::polling(&ctx.node, &topics::POSE_FUSED).map_err(exit::runtime)?;
    let goals = Subscriber::polling(&ctx.node, &topics::GOAL).map_err(exit::runtime)?;
    let routes = Subscriber::polling(&ctx.node, &topics::ROUTE).map_err(exit::runtime)?;
    let mut progress = Publisher::new(&ctx.node, &topics::ROUTE_PROGRESS).map_err(exit::runtime)?;
    let mut commands = Publisher::new(&ctx.node, &topics::DRIVE_COMMAND).map_err(exit::runtime)?;
    let mut heartbeat = HeartbeatSender::new(&ctx.node, "planner").map_err(exit::runtime)?;
    let (mut cycles, mut errors) = (0u64, 0u64);
    let mut last_mission = None;
    let mut failure = None;
    let mut last_cycle = Instant::now();
    tracing::info!(goal = ?node.goal().map(|g| (g.x_m, g.y_m)), "planner running");

    wait_loop(
        &[(&tracks as &dyn Input, Some(Duration::from_millis(500)))],
        // Short, so a lost tracker is answered with a hold within a few
        // scan periods even at a time-scale.
        Some(TICK),
        |wake| {
            if matches!(wake, Wake::Tick) && last_cycle.elapsed() < TICK {
                return ControlFlow::Continue(());
            }
            last_cycle = Instant::now();
            // The track lists first, then scans and poses: a list's scan and
            // pose were published before it, so its pair is here once they
            // are drained (the other way round, a list published in
            // between would name a scan not yet read, and hold a cycle).
            match wake {
                Wake::Data(_) => {
                    if let Err(e) = tracks.drain(|t| node.on_tracks(t)) {
                        failure = Some(e);
                        return ControlFlow::Break(());
                    }
                }
                Wake::Missed(_) => errors += 1,
                Wake::Tick | Wake::PublisherGone(_) => {}
            }
            let inputs = [
                scans.drain(|s| node.on_scan(s)),
                poses.drain(|p| node.on_pose(p)),
                // With the fleet service, the master control alone says
                // where to go: goals are read and dropped.
                goals.drain(|g| {
                    if !args.fleet {
                        let _ = node.on_goal(g);
                    }
                }),
                routes.drain(|r| {
                    if let Err(e) = node.on_route(r) {
                        tracing::warn!(error = %e, "route refused");
                    }
                }),
            ];
            errors += inputs.iter().filter(|r| r.is_err()).count() as u64;
            let now = ctx.clock.now();
            let cycle = node.tick(now.ns());
            if last_mission != Some(cycle.decision.mission) {
                tracing::debug!(mission = cycle.decision.mission.as_str(), hold = ?cycle.decision.hold, "mission");
                last_mission = Some(cycle.decision.mission);
            }
            if commands.publish(cycle.command, now).is_err() {
                errors += 1;
            }
            if progress.publish(node.route_progress(now.ns()), now).is_err() {
                errors += 1;
            }
            cycles += 1;
            let state = match cycle.decision.hold {
                Some(h) if h != Hold::NoGoal => ServiceState::Degraded,
                _ => ServiceState::Running,
            };
            let _ = heartbeat.beat(now, state, cycles, errors);
            ControlFlow::Continue(())
        },
    )
    .map_err(exit::runtime)?;
    let now = ctx.clock.now();
    let _ = commands.publish(node.stop_command(now.ns()), Stamp(now.ns()));
    failure.map_or(Ok(()), |e| Err(exit::runtime(e)))
}
