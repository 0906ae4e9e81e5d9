//! The planner as a node: what the process, the reference simulation and
//! replay all run. It keeps the latest inputs and pairs them the way they
//! were computed: a track list names the scan (sequence number and stamp)
//! and the fused pose (stamp) the tracker placed it with, and the planner
//! decides on exactly those, never on a newer scan with older tracks. The
//! drive command it makes is stamped, valid for the configured time and
//! names its inputs. Transport and time stay outside.
use crate::planner::{Decision, Inputs, Planner, PlannerConfig};
use crate::route::{BadRoute, Follow, RouteFollower};
use agv_shared::msg::{
    CommandOrigin, DriveCommand, FusedPose, Goal, Header, MissionState, Route, RouteProgress,
    RouteStatus, ScanFrame, TrackList,
};
use std::collections::VecDeque;

/// Scans kept for pairing with track lists (320 ms at 25 Hz).
pub const SCAN_HISTORY: usize = 8;
/// Fused poses kept for pairing (1 s at 100 Hz).
pub const POSE_HISTORY: usize = 100;

/// One cycle's result.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cycle {
    /// The command for the wheel loop.
    pub command: DriveCommand,
    /// What the planner decided, and why.
    pub decision: Decision,
}

/// The planner node.
#[derive(Debug, Clone)]
pub struct PlannerNode {
    planner: Planner,
    valid_for_ns: u64,
    held: Held,
    route: RouteFollower,
}

/// The inputs the node holds.
#[derive(Debug, Clone)]
struct Held {
    /// A ring of the latest scans, newest at `next_scan - 1`.
    scans: Vec<Box<ScanFrame>>,
    scans_held: usize,
    next_scan: usize,
    poses: VecDeque<FusedPose>,
    tracks: Box<TrackList>,
    have_tracks: bool,
    goal: Option<Goal>,
    goal_from_topic: bool,
}

impl PlannerNode {
    /// A node with no inputs yet; `fallback_goal` is driven to until a goal
    /// sample arrives.
    pub fn new(config: PlannerConfig, fallback_goal: Option<Goal>) -> Self {
        let held = Held {
            scans: (0..SCAN_HISTORY).map(|_| Box::default()).collect(),
            scans_held: 0,
            next_scan: 0,
            poses: VecDeque::with_capacity(POSE_HISTORY),
            tracks: Box::default(),
            have_tracks: false,
            goal: fallback_goal,
            goal_from_topic: false,
        };
        Self {
            planner: Planner::new(config),
            valid_for_ns: (config.command_valid_s * 1e9) as u64,
            held,
            route: RouteFollower::default(),
        }
    }

    /// A scan.
    pub fn on_scan(&mut self, scan: &ScanFrame) {
        let h = &mut self.held;
        *h.scans[h.next_scan] = *scan;
        h.next_scan = (h.next_scan + 1) % SCAN_HISTORY;
        h.scans_held = (h.scans_held + 1).min(SCAN_HISTORY);
    }

    /// A fused pose.
    pub fn on_pose(&mut self, pose: &FusedPose) {
        let poses = &mut self.held.poses;
        if poses.len() == POSE_HISTORY {
            poses.pop_front();
        }
        poses.push_back(*pose);
    }

    /// A track list (the tracker publishes one per scan).
    pub fn on_tracks(&mut self, tracks: &TrackList) {
        *self.held.tracks = *tracks;
        self.held.have_tracks = true;
    }

    /// A goal sample; one with a non-finite position is refused (false)
    /// and the current goal kept, and so is every goal once a route has
    /// been given.
    pub fn on_goal(&mut self, goal: &Goal) -> bool {
        if !(goal.x_m.is_finite() && goal.y_m.is_finite()) || self.route.engaged() {
            return false;
        }
        self.held.goal = Some(*goal);
        self.held.goal_from_topic = true;
        true
    }

    /// The goal being driven to (without a route).
    pub fn goal(&self) -> Option<&Goal> {
        self.held.goal.as_ref()
    }

