//! One planner cycle, pure: the latest scan, fused pose, tracks and goal
//! and the time in; a drive command and the mission state out. The process
//! (or the reference simulation) owns time and transport.
//!
//! A stale or missing input means stop (Nav2's collision monitor rule):
//! no pose, no scan, or tracks older than their deadline, and the vehicle
//! waits for them rather than guessing.
use crate::collision::{Footprint, predict};
use crate::free_space::FreeSpace;
use crate::passage::{self, Gap, PassageConfig, Phase};
use crate::perception::{
    MovingObstacle, field_of_view, moving_obstacles, static_points, tracked_obstacle,
};
use crate::tangent_bug::{Behaviour, BugConfig, BugOutput, TangentBug};
use crate::velocity::{Action, Policy, PolicyConfig, Vehicle};
use agv_shared::geometry::{Pose, dist, wrap_angle as wrap};
use agv_shared::msg::{
    CommandOrigin, DriveCommand, DriveMode, FusedPose, Goal, Header, MissionState, PoseStatus,
    ScanFrame, TrackList, inputs,
};

/// The planner's settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlannerConfig {
    /// The vehicle's footprint.
    pub footprint: Footprint,
    /// Radius of the disc the vehicle is inflated to against static
    /// geometry: half its width plus the clearance wanted, m.
    pub inflation_m: f64,
    /// Side clearance in a gap narrower than the disc, m.
    pub door_clearance_m: f64,
    /// Planning range (the thesis' 20 m), m.
    pub range_m: f64,
    /// Speed when nothing is in the way, m/s.
    pub cruise_mps: f64,
    /// Goal tolerance when the goal sample gives none, m.
    pub goal_tolerance_m: f64,
    /// Below this heading error the full speed is allowed, rad ...
    pub heading_full_rad: f64,
    /// ... above this the vehicle turns on the spot, rad.
    pub heading_stop_rad: f64,
    /// A drive command is valid this long, s.
    pub command_valid_s: f64,
    /// Inputs older than these are stale, s.
    pub scan_timeout_s: f64,
    /// Pose deadline, s.
    pub pose_timeout_s: f64,
    /// Track list deadline, s.
    pub tracks_timeout_s: f64,
    /// A fused pose whose last NAV-200 fix is older than this is dead
    /// reckoning on the wheels alone, s ...
    pub nav_timeout_s: f64,
    /// ... and the vehicle drives no faster than this then, m/s.
    pub dead_reckoning_mps: f64,
    /// Headings of the free-space function.
    pub bins: usize,
    /// Scan points within this of a moving obstacle's disc are its own, m.
    pub mask_margin_m: f64,
    /// Smallest radius given to a moving obstacle, m.
    pub min_obstacle_radius_m: f64,
    /// Tracks slower than this are static geometry, m/s.
    pub min_mover_speed_mps: f64,
    /// Inside the goal tolerance the vehicle has arrived once slower than
    /// this, m/s.
    pub at_rest_mps: f64,
    /// Tangent bug.
    pub bug: BugConfig,
    /// Moving-obstacle policy.
    pub policy: PolicyConfig,
}

impl Default for PlannerConfig {
    /// The default parameter file's planner (the thesis vehicle's
    /// footprint and limits).
    fn default() -> Self {
        Self::from_params(&agv_shared::params::Params::default())
    }
}

impl PlannerConfig {
    /// The configuration a parameter file gives: the vehicle's footprint
    /// and limits (`[vehicle]`) and the planner's own section with
    /// `[planner.bug]` and `[planner.policy]`; speeds at most the
    /// vehicle's top speed.
    pub fn from_params(params: &agv_shared::params::Params) -> Self {
        let (v, p) = (&params.vehicle, &params.planner);
        Self {
            footprint: Footprint {
                half_length: v.footprint_length_m / 2.0,
                half_width: v.footprint_width_m / 2.0,
            },
            inflation_m: p.inflation_m,
            door_clearance_m: p.door_clearance_m,
            range_m: p.range_m,
            cruise_mps: p.cruise_mps.min(v.max_speed_mps),
            goal_tolerance_m: p.goal_tolerance_m,
            heading_full_rad: p.heading_full_deg.to_radians(),
            heading_stop_rad: p.heading_stop_deg.to_radians(),
            command_valid_s: p.command_valid_s,
            scan_timeout_s: p.scan_timeout_s,
            pose_timeout_s: p.pose_timeout_s,
            tracks_timeout_s: p.tracks_timeout_s,
            nav_timeout_s: p.nav_timeout_s,
            dead_reckoning_mps: p.dead_reckoning_mps,
            bins: p.bins as usize,
            mask_margin_m: p.mask_margin_m,
            min_obstacle_radius_m: p.min_obstacle_radius_m,
            min_mover_speed_mps: p.min_mover_speed_mps,
            at_rest_mps: p.at_rest_mps,
            bug: BugConfig::from_params(&p.bug),
            policy: PolicyConfig::from_params(params),
        }
    }
}

