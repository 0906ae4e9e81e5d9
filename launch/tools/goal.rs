//! `agv goal X Y`: hands the planner a goal on the `goal` topic. Waits for
//! a planner to listen (bounded), publishes, and stays a moment so the
//! sample is taken before the publisher goes away.
use crate::args::{Common, GoalArgs};
use crate::context::Context;
use crate::exit::{self, Outcome};
use agv_shared::clock::Clock;
use agv_shared::msg::Goal;
use agv_shared::topics;
use agv_shared::transport::{Publisher, presence};
use core::time::Duration;
use std::time::Instant;

/// Publishes the goal; exit 2 when no planner listens within `--wait`.
pub fn run(common: &Common, args: &GoalArgs) -> Outcome {
    if !args.x.is_finite() || !args.y.is_finite() {
        return Err(exit::config(anyhow::anyhow!(
            "the goal must be finite numbers"
        )));
    }
    let ctx = Context::open_tool(common, "agv-goal")?;
    let mut goals = Publisher::new(&ctx.node, &topics::GOAL).map_err(exit::runtime)?;
    let deadline = Instant::now() + args.wait;
    // Our own node has no subscriber on it: any subscriber is a listener.
    while presence(&ctx.node, &topics::GOAL)
        .map_err(exit::runtime)?
        .is_none_or(|p| p.subscribers == 0)
    {
        if Instant::now() >= deadline || !ctx.keep_running(Duration::from_millis(20)) {
            return Err(exit::runtime(anyhow::anyhow!(
                "no planner is listening on `goal` in domain {} (waited {:?})",
                common.domain,
                args.wait
            )));
        }
    }
    let goal = Goal {
        x_m: args.x,
        y_m: args.y,
        tolerance_m: args.tolerance as f32,
        ..Goal::default()
    };
    let seq = goals
        .publish(goal, ctx.clock.now())
        .map_err(exit::runtime)?;
    println!(
        "goal ({}, {}) within {} m sent (seq {seq})",
        args.x, args.y, args.tolerance
    );
    let _ = ctx.node.wait(Duration::from_millis(500));
    Ok(())
}
