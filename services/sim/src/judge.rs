//! The run judge: collision of the footprint (1.0 x 0.6 m, centred on the
//! axle midpoint) with every obstacle and wall, minimum clearance, goal
//! reached, time limit, and the run report of SCENARIOS.md.
use crate::scenario::{Scenario, Shape};
use serde::{Deserialize, Serialize};

/// Trajectory samples per second in the report.
pub const TRAJECTORY_HZ: f64 = 10.0;
/// Faster than this counts as moving, m/s.
const MOVING_MPS: f64 = 0.02;
/// Slower than this counts as at rest, m/s.
const REST_MPS: f64 = 0.005;

/// The run report (format 1).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Report {
    /// Always 1.
    pub format: u32,
    /// Scenario name.
    pub scenario: String,
    /// "sim" or "launch".
    pub mode: String,
    /// Whether the goal was reached within the time limit.
    pub reached_goal: bool,
    /// Whether the footprint ever touched an obstacle or wall.
    pub collided: bool,
    /// When it first did, s.
    pub first_collision_s: Option<f64>,
    /// Smallest gap between footprint and any obstacle or wall, m.
    pub min_clearance_m: f64,
    /// When the goal was reached, s.
    pub time_to_goal_s: Option<f64>,
    /// `time_to_goal_s` over the straight line's time at the scenario's
    /// cruise speed (1.0: no time lost), when the goal was reached.
    #[serde(default)]
    pub time_ratio: Option<f64>,
    /// Time spent at rest after first moving and before the goal, s:
    /// waiting for obstacles to pass, or held.
    #[serde(default)]
    pub waiting_s: f64,
    /// Distance driven, m.
    pub path_length_m: f64,
    /// Start to goal, m.
    pub straight_line_m: f64,
    /// Times the vehicle came to rest before the goal.
    pub stops: u32,
    /// Top speed, m/s.
    pub max_speed_mps: f64,
    /// Simulated time judged, s.
    pub sim_time_s: f64,
    /// Wall time, s.
    pub wall_time_s: f64,
    /// [t, x, y, heading, v, omega] at 10 Hz.
    pub trajectory: Vec<[f64; 6]>,
    /// Tracker accuracy against the truth, when tracks were seen.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tracking: Option<crate::tracking::TrackingReport>,
}

/// What a judge has seen so far: saved by a world process and taken up
/// again by its restarted successor, so a verdict (a collision, the least
/// clearance, the stops, the time) survives the restart.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct JudgeState {
    /// The report so far.
    pub report: Report,
    last: Option<(f64, f64)>,
    next_sample_s: f64,
    moving: bool,
    #[serde(default)]
    has_moved: bool,
    #[serde(default)]
    last_t_s: Option<f64>,
}

/// Watches a run.
#[derive(Debug, Clone)]
pub struct Judge {
    scenario: Scenario,
    half: [f64; 2],
    report: Report,
    last: Option<(f64, f64)>,
    next_sample_s: f64,
    moving: bool,
    has_moved: bool,
    last_t_s: Option<f64>,
}

fn corners(x: f64, y: f64, heading: f64, half: [f64; 2]) -> [[f64; 2]; 4] {
    let (s, c) = heading.sin_cos();
    let mut out = [[0.0; 2]; 4];
    for (k, (sx, sy)) in [(1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0), (1.0, -1.0)]
        .into_iter()
        .enumerate()
    {
        let (lx, ly) = (sx * half[0], sy * half[1]);
        out[k] = [x + c * lx - s * ly, y + s * lx + c * ly];
    }
    out
}

fn point_segment(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let ab = [b[0] - a[0], b[1] - a[1]];
    let len2 = ab[0] * ab[0] + ab[1] * ab[1];
    let t = if len2 > 0.0 {
        (((p[0] - a[0]) * ab[0] + (p[1] - a[1]) * ab[1]) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p[0] - a[0] - t * ab[0]).hypot(p[1] - a[1] - t * ab[1])
}

fn inside(p: [f64; 2], poly: &[[f64; 2]; 4]) -> bool {
    (0..4).all(|i| {
        let (a, b) = (poly[i], poly[(i + 1) % 4]);
        (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]) >= 0.0
    })
}