/// The latest inputs, as the process has them.
#[derive(Debug, Clone, Copy, Default)]
pub struct Inputs<'a> {
    /// Latest scan.
    pub scan: Option<&'a ScanFrame>,
    /// Latest fused pose.
    pub pose: Option<&'a FusedPose>,
    /// Latest track list.
    pub tracks: Option<&'a TrackList>,
    /// Current goal.
    pub goal: Option<&'a Goal>,
    /// How to drive to it (a route's node: pass through, speed limit).
    pub leg: Leg,
}

/// How the goal is driven to when it is one node of a route.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Leg {
    /// The goal is passed through, not stopped at (the route follower
    /// moves on before the vehicle gets there).
    pub pass_through: bool,
    /// The edge's speed limit, m/s (the vehicle's cruise speed when none).
    pub max_speed_mps: Option<f64>,
    /// How far the route goes on beyond the goal to where the vehicle must
    /// stop, m (0: it stops at the goal): braking to arrive counts it, so a
    /// short last edge after a node passed at speed is not overshot.
    pub beyond_m: f64,
}

/// Why the planner holds the vehicle.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Hold {
    /// No goal.
    NoGoal,
    /// No pose, or a stale one.
    Pose,
    /// No scan, or a stale one.
    Scan,
    /// No tracks, or stale ones.
    Tracks,
}

/// One cycle's decision.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Decision {
    /// Forward speed reference, m/s.
    pub speed: f64,
    /// Heading reference, world, rad.
    pub heading: f64,
    /// Drive or stop.
    pub mode: DriveMode,
    /// Mission state.
    pub mission: MissionState,
    /// Tangent bug's behaviour (None when no cycle ran).
    pub behaviour: Option<Behaviour>,
    /// The velocity policy's action (None when no cycle ran).
    pub action: Option<Action>,
    /// Why the vehicle is held (None when the planner ran).
    pub hold: Option<Hold>,
    /// Soonest predicted collision with a moving obstacle on the current
    /// motion (thesis Eq. 4.16), s.
    pub time_to_collision_s: Option<f64>,
    /// Moving obstacles considered.
    pub movers: usize,
}

impl Decision {
    pub(crate) fn stop(mission: MissionState, hold: Option<Hold>) -> Self {
        Self {
            speed: 0.0,
            heading: 0.0,
            mode: DriveMode::Stop,
            mission,
            behaviour: None,
            action: None,
            hold,
            time_to_collision_s: None,
            movers: 0,
        }
    }