    /// A route sample (from the fleet service). Once a route has been
    /// given, routes decide: goals are ignored, and a cancelled route
    /// leaves the vehicle standing, not driving back to an old goal.
    pub fn on_route(&mut self, route: &Route) -> Result<(), BadRoute> {
        let before = self.route.progress(0).route_id;
        self.route.on_route(route)?;
        if self.route.progress(0).route_id != before {
            // A new route: its legs start afresh, even towards a point the
            // planner arrived at or found unreachable before.
            self.planner.forget_goal();
        }
        Ok(())
    }

    /// How far along its route the vehicle is.
    pub fn route_progress(&self, now_ns: u64) -> RouteProgress {
        self.route.progress(now_ns)
    }

    /// One planner cycle at `now_ns`.
    pub fn tick(&mut self, now_ns: u64) -> Cycle {
        let position = self
            .held
            .poses
            .back()
            .filter(|p| p.x_m.is_finite() && p.y_m.is_finite())
            .map(|p| [p.x_m, p.y_m]);
        let follow = self.route.follow(position, now_ns);
        let mut inputs = self.held.inputs();
        let (decision, from_topic) = match &follow {
            Follow::NoRoute => (
                self.planner.step(&inputs, now_ns),
                self.held.goal_from_topic,
            ),
            Follow::Stop(status) => (Decision::stop(mission_when_stopped(*status), None), false),
            Follow::Drive(goal, leg) => {
                inputs.goal = Some(goal);
                inputs.leg = *leg;
                let decision = self.planner.step(&inputs, now_ns);
                self.route.after(decision.mission, now_ns);
                // Not a `goal` sample: replay finds no goal by this stamp.
                (decision, false)
            }
        };
        let command = decision.command(now_ns, self.valid_for_ns, &inputs, from_topic);
        Cycle { command, decision }
    }

    /// The explicit stop a planner leaves the vehicle with when it ends,
    /// rather than a command that merely runs out.
    pub fn stop_command(&self, now_ns: u64) -> DriveCommand {
        DriveCommand {
            header: Header {
                seq: 0,
                stamp_ns: now_ns,
            },
            valid_until_ns: now_ns.saturating_add(self.valid_for_ns),
            origin: CommandOrigin::Stop.into(),
            ..DriveCommand::default()
        }
    }
}

/// The mission a stopped route reports.
fn mission_when_stopped(status: RouteStatus) -> MissionState {
    match status {
        RouteStatus::Idle => MissionState::Idle,
        RouteStatus::Done | RouteStatus::Holding => MissionState::Arrived,
        RouteStatus::Unreachable => MissionState::Unreachable,
        RouteStatus::Paused | RouteStatus::Driving => MissionState::Waiting,
    }
}

impl Held {
    /// With a track list: the scan and pose it was computed from (none
    /// when they are not here any more: the planner then holds). Without:
    /// the latest scan and pose (the planner holds for the tracks).
    fn inputs(&self) -> Inputs<'_> {
        let latest_scan = (self.scans_held > 0)
            .then(|| &*self.scans[(self.next_scan + SCAN_HISTORY - 1) % SCAN_HISTORY]);
        let (scan, pose) = match self.have_tracks {
            true => {
                let t = &*self.tracks;
                let scan = self.scans[..self.scans_held]
                    .iter()
                    .find(|s| s.header.seq == t.scan_seq && s.header.stamp_ns == t.header.stamp_ns)
                    .map(|s| &**s);
                let pose = self
                    .poses
                    .iter()
                    .rev()
                    .find(|p| p.header.stamp_ns == t.pose_stamp_ns);
                (scan, pose)
            }
            false => (latest_scan, self.poses.back()),
        };
        Inputs {
            scan,
            pose,
            tracks: self.have_tracks.then_some(&*self.tracks),
            goal: self.goal.as_ref(),
            leg: Default::default(),
        }
    }
}