impl Report {
    /// One line for a human.
    pub fn summary(&self) -> String {
        let goal = match (self.time_to_goal_s, self.time_ratio) {
            (Some(t), Some(ratio)) => {
                format!("goal reached in {t:.1} s ({ratio:.2}x the straight line at cruise)")
            }
            (Some(t), None) => format!("goal reached in {t:.1} s"),
            (None, _) => format!("goal not reached in {:.1} s", self.sim_time_s),
        };
        let collision = match self.first_collision_s {
            Some(t) => format!("COLLISION at {t:.1} s"),
            None => "no collision".to_owned(),
        };
        format!(
            "{} ({}): {goal}, {collision}, min clearance {:.2} m, path {:.1} m (straight {:.1} m), stops {}, waited {:.1} s, max speed {:.2} m/s, wall {:.2} s",
            self.scenario,
            self.mode,
            self.min_clearance_m,
            self.path_length_m,
            self.straight_line_m,
            self.stops,
            self.waiting_s,
            self.max_speed_mps,
            self.wall_time_s
        )
    }
}

/// Distance between two convex quadrilaterals (counter-clockwise), 0 when
/// they overlap.
fn rect_distance(a: &[[f64; 2]; 4], b: &[[f64; 2]; 4]) -> f64 {
    if a.iter().any(|p| inside(*p, b)) || b.iter().any(|p| inside(*p, a)) {
        return 0.0;
    }
    let mut d = f64::INFINITY;
    for i in 0..4 {
        for p in a {
            d = d.min(point_segment(*p, b[i], b[(i + 1) % 4]));
        }
        for p in b {
            d = d.min(point_segment(*p, a[i], a[(i + 1) % 4]));
        }
    }
    // Edges crossing without a corner inside (a cross shape).
    for i in 0..4 {
        for j in 0..4 {
            if segments_cross(a[i], a[(i + 1) % 4], b[j], b[(j + 1) % 4]) {
                return 0.0;
            }
        }
    }
    d
}

fn segments_cross(p1: [f64; 2], p2: [f64; 2], q1: [f64; 2], q2: [f64; 2]) -> bool {
    let cross = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| {
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    };
    let d1 = cross(q1, q2, p1);
    let d2 = cross(q1, q2, p2);
    let d3 = cross(p1, p2, q1);
    let d4 = cross(p1, p2, q2);
    d1 * d2 < 0.0 && d3 * d4 < 0.0
}

impl Judge {
    /// A judge for `scenario` with a footprint of `length` x `width`.
    pub fn new(scenario: &Scenario, length: f64, width: f64, mode: &str) -> Self {
        Self {
            half: [length / 2.0, width / 2.0],
            report: Report {
                format: 1,
                scenario: scenario.name.clone(),
                mode: mode.to_owned(),
                reached_goal: false,
                collided: false,
                first_collision_s: None,
                min_clearance_m: f64::INFINITY,
                time_to_goal_s: None,
                time_ratio: None,
                waiting_s: 0.0,
                path_length_m: 0.0,
                straight_line_m: (scenario.goal[0] - scenario.start[0])
                    .hypot(scenario.goal[1] - scenario.start[1]),
                stops: 0,
                max_speed_mps: 0.0,
                sim_time_s: 0.0,
                wall_time_s: 0.0,
                trajectory: Vec::new(),
                tracking: None,
            },
            scenario: scenario.clone(),
            last: None,
            next_sample_s: 0.0,
            moving: false,
            has_moved: false,
            last_t_s: None,
        }
    }

    /// The footprint's clearance at a pose and time, m (0 = touching).
    pub fn clearance(&self, x: f64, y: f64, heading: f64, t_s: f64) -> f64 {
        let me = corners(x, y, heading, self.half);
        let mut d = f64::INFINITY;
        for o in &self.scenario.obstacles {
            let (c, _) = o.state_at(t_s);
            let gap = match o.shape {
                Shape::Disc { radius } => {
                    let centre = if inside(c, &me) {
                        0.0
                    } else {
                        (0..4)
                            .map(|i| point_segment(c, me[i], me[(i + 1) % 4]))
                            .fold(f64::INFINITY, f64::min)
                    };
                    (centre - radius).max(0.0)
                }
                Shape::Box { size, heading_rad } => rect_distance(
                    &me,
                    &corners(c[0], c[1], heading_rad, [size[0] / 2.0, size[1] / 2.0]),
                ),
            };
            d = d.min(gap);
        }
        if self.scenario.walls {
            let b = self.scenario.bounds;
            for p in me {
                d = d.min(
                    (p[0] - b[0])
                        .min(b[2] - p[0])
                        .min(p[1] - b[1])
                        .min(b[3] - p[1])
                        .max(0.0),
                );
            }
        }
        d
    }