    /// The drive command for the wheel loop, naming the inputs it was
    /// decided on (`goal_from_topic`: the goal is a `goal` sample, not the
    /// configured one).
    pub fn command(
        &self,
        now_ns: u64,
        valid_for_ns: u64,
        based_on: &Inputs,
        goal_from_topic: bool,
    ) -> DriveCommand {
        let mut used = 0;
        let mut stamp_of = |bit: u8, header: Option<&Header>| {
            header.map_or(0, |h| {
                used |= bit;
                h.stamp_ns
            })
        };
        let source_stamp_ns = stamp_of(inputs::SCAN, based_on.scan.map(|s| &s.header));
        let pose_stamp_ns = stamp_of(inputs::POSE, based_on.pose.map(|p| &p.header));
        let tracks_stamp_ns = stamp_of(inputs::TRACKS, based_on.tracks.map(|t| &t.header));
        let goal_stamp_ns = stamp_of(
            inputs::GOAL,
            based_on.goal.filter(|_| goal_from_topic).map(|g| &g.header),
        );
        DriveCommand {
            header: Header {
                seq: 0,
                stamp_ns: now_ns,
            },
            valid_until_ns: now_ns.saturating_add(valid_for_ns),
            source_stamp_ns: if used & inputs::SCAN != 0 {
                source_stamp_ns
            } else {
                now_ns
            },
            pose_stamp_ns,
            tracks_stamp_ns,
            goal_stamp_ns,
            speed_mps: self.speed as f32,
            heading_rad: self.heading as f32,
            mode: self.mode.into(),
            mission: self.mission.into(),
            inputs: used,
            origin: CommandOrigin::Planner.into(),
            ..DriveCommand::default()
        }
    }
}

/// The planner's state between cycles.
#[derive(Debug, Clone)]
pub struct Planner {
    config: PlannerConfig,
    bug: TangentBug,
    policy: Policy,
    free: FreeSpace,
    points: Vec<[f64; 2]>,
    movers: Vec<MovingObstacle>,
    goal: Option<[f64; 2]>,
    arrived: bool,
    unreachable: bool,
    /// The track followed in a passage.
    leader: Option<Leader>,
    /// The free space of the footprint's own width driving straight (gaps
    /// narrower than the disc are open in it).
    narrow: FreeSpace,
    /// The gap being driven through.
    passage: Option<Passage>,
    /// Gaps given up on (blocked once on the way): centres, and until when.
    refused: Vec<([f64; 2], u64)>,
}

/// A gap being driven through, and how it is going.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Passage {
    gap: Gap,
    /// The gap's centre when it was found.
    found_at: [f64; 2],
    phase: Phase,
    /// The furthest got in this phase (towards the entry, along the axis),
    /// m, and when.
    best_progress: f64,
    progress_ns: u64,
}

/// Getting this much further is progress, m ...
const PASSAGE_PROGRESS_M: f64 = 0.1;
/// ... and none for this long, standing (slower than this, m/s), still
/// free to turn, is giving up, ns.
const PASSAGE_STALL_NS: u64 = 15_000_000_000;
const HELD_MPS: f64 = 0.05;
/// The front is outside the gap this far before the jambs, m.
const JAMB_CLEAR_M: f64 = 0.1;
/// Gaps given up on, at most (the oldest is forgotten first) ...
const REFUSED_GAPS: usize = 8;
/// ... and for this long: whoever stood in the way may have gone, ns.
const REFUSED_FOR_NS: u64 = 20_000_000_000;
/// A measurement of a gap is the same gap this close, m, and this near
/// its width, m ...
const SAME_GAP_M: f64 = 0.3;
const SAME_WIDTH_M: f64 = 0.15;
/// ... and one given up on is not tried again this close (measured from
/// elsewhere its centre moves by a few beams' spacing), m.
const REFUSED_GAP_M: f64 = 1.0;

/// The track followed in a passage: since when it has been followed while
/// moving, and when it last moved.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Leader {
    id: u32,
    moving_since_ns: u64,
    moved_ns: u64,
}

impl Leader {
    /// Whether it is still kept a moving obstacle though it stopped: only
    /// one followed moving for a while (a false track on a pallet's corner
    /// that "moves" for a moment must not hide the pallet from tangent bug).
    fn kept(&self, now_ns: u64) -> bool {
        age_s(self.moved_ns, self.moving_since_ns) >= LEADER_MOVED_S
            && age_s(now_ns, self.moved_ns) <= STOPPED_LEADER_S
    }
}

/// A leader that stops (a cart waiting in an aisle) stays a moving
/// obstacle this long after it last moved, s: the vehicle waits behind it
/// instead of planning round it through the racks, or back out of the
/// aisle. After that it is static geometry like anything else standing.
const STOPPED_LEADER_S: f64 = 30.0;
/// ... when it was followed moving for at least this long, s.
const LEADER_MOVED_S: f64 = 3.0;

fn age_s(now_ns: u64, stamp_ns: u64) -> f64 {
    now_ns.saturating_sub(stamp_ns) as f64 * 1e-9
}

