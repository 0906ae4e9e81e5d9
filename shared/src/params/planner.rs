//! `[planner]`, `[planner.bug]` and `[planner.policy]`: the planner's
//! speeds, ranges and deadlines, tangent bug, and the moving-obstacle
//! policy. The policy's acceleration, braking and turn-rate limits are the
//! vehicle's (`[vehicle]`).
use super::check::Check;
use serde::{Deserialize, Serialize};

/// The planner.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlannerParams {
    /// Speed when nothing is in the way (at most the vehicle's top speed), m/s.
    pub cruise_mps: f64,
    /// Top speed the velocity policy may speed up to, m/s (at most the
    /// vehicle's).
    pub max_speed_mps: f64,
    /// The disc the vehicle is inflated to against static geometry: half
    /// its width plus the clearance wanted, m.
    pub inflation_m: f64,
    /// Kept between the footprint's side and a jamb in a gap narrower than
    /// the disc: a gap at least the footprint's width plus twice this is
    /// driven through centred and straight, m.
    pub door_clearance_m: f64,
    /// Planning range, m.
    pub range_m: f64,
    /// Goal tolerance when the goal gives none, m.
    pub goal_tolerance_m: f64,
    /// A drive command is valid this long, s.
    pub command_valid_s: f64,
    /// A scan older than this is stale: the vehicle holds, s.
    pub scan_timeout_s: f64,
    /// A fused pose older than this is stale, s.
    pub pose_timeout_s: f64,
    /// A track list older than this is stale, s.
    pub tracks_timeout_s: f64,
    /// A fused pose whose last NAV-200 fix is older than this is dead
    /// reckoning, s ...
    pub nav_timeout_s: f64,
    /// ... and the vehicle drives no faster than this then, m/s.
    pub dead_reckoning_mps: f64,
    /// Below this heading error the full speed is allowed, deg ...
    pub heading_full_deg: f64,
    /// ... above this the vehicle turns on the spot, deg.
    pub heading_stop_deg: f64,
    /// Headings of the free-space function (at least 8).
    pub bins: u32,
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
    pub bug: BugParams,
    /// The moving-obstacle policy.
    pub policy: PolicyParams,
}

impl Default for PlannerParams {
    fn default() -> Self {
        Self {
            cruise_mps: 0.25,
            max_speed_mps: 0.5,
            inflation_m: 0.8,
            door_clearance_m: 0.35,
            range_m: 20.0,
            goal_tolerance_m: 0.25,
            command_valid_s: 0.3,
            scan_timeout_s: 0.3,
            pose_timeout_s: 0.3,
            tracks_timeout_s: 0.5,
            nav_timeout_s: 1.0,
            dead_reckoning_mps: 0.1,
            heading_full_deg: 20.0,
            heading_stop_deg: 75.0,
            bins: 360,
            mask_margin_m: 0.3,
            min_obstacle_radius_m: 0.25,
            min_mover_speed_mps: 0.08,
            at_rest_mps: 0.02,
            bug: BugParams::default(),
            policy: PolicyParams::default(),
        }
    }
}

/// `[planner.bug]`: tangent bug's motion to goal and boundary following.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BugParams {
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
    /// Heading correction per metre of distance error, deg/m (57.3: 1 rad/m).
    pub follow_gain_deg_per_m: f64,
    /// Boundary following needs this much free distance ahead, m.
    pub lookahead_m: f64,
    /// Points closer than this belong to the same obstacle: the vehicle
    /// cannot pass between them, m.
    pub cluster_gap_m: f64,
    /// The followed boundary is lost when the nearest point is farther
    /// than this, m (at least `wall_distance_m`).
    pub lost_m: f64,
    /// Back within this of the start of boundary following ...
    pub loop_radius_m: f64,
    /// ... after at least this much driving: a full loop, unreachable, m.
    pub loop_min_arc_m: f64,
}