    /// Records the true state at `t_s`.
    pub fn observe(&mut self, t_s: f64, x: f64, y: f64, heading: f64, v: f64, omega: f64) {
        let r = &mut self.report;
        r.sim_time_s = t_s;
        if let Some((lx, ly)) = self.last {
            r.path_length_m += (x - lx).hypot(y - ly);
        }
        self.last = Some((x, y));
        r.max_speed_mps = r.max_speed_mps.max(v.abs());
        let clearance = self.clearance(x, y, heading, t_s);
        let r = &mut self.report;
        r.min_clearance_m = r.min_clearance_m.min(clearance);
        if clearance <= 0.0 && !r.collided {
            r.collided = true;
            r.first_collision_s = Some(t_s);
        }
        let at_goal = (x - self.scenario.goal[0]).hypot(y - self.scenario.goal[1])
            <= self.scenario.goal_tolerance;
        if at_goal && r.time_to_goal_s.is_none() && t_s <= self.scenario.time_limit_s {
            r.time_to_goal_s = Some(t_s);
            r.reached_goal = true;
            let straight_s = r.straight_line_m / self.scenario.cruise_speed;
            r.time_ratio = (straight_s > 0.0).then(|| t_s / straight_s);
        }
        // The interval since the last sample was spent as the last sample
        // left the vehicle: at rest, it counts as waiting.
        let dt = self.last_t_s.map_or(0.0, |last| (t_s - last).max(0.0));
        self.last_t_s = Some(t_s);
        if self.has_moved && !self.moving && r.time_to_goal_s.is_none() {
            r.waiting_s += dt;
        }
        if v.abs() > MOVING_MPS {
            self.moving = true;
            self.has_moved = true;
        } else if self.moving && v.abs() < REST_MPS {
            self.moving = false;
            if r.time_to_goal_s.is_none() {
                r.stops += 1;
            }
        }
        if t_s >= self.next_sample_s {
            r.trajectory.push([t_s, x, y, heading, v, omega]);
            self.next_sample_s = t_s + 1.0 / TRAJECTORY_HZ;
        }
    }

    /// The report as it stands (no copy; the wall time is not set).
    pub fn so_far(&self) -> &Report {
        &self.report
    }

    /// What it has seen so far.
    pub fn state(&self) -> JudgeState {
        let mut report = self.report.clone();
        // JSON has no infinity: "no clearance yet" is the largest number.
        if !report.min_clearance_m.is_finite() {
            report.min_clearance_m = f64::MAX;
        }
        JudgeState {
            report,
            last: self.last,
            next_sample_s: self.next_sample_s,
            moving: self.moving,
            has_moved: self.has_moved,
            last_t_s: self.last_t_s,
        }
    }

    /// Goes on from `state`, which must be of this scenario.
    pub fn resume(&mut self, state: JudgeState) -> Result<(), String> {
        if state.report.scenario != self.report.scenario {
            return Err(format!(
                "the saved verdict is of scenario {:?}, not {:?}",
                state.report.scenario, self.report.scenario
            ));
        }
        self.report = state.report;
        self.last = state.last;
        self.next_sample_s = state.next_sample_s;
        self.moving = state.moving;
        // A state saved before `has_moved` existed: it had moved if it
        // was moving or had driven anywhere.
        self.has_moved = state.has_moved || state.moving || self.report.path_length_m > 0.0;
        self.last_t_s = state.last_t_s;
        Ok(())
    }

    /// Sets the tracking metrics for the report.
    pub fn set_tracking(&mut self, tracking: crate::tracking::TrackingReport) {
        self.report.tracking = Some(tracking);
    }

    /// Whether the run is over: goal reached or time limit passed.
    pub fn finished(&self) -> bool {
        self.report.reached_goal || self.report.sim_time_s > self.scenario.time_limit_s
    }