impl Planner {
    /// A planner with `config`.
    pub fn new(config: PlannerConfig) -> Self {
        Self {
            config,
            bug: TangentBug::new(config.bug),
            policy: Policy::new(config.policy),
            free: FreeSpace::new(config.bins),
            points: Vec::with_capacity(agv_shared::msg::SCAN_CAPACITY),
            movers: Vec::with_capacity(agv_shared::msg::TRACK_CAPACITY),
            goal: None,
            arrived: false,
            unreachable: false,
            leader: None,
            narrow: FreeSpace::new(config.bins),
            passage: None,
            refused: Vec::with_capacity(REFUSED_GAPS),
        }
    }

    fn passage_config(&self) -> PassageConfig {
        let c = &self.config;
        PassageConfig::new(
            c.footprint.half_width,
            c.footprint.half_length,
            c.door_clearance_m,
            c.inflation_m,
        )
    }

    /// The heading through a narrow gap, when one is being driven through
    /// or is a better way than tangent bug's (`self.free` and
    /// `self.points` are this cycle's; `self.narrow` is the footprint's
    /// swept free space when the phase is through).
    fn through_gap(
        &mut self,
        pos: [f64; 2],
        goal: [f64; 2],
        bug: &BugOutput,
        fov: (f64, f64),
        speed: f64,
        now_ns: u64,
    ) -> Option<(f64, Phase)> {
        let cfg = self.passage_config();
        // With the goal in sight on the disc no approach is needed; once
        // on the axis the vehicle goes through (it cannot turn there).
        let through_already = self.passage.is_some_and(|p| p.phase == Phase::Through);
        if bug.goal_visible && !through_already {
            self.passage = None;
            return None;
        }
        let mut passage = match self.passage {
            Some(passage) => passage,
            None => self.find_gap(pos, goal, bug, fov, now_ns)?,
        };
        let phase = passage.gap.phase(pos, passage.phase, &self.points, &cfg);
        if phase != passage.phase {
            passage.best_progress = f64::NEG_INFINITY;
        }
        passage.phase = phase;
        let (along, _) = passage.gap.frame(pos);
        let progress = match phase {
            Phase::Done => {
                self.passage = None;
                self.bug.reset();
                return None;
            }
            Phase::Approach => {
                // Nearer, the jambs are measured better: a gap that turns
                // out too narrow (or blocked) is given up before the
                // vehicle is in it.
                let gap = passage.gap;
                let towards = (gap.centre[1] - pos[1]).atan2(gap.centre[0] - pos[0]);
                // The same gap: near where it was first found, about as wide
                // (a person in it masks jamb points: the measure jumps; it
                // must not wander off step by step).
                if let Some(seen) = passage::measure(pos, towards, &self.free, &self.points, &cfg)
                    && dist(seen.centre, passage.found_at) < SAME_GAP_M
                    && (seen.width - gap.width).abs() < SAME_WIDTH_M
                {
                    passage.gap = Gap {
                        far: seen.far.max(gap.far),
                        ..seen
                    };
                }
                if passage.gap.width < cfg.fit_measured() || !passage.gap.clear(&self.points, &cfg)
                {
                    self.give_up(passage.gap, now_ns);
                    return None;
                }
                -dist(pos, passage.gap.on_axis(-cfg.approach_m))
            }
            Phase::Through => {
                passage.gap.remember_jambs(pos, &self.points, &cfg);
                self.compute_narrow(pos, fov);
                along
            }
        };
        // Driving (round someone coming through, say) is not being held up.
        let held = speed.abs() < HELD_MPS;
        if progress > passage.best_progress + PASSAGE_PROGRESS_M || !held {
            passage.best_progress = passage.best_progress.max(progress);
            passage.progress_ns = now_ns;
        }
        // Held up (someone standing in the door) while still free to turn:
        // before the front is at the jambs, tangent bug may find another way.
        let front_outside = phase == Phase::Approach || along + cfg.half_length < -JAMB_CLEAR_M;
        if front_outside && now_ns.saturating_sub(passage.progress_ns) > PASSAGE_STALL_NS {
            self.give_up(passage.gap, now_ns);
            return None;
        }
        self.passage = Some(passage);
        Some((passage.gap.heading(pos, phase, &cfg), phase))
    }