impl Default for BugParams {
    fn default() -> Self {
        Self {
            jump_m: 1.0,
            h_epsilon_m: 0.3,
            h_patience: 5,
            switch_gain_m: 0.5,
            visible_hysteresis_m: 0.15,
            leave_epsilon_m: 0.3,
            wall_distance_m: 1.2,
            follow_gain_deg_per_m: 1f64.to_degrees(),
            lookahead_m: 1.0,
            cluster_gap_m: 0.7,
            lost_m: 3.0,
            loop_radius_m: 0.6,
            loop_min_arc_m: 6.0,
        }
    }
}

/// `[planner.policy]`: the rollouts of the moving-obstacle policy.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PolicyParams {
    /// Prediction horizon, s.
    pub horizon_s: f64,
    /// Rollout step, s (at most the horizon).
    pub step_s: f64,
    /// Gap kept between footprint and obstacle, m.
    pub margin_m: f64,
    /// Passing ahead must stay safe with the obstacle this much further, s.
    pub pass_ahead_s: f64,
    /// Speed candidates are this far apart, m/s.
    pub speed_step_mps: f64,
    /// Heading offsets tried for steering around, deg, smallest first.
    /// Past 90 deg the vehicle turns away from the goal to dodge: a person
    /// walking at a vehicle too close to pass is evaded, not waited for.
    pub offsets_deg: [f64; 8],
    /// How much smaller the other side's offset must be to leave the
    /// preferred side, deg.
    pub side_margin_deg: f64,
    /// Stopping short of static geometry by this, m.
    pub static_margin_m: f64,
    /// Behind an obstacle going the same way in a passage, the gap kept
    /// grows by this much per m/s of speed: the time headway, s ...
    pub headway_s: f64,
    /// ... on top of this gap, bumper to obstacle, m.
    pub follow_gap_m: f64,
    /// Narrower than this across (wall to wall, through the vehicle) is a
    /// passage: there the vehicle follows instead of overtaking, and
    /// stands aside for someone coming head-on instead of steering round, m.
    pub passage_width_m: f64,
    /// Standing aside, the footprint keeps this from the oncoming
    /// obstacle's swept band (beyond its radius and 2 sigma), m ...
    pub yield_margin_m: f64,
    /// ... for one coming head-on nearer than this, bumper to obstacle, m.
    pub yield_distance_m: f64,
}

impl Default for PolicyParams {
    fn default() -> Self {
        Self {
            horizon_s: 10.0,
            step_s: 0.25,
            margin_m: 0.5,
            pass_ahead_s: 2.0,
            speed_step_mps: 0.05,
            offsets_deg: [10.0, 20.0, 30.0, 45.0, 60.0, 80.0, 110.0, 135.0],
            side_margin_deg: 15.0,
            static_margin_m: 0.2,
            headway_s: 2.0,
            follow_gap_m: 1.0,
            passage_width_m: 6.0,
            yield_margin_m: 0.3,
            yield_distance_m: 8.0,
        }
    }
}

/// The keys of `planner.policy.offsets_deg`'s elements.
const OFFSET_KEYS: [&str; 8] = [
    "planner.policy.offsets_deg[0]",
    "planner.policy.offsets_deg[1]",
    "planner.policy.offsets_deg[2]",
    "planner.policy.offsets_deg[3]",
    "planner.policy.offsets_deg[4]",
    "planner.policy.offsets_deg[5]",
    "planner.policy.offsets_deg[6]",
    "planner.policy.offsets_deg[7]",
];

