//! Tangent bug (Kamon, Rivlin, Rimon; docs/algorithms.md#tangent-bug) on static
//! geometry, in C-space ([`FreeSpace`]).
//!
//! * Motion-to-goal: straight to the goal when the way is free within
//!   range, else towards the endpoint O_i minimising h = d(x, O_i) +
//!   d(O_i, goal). When h has grown by more than `h_epsilon_m` over its
//!   best for `h_patience` scans in a row, the vehicle is at a local
//!   minimum: boundary following.
//! * Boundary following on the side of the last endpoint, at
//!   `wall_distance_m` from the nearest point, keeping d_followed (the
//!   followed obstacle's closest sensed point to the goal) and d_reach
//!   (Kamon: the closest point to the goal the vehicle can drive to from
//!   here); leave when d_reach < d_followed - `leave_epsilon_m`.
//! * Unreachable when the vehicle comes back within `loop_radius_m` of
//!   where boundary following began after at least `loop_min_arc_m`.
//!
//! The hysteresis (h over several scans, d_reach against d_followed with a
//! margin, keeping the side of the endpoint unless another is clearly
//! better) is what keeps a noisy scan from toggling the behaviours
//! (docs/algorithms.md#hysteresis-against-a-noisy-scan).
use crate::free_space::{Endpoint, FreeSpace};
use agv_shared::geometry::{dist, wrap_angle as wrap};

/// Tangent bug's tuning.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BugConfig {
    /// A jump of the free distance larger than this is an endpoint, m.
    pub jump_m: f64,
    /// Growth of h over its best that counts as "h increases", m.
    pub h_epsilon_m: f64,
    /// Consecutive scans h must have grown before boundary following.
    pub h_patience: u32,
    /// An endpoint on the other side replaces the current side's only when
    /// its h is shorter by this, m.
    pub switch_gain_m: f64,
    /// Coming back to the straight way needs this much more room than
    /// staying on it, m (a gap at the edge of fitting must not flicker).
    pub visible_hysteresis_m: f64,
    /// Leave when d_reach < d_followed - this, m.
    pub leave_epsilon_m: f64,
    /// Distance from the vehicle's centre to the followed boundary, m.
    pub wall_distance_m: f64,
    /// Heading correction per metre of distance error, rad/m.
    pub follow_gain: f64,
    /// Boundary following needs this much free distance ahead, m.
    pub lookahead_m: f64,
    /// Points closer than this belong to the same obstacle: the vehicle
    /// cannot pass between them, m.
    pub cluster_gap_m: f64,
    /// The followed boundary is lost when the nearest point is farther
    /// than this, m.
    pub lost_m: f64,
    /// Back within this of the start of boundary following ...
    pub loop_radius_m: f64,
    /// ... after at least this much driving: a full loop, m.
    pub loop_min_arc_m: f64,
}

impl BugConfig {
    /// The settings a parameter file's `[planner.bug]` gives.
    pub fn from_params(p: &agv_shared::params::BugParams) -> Self {
        Self {
            jump_m: p.jump_m,
            h_epsilon_m: p.h_epsilon_m,
            h_patience: p.h_patience,
            switch_gain_m: p.switch_gain_m,
            visible_hysteresis_m: p.visible_hysteresis_m,
            leave_epsilon_m: p.leave_epsilon_m,
            wall_distance_m: p.wall_distance_m,
            follow_gain: p.follow_gain_deg_per_m.to_radians(),
            lookahead_m: p.lookahead_m,
            cluster_gap_m: p.cluster_gap_m,
            lost_m: p.lost_m,
            loop_radius_m: p.loop_radius_m,
            loop_min_arc_m: p.loop_min_arc_m,
        }
    }
}

impl Default for BugConfig {
    /// The default `[planner.bug]`.
    fn default() -> Self {
        Self::from_params(&agv_shared::params::BugParams::default())
    }
}

/// Which of the two behaviours is active.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Behaviour {
    /// Towards the goal or the best endpoint.
    MotionToGoal,
    /// Along the blocking obstacle.
    BoundaryFollowing,
}

