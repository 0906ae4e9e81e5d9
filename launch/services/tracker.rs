//! `agv run tracker`: wakes on every scan and publishes the track list the
//! tracker node computes from it (`agv_tracker::node`: the pose nearest the
//! scan's stamp, the pairing stamps). A scan without a pose close enough in
//! time gives no list, and is counted.
use crate::args::{Common, TrackerArgs};
use crate::context::Context;
use crate::exit::{self, Outcome};
use agv_shared::clock::{Clock, Stamp};
use agv_shared::heartbeat::HeartbeatSender;
use agv_shared::msg::ServiceState;
use agv_shared::topics;
use agv_shared::transport::{Input, Publisher, Subscriber, Wake, wait_loop};
use agv_tracker::node::TrackerNode;
use core::ops::ControlFlow;
use core::time::Duration;

/// Runs until SIGINT/SIGTERM.
pub fn run(common: &Common, args: &TrackerArgs) -> Outcome {
    let mut node = tracker_node(args)?;
    let ctx = Context::open(common, "tracker")?;
    let scans = Subscriber::new(&ctx.node, &topics::SCAN_FRONT).map_err(exit::runtime)?;
    let poses = Subscriber::polling(&ctx.node, &topics::POSE_FUSED).map_err(exit::runtime)?;
    let mut tracks = Publisher::new(&ctx.node, &topics::TRACKS).map_err(exit::runtime)?;
    let mut heartbeat = HeartbeatSender::new(&ctx.node, "tracker").map_err(exit::runtime)?;
    let (mut cycles, mut errors) = (0u64, 0u64);
    let mut failure = None;

    wait_loop(
        &[(&scans as &dyn Input, Some(Duration::from_millis(500)))],
        Some(Duration::from_millis(100)),
        |wake| {
            let _ = poses.drain(|p| node.on_pose(p));
            match wake {
                Wake::Data(_) => {
                    let drained = scans.drain(|scan| match node.on_scan(scan) {
                        Ok(list) => {
                            cycles += 1;
                            let stamp = Stamp(list.header.stamp_ns);
                            if tracks.publish(*list, stamp).is_err() {
                                errors += 1;
                            }
                        }
                        Err(_) => errors += 1,
                    });
                    if let Err(e) = drained {
                        failure = Some(e);
                        return ControlFlow::Break(());
                    }
                }
                Wake::Missed(_) => errors += 1,
                Wake::Tick | Wake::PublisherGone(_) => {}
            }
            let state = match node.has_pose() {
                true => ServiceState::Running,
                false => ServiceState::Degraded,
            };
            let _ = heartbeat.beat(ctx.clock.now(), state, cycles, errors);
            ControlFlow::Continue(())
        },
    )
    .map_err(exit::runtime)?;
    failure.map_or(Ok(()), |e| Err(exit::runtime(e)))
}

/// The tracker node as `args` configure it (shared with `agv replay`).
pub fn tracker_node(args: &TrackerArgs) -> Result<TrackerNode, crate::exit::Failure> {
    let tracker = crate::params::load(args.params.as_deref())?.tracker;
    let tolerance_ms = args.pose_tolerance_ms.unwrap_or(tracker.pose_tolerance_ms);
    Ok(TrackerNode::new(
        agv_tracker::tracker::TrackerConfig::from_params(&tracker),
        tolerance_ms * 1_000_000,
    ))
}