    /// The report so far, with the wall time.
    pub fn report(&self, wall_time_s: f64) -> Report {
        let mut r = self.report.clone();
        r.wall_time_s = wall_time_s;
        if !r.min_clearance_m.is_finite() {
            r.min_clearance_m = f64::MAX;
        }
        r
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    fn static_scenario() -> Scenario {
        Scenario::load(
            &Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/scenarios/thesis-static.toml"),
        )
        .expect("scenario")
    }

    #[test]
    fn clearance_to_the_boxes_and_collision() {
        let s = static_scenario();
        let j = Judge::new(&s, 1.0, 0.6, "sim");
        // The first box spans x -19..-17, y 0..6. Axle 2 m before it, facing it.
        let gap = j.clearance(-21.0, 3.0, 0.0, 0.0);
        assert!((gap - 1.5).abs() < 1e-9, "{gap}");
        assert_eq!(j.clearance(-18.0, 3.0, 0.0, 0.0), 0.0);
    }

    #[test]
    fn a_straight_drive_into_the_box_is_judged_a_collision_and_stops_are_counted() {
        let s = static_scenario();
        let mut j = Judge::new(&s, 1.0, 0.6, "sim");
        let mut t = 0.0;
        let mut x = -28.0;
        while x < -18.0 {
            j.observe(t, x, 3.0, 0.0, 0.25, 0.0);
            x += 0.025;
            t += 0.1;
        }
        j.observe(t, x, 3.0, 0.0, 0.0, 0.0);
        let r = j.report(1.0);
        assert!(r.collided);
        assert!(r.first_collision_s.is_some_and(|c| c < t));
        assert_eq!(r.min_clearance_m, 0.0);
        assert_eq!(r.stops, 1);
        assert_eq!(r.waiting_s, 0.0, "the stop was the last sample");
        assert_eq!(r.time_ratio, None);
        assert!(!r.reached_goal);
        assert!((r.path_length_m - 10.0).abs() < 0.05);
        assert!(r.trajectory.len() > 300);
        let text = serde_json::to_string(&r).expect("json");
        assert!(text.contains(r#""format":1"#) && text.contains(r#""scenario":"thesis-static""#));
    }

    #[test]
    fn reaching_the_goal_is_recorded_once() {
        let s = static_scenario();
        let mut j = Judge::new(&s, 1.0, 0.6, "sim");
        j.observe(10.0, 21.1, -4.0, 0.0, 0.1, 0.0);
        j.observe(11.0, 21.0, -4.0, 0.0, 0.0, 0.0);
        let r = j.report(0.5);
        assert!(r.reached_goal && j.finished());
        assert_eq!(r.time_to_goal_s, Some(10.0));
        assert_eq!(r.stops, 0, "coming to rest at the goal is not a stop");
    }

    #[test]
    fn time_at_rest_between_moving_and_the_goal_is_waiting_and_the_time_ratio_is_against_cruise() {
        let s = static_scenario();
        let mut j = Judge::new(&s, 1.0, 0.6, "sim");
        // At rest before first moving (starting up): not waiting.
        j.observe(0.0, -28.0, 3.0, 0.0, 0.0, 0.0);
        j.observe(2.0, -28.0, 3.0, 0.0, 0.0, 0.0);
        j.observe(3.0, -27.9, 3.0, 0.0, 0.1, 0.0);
        // At rest from 4 s until seen moving again at 10 s: 6 s of waiting.
        j.observe(4.0, -27.8, 3.0, 0.0, 0.0, 0.0);
        j.observe(7.0, -27.8, 3.0, 0.0, 0.0, 0.0);
        j.observe(10.0, -27.7, 3.0, 0.0, 0.2, 0.0);
        j.observe(20.0, 21.0, -4.0, 0.0, 0.1, 0.0);
        // At rest at the goal: not waiting.
        j.observe(30.0, 21.0, -4.0, 0.0, 0.0, 0.0);
        let r = j.report(0.1);
        assert!((r.waiting_s - 6.0).abs() < 1e-9, "{}", r.waiting_s);
        let straight_s = r.straight_line_m / s.cruise_speed;
        let ratio = r.time_ratio.expect("reached");
        assert!((ratio - 20.0 / straight_s).abs() < 1e-9, "{ratio}");
        assert!(r.summary().contains("waited 6.0 s"), "{}", r.summary());
        // Taken up again after a restart.
        let mut again = Judge::new(&s, 1.0, 0.6, "launch");
        again.resume(j.state()).expect("same scenario");
        assert_eq!(again.report(0.1).waiting_s, r.waiting_s);
    }
}
