//! The tracker as a node: what the process, the reference simulation and
//! replay all run. It keeps the recent fused poses, places each scan with
//! the pose nearest its stamp and stamps the track list with what it was
//! computed from (the scan's stamp and sequence number, the pose's stamp),
//! so the planner can pair them again. Transport and time stay outside.
use crate::segment::Pose;
use crate::tracker::{Tracker, TrackerConfig};
use agv_shared::msg::{FusedPose, PoseStatus, ScanFrame, TrackList};
use std::collections::VecDeque;

/// Fused poses kept for matching scan stamps (1 s at 100 Hz).
pub const POSE_HISTORY: usize = 100;

/// Why a scan gave no track list.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Skipped {
    /// No initialised pose within the tolerance of the scan's stamp:
    /// tracks in a wrong frame are worse than none.
    NoPoseNear {
        /// The scan's stamp, ns.
        scan_stamp_ns: u64,
    },
}

/// The tracker node.
#[derive(Debug, Clone)]
pub struct TrackerNode {
    tracker: Tracker,
    poses: VecDeque<FusedPose>,
    out: Box<TrackList>,
    pose_tolerance_ns: u64,
}

impl TrackerNode {
    /// A node with no poses yet; a scan is placed with a pose at most
    /// `pose_tolerance_ns` from its stamp.
    pub fn new(config: TrackerConfig, pose_tolerance_ns: u64) -> Self {
        Self {
            tracker: Tracker::new(config),
            poses: VecDeque::with_capacity(POSE_HISTORY),
            out: Box::default(),
            pose_tolerance_ns,
        }
    }

    /// A fused pose (uninitialised ones are not kept).
    pub fn on_pose(&mut self, pose: &FusedPose) {
        if pose.status == u8::from(PoseStatus::Uninitialised) {
            return;
        }
        if self.poses.len() == POSE_HISTORY {
            self.poses.pop_front();
        }
        self.poses.push_back(*pose);
    }

    /// Whether any pose has arrived (the process reports degraded until).
    pub fn has_pose(&self) -> bool {
        !self.poses.is_empty()
    }

    /// One scan: the track list computed from it, stamped with the scan's
    /// stamp (the header's sequence number is the transport's).
    pub fn on_scan(&mut self, scan: &ScanFrame) -> Result<&TrackList, Skipped> {
        let stamp = scan.header.stamp_ns;
        let pose = self
            .poses
            .iter()
            .min_by_key(|p| p.header.stamp_ns.abs_diff(stamp))
            .filter(|p| p.header.stamp_ns.abs_diff(stamp) <= self.pose_tolerance_ns)
            .ok_or(Skipped::NoPoseNear {
                scan_stamp_ns: stamp,
            })?;
        let pose_stamp_ns = pose.header.stamp_ns;
        let placed = Pose {
            x: pose.x_m,
            y: pose.y_m,
            heading: pose.heading_rad,
        };
        self.tracker
            .step(scan, placed, stamp as f64 * 1e-9, &mut self.out);
        self.out.header.stamp_ns = stamp;
        self.out.scan_seq = scan.header.seq;
        self.out.pose_stamp_ns = pose_stamp_ns;
        Ok(&self.out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use agv_shared::msg::Header;

    fn pose_at(stamp_ns: u64) -> FusedPose {
        FusedPose {
            header: Header { seq: 0, stamp_ns },
            status: PoseStatus::Tracking.into(),
            ..FusedPose::default()
        }
    }

    fn scan_at(seq: u64, stamp_ns: u64) -> Box<ScanFrame> {
        let mut scan = Box::<ScanFrame>::default();
        scan.header = Header { seq, stamp_ns };
        scan
    }

    #[test]
    fn a_scan_without_a_pose_near_it_gives_no_tracks() {
        let mut node = TrackerNode::new(TrackerConfig::default(), 100_000_000);
        node.on_pose(&pose_at(1_000_000_000));
        let far = scan_at(1, 1_200_000_000);
        assert_eq!(
            node.on_scan(&far).err(),
            Some(Skipped::NoPoseNear {
                scan_stamp_ns: 1_200_000_000
            })
        );
    }

    #[test]
    fn uninitialised_poses_are_not_used() {
        let mut node = TrackerNode::new(TrackerConfig::default(), 100_000_000);
        node.on_pose(&FusedPose::default());
        assert!(!node.has_pose());
    }

    #[test]
    fn track_lists_name_the_scan_and_the_nearest_pose() {
        let mut node = TrackerNode::new(TrackerConfig::default(), 100_000_000);
        for ms in [900, 990, 1_010, 1_100] {
            node.on_pose(&pose_at(ms * 1_000_000));
        }
        let list = node
            .on_scan(&scan_at(7, 1_004_000_000))
            .expect("a pose is near");
        assert_eq!(list.header.stamp_ns, 1_004_000_000);
        assert_eq!(list.scan_seq, 7);
        assert_eq!(list.pose_stamp_ns, 1_010_000_000);
    }
}