/// One step's result.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BugOutput {
    /// Heading to drive, world, rad.
    pub heading: f64,
    /// The behaviour that chose it.
    pub behaviour: Behaviour,
    /// Where it leads (the goal, an endpoint, or the followed point), m.
    pub target: [f64; 2],
    /// Whether the goal is visible along a free straight line.
    pub goal_visible: bool,
    /// A full loop round the obstacle without leaving: give up.
    pub unreachable: bool,
}

/// Tangent bug's state between scans.
#[derive(Debug, Clone)]
pub struct TangentBug {
    config: BugConfig,
    behaviour: Behaviour,
    h_best: f64,
    h_worse: u32,
    side: i8,
    goal_was_visible: bool,
    d_followed: f64,
    hit: [f64; 2],
    arc: f64,
    last: Option<[f64; 2]>,
    endpoints: Vec<Endpoint>,
}

impl TangentBug {
    /// Starts in motion-to-goal.
    pub fn new(config: BugConfig) -> Self {
        Self {
            config,
            behaviour: Behaviour::MotionToGoal,
            h_best: f64::INFINITY,
            h_worse: 0,
            side: 0,
            goal_was_visible: true,
            d_followed: f64::INFINITY,
            hit: [0.0; 2],
            arc: 0.0,
            last: None,
            endpoints: Vec::with_capacity(64),
        }
    }

    /// Forgets the obstacle history (new goal).
    pub fn reset(&mut self) {
        *self = Self::new(self.config);
    }

    /// The active behaviour.
    pub fn behaviour(&self) -> Behaviour {
        self.behaviour
    }

    /// One step at `pos` towards `goal`; `free` was computed at `pos` from
    /// `points` (static, world, in beam order).
    pub fn step(
        &mut self,
        pos: [f64; 2],
        goal: [f64; 2],
        free: &FreeSpace,
        points: &[[f64; 2]],
    ) -> BugOutput {
        if let Some(last) = self.last {
            self.arc += dist(last, pos);
        }
        self.last = Some(pos);
        if self.behaviour == Behaviour::BoundaryFollowing {
            if let Some(out) = self.follow(pos, goal, free, points) {
                return out;
            }
            self.behaviour = Behaviour::MotionToGoal;
            self.h_best = f64::INFINITY;
            self.h_worse = 0;
        }
        self.motion_to_goal(pos, goal, free, points)
    }

    fn motion_to_goal(
        &mut self,
        pos: [f64; 2],
        goal: [f64; 2],
        free: &FreeSpace,
        points: &[[f64; 2]],
    ) -> BugOutput {
        let to_goal = (goal[1] - pos[1]).atan2(goal[0] - pos[0]);
        let extra = if self.goal_was_visible {
            0.0
        } else {
            self.config.visible_hysteresis_m
        };
        let visible = free.known(to_goal) && corridor_clear(pos, goal, free, points, extra);
        self.goal_was_visible = visible;
        if visible {
            self.h_best = self.h_best.min(dist(pos, goal));
            self.h_worse = 0;
            return BugOutput {
                heading: to_goal,
                behaviour: Behaviour::MotionToGoal,
                target: goal,
                goal_visible: true,
                unreachable: false,
            };
        }
        free.endpoints(self.config.jump_m, &mut self.endpoints);
        let h = |e: &Endpoint| e.distance + dist(e.at, goal);
        let best = self
            .endpoints
            .iter()
            .min_by(|a, b| h(a).total_cmp(&h(b)))
            .copied();
        let Some(mut chosen) = best else {
            // Enclosed within the field of view: nothing to move towards.
            return self.start_following(pos, goal, free, points, to_goal);
        };
        if self.side != 0
            && let Some(same) = self
                .endpoints
                .iter()
                .filter(|e| e.side == self.side)
                .min_by(|a, b| h(a).total_cmp(&h(b)))
            && h(same) < h(&chosen) + self.config.switch_gain_m
        {
            chosen = *same;
        }
        self.side = chosen.side;
        let h_now = h(&chosen);
        if h_now > self.h_best + self.config.h_epsilon_m {
            self.h_worse += 1;
        } else {
            self.h_worse = 0;
        }
        self.h_best = self.h_best.min(h_now);
        if self.h_worse >= self.config.h_patience {
            return self.start_following(pos, goal, free, points, chosen.heading);
        }
        BugOutput {
            heading: chosen.heading,
            behaviour: Behaviour::MotionToGoal,
            target: chosen.at,
            goal_visible: false,
            unreachable: false,
        }
    }