    /// The footprint's own swept free space from this cycle's points.
    fn compute_narrow(&mut self, pos: [f64; 2], fov: (f64, f64)) {
        let c = self.config;
        self.narrow.compute_swept(
            pos,
            &self.points,
            c.footprint.half_width,
            c.footprint.half_length,
            c.range_m,
            fov,
        );
    }

    /// A gap better than tangent bug's way, not given up on lately.
    fn find_gap(
        &mut self,
        pos: [f64; 2],
        goal: [f64; 2],
        bug: &BugOutput,
        fov: (f64, f64),
        now_ns: u64,
    ) -> Option<Passage> {
        self.compute_narrow(pos, fov);
        let bug_cost = match bug.behaviour {
            Behaviour::MotionToGoal => dist(pos, bug.target) + dist(bug.target, goal),
            Behaviour::BoundaryFollowing => f64::INFINITY,
        };
        let refused = &self.refused;
        let gap = passage::find(
            pos,
            goal,
            bug_cost,
            &self.free,
            &self.narrow,
            &self.points,
            &self.passage_config(),
            |g| {
                refused
                    .iter()
                    .any(|(r, until)| now_ns < *until && dist(*r, g.centre) < REFUSED_GAP_M)
            },
        )?;
        Some(Passage {
            gap,
            found_at: gap.centre,
            phase: Phase::Approach,
            best_progress: f64::NEG_INFINITY,
            progress_ns: now_ns,
        })
    }

    fn give_up(&mut self, gap: Gap, now_ns: u64) {
        if self.refused.len() == REFUSED_GAPS {
            self.refused.remove(0);
        }
        self.refused
            .push((gap.centre, now_ns.saturating_add(REFUSED_FOR_NS)));
        // Tangent bug ran on all along: it carries on where it is.
        self.passage = None;
    }

    /// The configuration.
    pub fn config(&self) -> &PlannerConfig {
        &self.config
    }

    /// Forgets the goal: the next cycle starts towards its goal afresh
    /// (arrival, unreachability and tangent bug's memory reset), even if it
    /// is the same point.
    pub fn forget_goal(&mut self) {
        self.goal = None;
    }

    /// The static points of the last cycle (world, beam order).
    pub fn static_points(&self) -> &[[f64; 2]] {
        &self.points
    }

