//! `agv run tracker`: wakes on every scan, takes the fused pose nearest the
//! scan's stamp, runs the tracker and publishes the track list at once.
//! Without a pose close enough in time it publishes nothing for that scan
//! (and counts it): tracks in a wrong frame are worse than none.
use crate::cli::{Common, TrackerArgs};
use crate::context::Context;
use crate::exit::{self, Outcome};
use agv_shared::clock::Clock;
use agv_shared::heartbeat::HeartbeatSender;
use agv_shared::msg::{FusedPose, PoseStatus, ServiceState, TrackList};
use agv_shared::topics;
use agv_shared::transport::{Input, Publisher, Subscriber, Wake, wait_loop};
use agv_tracker::segment::Pose;
use agv_tracker::tracker::{Tracker, TrackerConfig};
use core::ops::ControlFlow;
use core::time::Duration;
use std::collections::VecDeque;

/// Fused poses kept for matching scan stamps (1 s at 100 Hz).
const POSE_HISTORY: usize = 100;

/// Runs until SIGINT/SIGTERM.
pub fn run(common: &Common, args: &TrackerArgs) -> Outcome {
    let ctx = Context::open(common, "tracker")?;
    let scans = Subscriber::new(&ctx.node, &topics::SCAN_FRONT).map_err(exit::runtime)?;
    let poses = Subscriber::polling(&ctx.node, &topics::POSE_FUSED).map_err(exit::runtime)?;
    let mut tracks = Publisher::new(&ctx.node, &topics::TRACKS).map_err(exit::runtime)?;
    let mut heartbeat = HeartbeatSender::new(&ctx.node, "tracker").map_err(exit::runtime)?;
    let mut tracker = Tracker::new(TrackerConfig::default());
    let mut history: VecDeque<FusedPose> = VecDeque::with_capacity(POSE_HISTORY);
    let mut out = Box::<TrackList>::default();
    let tolerance_ns = args.pose_tolerance_ms * 1_000_000;
    let (mut cycles, mut errors) = (0u64, 0u64);
    let mut failure = None;

    wait_loop(
        &[(&scans as &dyn Input, Some(Duration::from_millis(500)))],
        Some(Duration::from_millis(100)),
        |wake| {
            let _ = poses.drain(|p| {
                if p.status != u8::from(PoseStatus::Uninitialised) {
                    if history.len() == POSE_HISTORY {
                        history.pop_front();
                    }
                    history.push_back(*p);
                }
            });
            match wake {
                Wake::Data(_) => {
                    let drained = scans.drain(|scan| {
                        let stamp = scan.header.stamp_ns;
                        let nearest = history
                            .iter()
                            .min_by_key(|p| p.header.stamp_ns.abs_diff(stamp))
                            .filter(|p| p.header.stamp_ns.abs_diff(stamp) <= tolerance_ns);
                        let Some(pose) = nearest else {
                            errors += 1;
                            return;
                        };
                        let pose_stamp_ns = pose.header.stamp_ns;
                        let pose = Pose {
                            x: pose.x_m,
                            y: pose.y_m,
                            heading: pose.heading_rad,
                        };
                        tracker.step(scan, pose, stamp as f64 * 1e-9, &mut out);
                        out.scan_seq = scan.header.seq;
                        out.pose_stamp_ns = pose_stamp_ns;
                        if tracks
                            .publish(*out, agv_shared::clock::Stamp(stamp))
                            .is_err()
                        {
                            errors += 1;
                        }
                        cycles += 1;
                    });
                    if let Err(e) = drained {
                        failure = Some(e);
                        return ControlFlow::Break(());
                    }
                }
                Wake::Missed(_) => errors += 1,
                Wake::Tick | Wake::PublisherGone(_) => {}
            }
            let state = if history.is_empty() {
                ServiceState::Degraded
            } else {
                ServiceState::Running
            };
            let _ = heartbeat.beat(ctx.clock.now(), state, cycles, errors);
            ControlFlow::Continue(())
        },
    )
    .map_err(exit::runtime)?;
    failure.map_or(Ok(()), |e| Err(exit::runtime(e)))
}