    fn start_following(
        &mut self,
        pos: [f64; 2],
        goal: [f64; 2],
        free: &FreeSpace,
        points: &[[f64; 2]],
        fallback_heading: f64,
    ) -> BugOutput {
        if self.side == 0 {
            self.side = 1;
        }
        self.behaviour = Behaviour::BoundaryFollowing;
        self.d_followed = f64::INFINITY;
        self.hit = pos;
        self.arc = 0.0;
        self.follow(pos, goal, free, points).unwrap_or(BugOutput {
            heading: fallback_heading,
            behaviour: Behaviour::BoundaryFollowing,
            target: pos,
            goal_visible: false,
            unreachable: false,
        })
    }

    /// None: leave boundary following (leaving condition, or the boundary
    /// is lost).
    fn follow(
        &mut self,
        pos: [f64; 2],
        goal: [f64; 2],
        free: &FreeSpace,
        points: &[[f64; 2]],
    ) -> Option<BugOutput> {
        let (nearest, d) = points
            .iter()
            .enumerate()
            .map(|(i, p)| (i, dist(*p, pos)))
            .min_by(|a, b| a.1.total_cmp(&b.1))?;
        if d > self.config.lost_m {
            return None;
        }
        let followed = self.cluster_min_to_goal(points, nearest, goal);
        self.d_followed = self.d_followed.min(followed);
        if free.reach_distance(goal) < self.d_followed - self.config.leave_epsilon_m {
            return None;
        }
        let unreachable = self.arc >= self.config.loop_min_arc_m
            && dist(pos, self.hit) < self.config.loop_radius_m;
        let q = points[nearest];
        let side = f64::from(self.side);
        let psi = (q[1] - pos[1]).atan2(q[0] - pos[0]);
        let correction = (self.config.follow_gain * (self.config.wall_distance_m - d))
            .clamp(-core::f64::consts::FRAC_PI_4, core::f64::consts::FRAC_PI_4);
        let mut heading = wrap(psi + side * (core::f64::consts::FRAC_PI_2 + correction));
        // A concave corner ahead: turn away from the wall until there is room.
        let step = core::f64::consts::TAU / free.bins() as f64;
        for _ in 0..free.bins() / 2 {
            if free.free(heading) >= self.config.lookahead_m {
                break;
            }
            heading = wrap(heading + side * step);
        }
        Some(BugOutput {
            heading,
            behaviour: Behaviour::BoundaryFollowing,
            target: q,
            goal_visible: false,
            unreachable,
        })
    }

    /// The followed obstacle: the run of points (beam order) around
    /// `index` with no gap the vehicle fits through; its point closest to
    /// the goal.
    fn cluster_min_to_goal(&self, points: &[[f64; 2]], index: usize, goal: [f64; 2]) -> f64 {
        let gap = self.config.cluster_gap_m;
        let mut best = dist(points[index], goal);
        let mut i = index;
        while i > 0 && dist(points[i - 1], points[i]) < gap {
            i -= 1;
            best = best.min(dist(points[i], goal));
        }
        let mut j = index;
        while j + 1 < points.len() && dist(points[j + 1], points[j]) < gap {
            j += 1;
            best = best.min(dist(points[j], goal));
        }
        best
    }
}

/// Whether the capsule of radius `free.radius() + extra` from `pos` to the
/// goal (or to the planning range) holds no static point ahead.
fn corridor_clear(
    pos: [f64; 2],
    goal: [f64; 2],
    free: &FreeSpace,
    points: &[[f64; 2]],
    extra: f64,
) -> bool {
    let d = dist(pos, goal);
    if d < 1e-9 {
        return true;
    }
    let u = [(goal[0] - pos[0]) / d, (goal[1] - pos[1]) / d];
    let length = d.min(free.range());
    let radius = free.radius() + extra;
    // Only what lies ahead blocks the way: a point beside or behind the
    // vehicle (it may be closer than the radius while passing a corner)
    // says nothing about the way to the goal.
    points.iter().all(|p| {
        let (dx, dy) = (p[0] - pos[0], p[1] - pos[1]);
        let along = dx * u[0] + dy * u[1];
        along <= 0.0 || {
            let along = along.min(length);
            (dx - along * u[0]).hypot(dy - along * u[1]) >= radius
        }
    })
}