    /// One cycle at `now_ns`.
    pub fn step(&mut self, inputs: &Inputs<'_>, now_ns: u64) -> Decision {
        let cfg = self.config;
        let Some(goal) = inputs
            .goal
            .filter(|g| g.x_m.is_finite() && g.y_m.is_finite())
        else {
            self.goal = None;
            return Decision::stop(MissionState::Idle, Some(Hold::NoGoal));
        };
        let target = [goal.x_m, goal.y_m];
        if self.goal != Some(target) {
            self.goal = Some(target);
            self.bug.reset();
            self.policy.new_goal();
            // A new goal mid-door (the next node of a route) goes on
            // through: tangent bug's disc is closed between the jambs.
            self.passage = self.passage.filter(|p| p.phase == Phase::Through);
            self.refused.clear();
            self.arrived = false;
            self.unreachable = false;
        }
        if self.arrived {
            return Decision::stop(MissionState::Arrived, None);
        }
        if self.unreachable {
            return Decision::stop(MissionState::Unreachable, None);
        }
        let Some(fused) = inputs.pose.filter(|p| {
            p.status != u8::from(PoseStatus::Uninitialised)
                && age_s(now_ns, p.header.stamp_ns) <= cfg.pose_timeout_s
                && p.x_m.is_finite()
                && p.y_m.is_finite()
                && p.heading_rad.is_finite()
        }) else {
            return Decision::stop(MissionState::Waiting, Some(Hold::Pose));
        };
        let Some(scan) = inputs
            .scan
            .filter(|s| age_s(now_ns, s.header.stamp_ns) <= cfg.scan_timeout_s)
        else {
            return Decision::stop(MissionState::Waiting, Some(Hold::Scan));
        };
        let Some(tracks) = inputs
            .tracks
            .filter(|t| age_s(now_ns, t.header.stamp_ns) <= cfg.tracks_timeout_s)
        else {
            return Decision::stop(MissionState::Waiting, Some(Hold::Tracks));
        };
        let pose = Pose {
            x: fused.x_m,
            y: fused.y_m,
            heading: fused.heading_rad,
        };
        let speed_now = if fused.v_mps.is_finite() {
            fused.v_mps
        } else {
            0.0
        };
        let pos = [pose.x, pose.y];
        let tolerance = if goal.tolerance_m.is_finite() && goal.tolerance_m > 0.0 {
            f64::from(goal.tolerance_m)
        } else {
            cfg.goal_tolerance_m
        };
        let to_goal = dist(pos, target);
        if to_goal <= tolerance {
            // Inside the tolerance: a controlled stop, arrived once at rest.
            if speed_now.abs() < cfg.at_rest_mps {
                self.arrived = true;
                return Decision::stop(MissionState::Arrived, None);
            }
            return Decision::stop(MissionState::Driving, None);
        }

        moving_obstacles(
            tracks,
            cfg.min_obstacle_radius_m,
            cfg.min_mover_speed_mps,
            &mut self.movers,
        );
        let mut kept_leader = None;
        if let Some(leader) = self.leader
            && leader.kept(now_ns)
            && !self.movers.iter().any(|m| m.id == leader.id)
            && let Some(stopped) = tracked_obstacle(tracks, leader.id, cfg.min_obstacle_radius_m)
        {
            kept_leader = Some(stopped.id);
            self.movers.push(stopped);
        }
        static_points(
            scan,
            pose,
            cfg.range_m,
            &self.movers,
            cfg.mask_margin_m,
            &mut self.points,
        );
        let fov = field_of_view(scan, pose);
        self.free
            .compute(pos, &self.points, cfg.inflation_m, cfg.range_m, fov);
        let bug = self.bug.step(pos, target, &self.free, &self.points);
        // Tangent bug's verdict is not taken on a cycle a passage was on
        // (it ended, or was given up: tangent bug starts afresh, or the gap
        // is tried again later).
        let in_passage = self.passage.is_some();
        let through = self.through_gap(pos, target, &bug, fov, speed_now, now_ns);
        if bug.unreachable && through.is_none() && !in_passage {
            self.unreachable = true;
            return Decision::stop(MissionState::Unreachable, None);
        }
        // Brake to arrive: v^2 = 2 a d, aiming inside the tolerance.
        let beyond = match inputs.leg.beyond_m.is_finite() {
            true => inputs.leg.beyond_m.max(0.0),
            false => 0.0,
        };
        let approach =
            (2.0 * cfg.policy.decel_mps2 * (to_goal + beyond - 0.5 * tolerance).max(0.0)).sqrt();
        let limit = inputs
            .leg
            .max_speed_mps
            .filter(|v| v.is_finite() && *v > 0.0)
            .unwrap_or(f64::INFINITY);
        let mut nominal = cfg.cruise_mps.min(approach).min(limit);
        if age_s(now_ns, fused.last_nav_stamp_ns) > cfg.nav_timeout_s {
            // Odometry drifts: slow, not stopped (the NAV-200 is back in a
            // second or so after a restart).
            nominal = nominal.min(cfg.dead_reckoning_mps);
        }
        let vehicle = Vehicle {
            pose,
            speed: speed_now,
            footprint: cfg.footprint,
        };
        let choice = match through {
            // In the gap the disc's free space is closed: the policy sees
            // the footprint's own, and may slow or stop on the centre line
            // but not steer off it into a jamb.
            Some((heading, Phase::Through)) => {
                let mut choice =
                    self.policy
                        .choose(&vehicle, heading, nominal, &self.narrow, &self.movers);
                if choice.heading != heading {
                    choice.heading = heading;
                    choice.speed = 0.0;
                    choice.action = Action::Wait;
                }
                choice
            }
            Some((heading, _)) => {
                self.policy
                    .choose(&vehicle, heading, nominal, &self.free, &self.movers)
            }
            None => self
                .policy
                .choose(&vehicle, bug.heading, nominal, &self.free, &self.movers),
        };
        self.leader = choice.leader.map(|id| {
            // Moving: a moving obstacle of the tracks' own, not the one kept.
            let moving = kept_leader != Some(id) && self.movers.iter().any(|m| m.id == id);
            match self.leader {
                Some(was) if was.id == id && moving => Leader {
                    moved_ns: now_ns,
                    ..was
                },
                Some(was) if was.id == id => was,
                _ => Leader {
                    id,
                    moving_since_ns: now_ns,
                    moved_ns: now_ns,
                },
            }
        });
        // Turn first, then drive: full speed only when roughly aligned.
        let err = wrap(choice.heading - pose.heading).abs();
        let align = ((cfg.heading_stop_rad - err) / (cfg.heading_stop_rad - cfg.heading_full_rad))
            .clamp(0.0, 1.0);
        let speed = choice.speed * align;
        let mission = match choice.action {
            Action::Wait | Action::NoSafeOption => MissionState::Waiting,
            Action::Yield | Action::Follow if choice.speed == 0.0 => MissionState::Waiting,
            Action::Yield => MissionState::Avoiding,
            Action::PassAhead | Action::SlowDown | Action::Follow | Action::SteerAround => {
                MissionState::Avoiding
            }
            Action::Nominal
                if bug.behaviour == Behaviour::BoundaryFollowing || !bug.goal_visible =>
            {
                MissionState::Avoiding
            }
            Action::Nominal => MissionState::Driving,
        };
        let (s, c) = pose.heading.sin_cos();
        let v_a = [speed_now * c, speed_now * s];
        let time_to_collision_s = self
            .movers
            .iter()
            .filter_map(|m| {
                predict(
                    (pose.x, pose.y, pose.heading),
                    v_a,
                    cfg.footprint,
                    &[m.position],
                    m.velocity,
                    m.radius + 2.0 * m.sigma,
                )
            })
            .map(|p| p.t_c)
            .min_by(f64::total_cmp);
        Decision {
            speed,
            heading: choice.heading,
            mode: if choice.action == Action::NoSafeOption {
                DriveMode::Stop
            } else {
                DriveMode::Drive
            },
            mission,
            behaviour: Some(bug.behaviour),
            action: Some(choice.action),
            hold: None,
            time_to_collision_s,
            movers: self.movers.len(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_the_thesis_figures() {
        let c = PlannerConfig::default();
        assert_eq!(
            (c.footprint.half_length, c.footprint.half_width),
            (0.5, 0.3)
        );
        assert_eq!((c.inflation_m, c.range_m), (0.8, 20.0));
        assert_eq!((c.cruise_mps, c.goal_tolerance_m), (0.25, 0.25));
        assert_eq!(c.heading_full_rad, 20f64.to_radians());
        assert_eq!(c.heading_stop_rad, 75f64.to_radians());
        assert_eq!((c.command_valid_s, c.tracks_timeout_s), (0.3, 0.5));
        assert_eq!((c.bins, c.mask_margin_m), (360, 0.3));
        assert_eq!(
            (c.min_obstacle_radius_m, c.min_mover_speed_mps),
            (0.25, 0.08)
        );
        assert_eq!(c.at_rest_mps, 0.02);
        let b = c.bug;
        assert_eq!((b.jump_m, b.h_patience, b.wall_distance_m), (1.0, 5, 1.2));
        assert_eq!(b.follow_gain, 1.0, "1 rad/m through degrees");
        assert_eq!(
            (b.lost_m, b.loop_radius_m, b.loop_min_arc_m),
            (3.0, 0.6, 6.0)
        );
        let p = c.policy;
        assert_eq!((p.horizon_s, p.step_s, p.margin_m), (10.0, 0.25, 0.5));
        assert_eq!(p.offsets_rad[7], 135f64.to_radians());
        assert_eq!(p.side_margin_rad, 15f64.to_radians());
        // The vehicle's limits (Table 5.1): what every launched planner used.
        assert_eq!((p.accel_mps2, p.decel_mps2), (0.125, 0.5));
        assert_eq!((p.turn_rate_radps, p.max_speed_mps), (0.6, 0.5));
    }
}