impl PlannerParams {
    /// A checked range per key, the nested sections' included (that the
    /// stop heading exceeds the full-speed one is checked on its own).
    pub(super) fn ranges(&self) -> Vec<Check> {
        let (b, p) = (&self.bug, &self.policy);
        let mut checks = vec![
            ("planner.cruise_mps", self.cruise_mps, 0.001, 10.0),
            ("planner.max_speed_mps", self.max_speed_mps, 0.001, 10.0),
            ("planner.inflation_m", self.inflation_m, 0.01, 10.0),
            (
                "planner.door_clearance_m",
                self.door_clearance_m,
                0.05,
                10.0,
            ),
            ("planner.range_m", self.range_m, 0.1, 80.0),
            (
                "planner.goal_tolerance_m",
                self.goal_tolerance_m,
                0.01,
                100.0,
            ),
            ("planner.command_valid_s", self.command_valid_s, 0.001, 0.5),
            ("planner.scan_timeout_s", self.scan_timeout_s, 0.001, 10.0),
            ("planner.pose_timeout_s", self.pose_timeout_s, 0.001, 10.0),
            (
                "planner.tracks_timeout_s",
                self.tracks_timeout_s,
                0.001,
                10.0,
            ),
            ("planner.nav_timeout_s", self.nav_timeout_s, 0.001, 60.0),
            (
                "planner.dead_reckoning_mps",
                self.dead_reckoning_mps,
                0.0,
                10.0,
            ),
            (
                "planner.heading_full_deg",
                self.heading_full_deg,
                0.0,
                179.0,
            ),
            (
                "planner.heading_stop_deg",
                self.heading_stop_deg,
                1.0,
                180.0,
            ),
            ("planner.bins", f64::from(self.bins), 8.0, 3600.0),
            ("planner.mask_margin_m", self.mask_margin_m, 0.0, 10.0),
            (
                "planner.min_obstacle_radius_m",
                self.min_obstacle_radius_m,
                0.01,
                10.0,
            ),
            (
                "planner.min_mover_speed_mps",
                self.min_mover_speed_mps,
                0.0,
                10.0,
            ),
            ("planner.at_rest_mps", self.at_rest_mps, 0.001, 1.0),
            ("planner.bug.jump_m", b.jump_m, 0.01, 100.0),
            ("planner.bug.h_epsilon_m", b.h_epsilon_m, 0.0, 100.0),
            (
                "planner.bug.h_patience",
                f64::from(b.h_patience),
                1.0,
                1000.0,
            ),
            ("planner.bug.switch_gain_m", b.switch_gain_m, 0.0, 100.0),
            (
                "planner.bug.visible_hysteresis_m",
                b.visible_hysteresis_m,
                0.0,
                10.0,
            ),
            ("planner.bug.leave_epsilon_m", b.leave_epsilon_m, 0.0, 100.0),
            (
                "planner.bug.wall_distance_m",
                b.wall_distance_m,
                0.01,
                100.0,
            ),
            (
                "planner.bug.follow_gain_deg_per_m",
                b.follow_gain_deg_per_m,
                0.0,
                3600.0,
            ),
            ("planner.bug.lookahead_m", b.lookahead_m, 0.0, 100.0),
            ("planner.bug.cluster_gap_m", b.cluster_gap_m, 0.01, 100.0),
            ("planner.bug.lost_m", b.lost_m, b.wall_distance_m, 100.0),
            ("planner.bug.loop_radius_m", b.loop_radius_m, 0.01, 100.0),
            (
                "planner.bug.loop_min_arc_m",
                b.loop_min_arc_m,
                0.0,
                10_000.0,
            ),
            ("planner.policy.horizon_s", p.horizon_s, 0.1, 60.0),
            ("planner.policy.step_s", p.step_s, 0.001, p.horizon_s),
            ("planner.policy.margin_m", p.margin_m, 0.0, 10.0),
            ("planner.policy.pass_ahead_s", p.pass_ahead_s, 0.0, 60.0),
            (
                "planner.policy.speed_step_mps",
                p.speed_step_mps,
                0.001,
                1.0,
            ),
            (
                "planner.policy.side_margin_deg",
                p.side_margin_deg,
                0.0,
                180.0,
            ),
            (
                "planner.policy.static_margin_m",
                p.static_margin_m,
                0.0,
                10.0,
            ),
            ("planner.policy.headway_s", p.headway_s, 0.1, 60.0),
            ("planner.policy.follow_gap_m", p.follow_gap_m, 0.0, 50.0),
            (
                "planner.policy.passage_width_m",
                p.passage_width_m,
                0.0,
                100.0,
            ),
            ("planner.policy.yield_margin_m", p.yield_margin_m, 0.0, 10.0),
            (
                "planner.policy.yield_distance_m",
                p.yield_distance_m,
                0.0,
                100.0,
            ),
        ];
        // Smallest first, each within a half turn.
        let mut low = 0.0;
        for (key, &offset) in OFFSET_KEYS.iter().zip(&p.offsets_deg) {
            checks.push((key, offset, low, 180.0));
            low = offset;
        }
        checks
    }
}
