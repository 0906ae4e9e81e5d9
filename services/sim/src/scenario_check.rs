//! The checks of a scenario that look at its geometry, once every value is
//! in range: the reflector layout must let a NAV-200 triangulate, start and
//! goal must be free and inside the hall (errors); and what is legal but
//! will likely fail a run ([`Scenario::warnings`]).
//!
//! Obstacles are the judge's and the ray caster's shapes (a disc about its
//! centre; a box of `size` centred on its centre, turned by `heading_rad`);
//! the vehicle is the judge's footprint with the default vehicle's size.
use crate::judge::Judge;
use crate::raycast::Geometry;
use crate::scenario::{Fail, Obstacle, Scenario, ScenarioError, Shape, num, pt, quad};
use agv_shared::params::VehicleParams;

/// Closest reflector the NAV-200 uses, m (`agv_nav200::locate::MIN_RANGE_M`;
/// agv-sim does not depend on agv-nav200, so mirrored here).
pub const NAV_MIN_RANGE_M: f64 = 1.2;
/// Farthest reflector the NAV-200 uses, m: its nominal range
/// (`agv_nav200::locate::MAX_RANGE_M`).
pub const NAV_MAX_RANGE_M: f64 = 28.5;
/// Reflectors the NAV-200 needs in view for a fix.
pub const NAV_MIN_REFLECTORS: usize = 3;

/// Two reflectors nearer than this are the same place, m: a reflector is
/// ~8 cm wide, and at 28.5 m the NAV-200's 0.1 deg resolves ~5 cm.
const SAME_PLACE_M: f64 = 0.05;
/// Collinear reflectors: the smallest singular value of the centred 2 x N
/// point set below this fraction of the largest, i.e. the reflectors'
/// RMS distance from their best-fit line is under 1/1000 of their RMS
/// spread along it (30 m of reflectors within ~3 cm of one line). The
/// resection from bearings is degenerate on that line and ill-conditioned
/// near it; scale-free, so it means the same in a 10 m and a 100 m hall.
const COLLINEAR_RATIO: f64 = 1e-3;
/// Spacing of the sample points along the straight route, m.
const ROUTE_SAMPLE_M: f64 = 0.5;
/// A line of sight blocked nearer than this before the reflector is
/// blocked, m (a reflector on a rack's face is not hidden by the rack).
const SIGHT_SLACK_M: f64 = 0.05;

/// The vehicle the checks assume: the default one (the scenario has no
/// footprint of its own).
fn vehicle() -> VehicleParams {
    VehicleParams::default()
}

/// Explicit reflectors: at least three, no two in one place, not all on one
/// line.
pub(crate) fn reflector_layout(
    fail: &Fail<'_>,
    reflectors: &[[f64; 2]],
) -> Result<(), ScenarioError> {
    if reflectors.len() < NAV_MIN_REFLECTORS {
        return Err(fail(
            "reflectors",
            format!(
                "{} reflector{}; the NAV-200 needs at least {NAV_MIN_REFLECTORS}",
                reflectors.len(),
                if reflectors.len() == 1 { "" } else { "s" }
            ),
        ));
    }
    for (j, b) in reflectors.iter().enumerate() {
        if let Some(i) = reflectors[..j]
            .iter()
            .position(|a| (a[0] - b[0]).hypot(a[1] - b[1]) < SAME_PLACE_M)
        {
            return Err(fail(
                &format!("reflectors[{j}].at"),
                format!(
                    "{} is in the same place as reflectors[{i}] {} (closer than {SAME_PLACE_M} m)",
                    pt(*b),
                    pt(reflectors[i])
                ),
            ));
        }
    }
    if collinear(reflectors) {
        return Err(fail(
            "reflectors",
            format!(
                "all {} are (nearly) collinear; the NAV-200 cannot triangulate from reflectors on one line: put at least one off it",
                reflectors.len()
            ),
        ));
    }
    Ok(())
}

/// The default ring must pass what explicit reflectors must (a small hall
/// gets one column of two).
pub(crate) fn default_ring(
    fail: &Fail<'_>,
    ring: &[[f64; 2]],
    bounds: [f64; 4],
) -> Result<(), ScenarioError> {
    reflector_layout(fail, ring).map_err(|e| {
        fail(
            "reflectors",
            format!(
                "absent, and the default ring for world.bounds {} will not do: {}; give [[reflectors]]",
                quad(bounds),
                e.reason
            ),
        )
    })
}

/// Whether the points lie on one line, by [`COLLINEAR_RATIO`]: the
/// singular values of the centred points are the square roots of the
/// eigenvalues of their 2 x 2 scatter matrix.
fn collinear(points: &[[f64; 2]]) -> bool {
    let n = points.len() as f64;
    let mx = points.iter().map(|p| p[0]).sum::<f64>() / n;
    let my = points.iter().map(|p| p[1]).sum::<f64>() / n;
    let (mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0);
    for p in points {
        let (dx, dy) = (p[0] - mx, p[1] - my);
        sxx += dx * dx;
        sxy += dx * dy;
        syy += dy * dy;
    }
    let mean = (sxx + syy) / 2.0;
    let spread = (((sxx - syy) / 2.0).powi(2) + sxy * sxy).sqrt();
    let (large, small) = (mean + spread, (mean - spread).max(0.0));
    large <= 0.0 || small.sqrt() < COLLINEAR_RATIO * large.sqrt()
}

/// Signed distance from `p` to an obstacle's outline, m: negative inside.
fn distance_to(p: [f64; 2], center: [f64; 2], shape: Shape) -> f64 {
    let rel = [p[0] - center[0], p[1] - center[1]];
    match shape {
        Shape::Disc { radius } => rel[0].hypot(rel[1]) - radius,
        Shape::Box { size, heading_rad } => {
            // Into the box's own frame, as the ray caster does.
            let (s, c) = heading_rad.sin_cos();
            let local = [c * rel[0] + s * rel[1], -s * rel[0] + c * rel[1]];
            let q = [
                local[0].abs() - size[0] / 2.0,
                local[1].abs() - size[1] / 2.0,
            ];
            if q[0] <= 0.0 && q[1] <= 0.0 {
                q[0].max(q[1])
            } else {
                q[0].max(0.0).hypot(q[1].max(0.0))
            }
        }
    }
}

/// Distance from `p` (inside the bounds) to the nearest wall, m.
fn wall_distance(p: [f64; 2], b: [f64; 4]) -> f64 {
    (p[0] - b[0])
        .min(b[2] - p[0])
        .min(p[1] - b[1])
        .min(b[3] - p[1])
}

/// "box 2 x 6 m at [-18, 3], heading 30 deg", "disc r 0.3 m at [0, -6],
/// moving; there at t = 0".
fn describe(o: &Obstacle) -> String {
    let at = pt(o.state_at(0.0).0);
    let shape = match o.shape {
        Shape::Disc { radius } => format!("disc r {} m at {at}", num(radius)),
        Shape::Box { size, heading_rad } => {
            let mut s = format!("box {} x {} m at {at}", num(size[0]), num(size[1]));
            if heading_rad != 0.0 {
                let deg = (heading_rad.to_degrees() * 1e6).round() / 1e6;
                s.push_str(&format!(", heading {} deg", num(deg)));
            }
            s
        }
    };
    if o.is_moving() {
        format!("{shape}, moving; there at t = 0")
    } else {
        shape
    }
}

/// Start and goal inside the bounds and free of the obstacles. The start:
/// not inside any obstacle where it is at t = 0, not nearer than half the
/// footprint's length to a static one or a wall (the vehicle would start in
/// contact, or touch it turning on the spot), and the footprint at the
/// start heading touching nothing (the judge's own test at t = 0). The
/// goal: not inside a static obstacle, and not so near one or a wall that
/// the axle, kept half the footprint's width from everything, cannot come
/// within the goal tolerance of it.
pub(crate) fn placement(fail: &Fail<'_>, s: &Scenario) -> Result<(), ScenarioError> {
    let b = s.bounds;
    for (key, p) in [("agv.start", s.start), ("agv.goal", s.goal)] {
        if !(b[0] < p[0] && p[0] < b[2] && b[1] < p[1] && p[1] < b[3]) {
            return Err(fail(
                key,
                format!(
                    "{} is outside world.bounds {}{}",
                    pt(p),
                    quad(b),
                    if s.walls { " (walls)" } else { "" }
                ),
            ));
        }
    }
    let v = vehicle();
    let (length, width) = (v.footprint_length_m, v.footprint_width_m);
    let contact = length / 2.0;
    let footprint = format!("{} x {} m footprint", num(length), num(width));
    let start = pt(s.start);
    let mut probe = Scenario {
        obstacles: Vec::new(),
        walls: false,
        ..s.clone()
    };
    for (i, o) in s.obstacles.iter().enumerate() {
        let d = distance_to(s.start, o.state_at(0.0).0, o.shape);
        if d <= 0.0 {
            return Err(fail(
                "agv.start",
                format!("{start} is inside obstacles[{i}] ({})", describe(o)),
            ));
        }
        if !o.is_moving() && d < contact {
            return Err(fail(
                "agv.start",
                format!(
                    "{start} is {d:.2} m from obstacles[{i}] ({}), closer than {} m (half the {footprint}'s length): the vehicle would start in contact",
                    describe(o),
                    num(contact)
                ),
            ));
        }
        probe.obstacles = vec![o.clone()];
        if start_gap(&probe, length, width) <= 0.0 {
            return Err(fail(
                "agv.start",
                format!(
                    "{start}: the {footprint} at heading {} deg touches obstacles[{i}] ({}) at t = 0",
                    num((s.start_heading_rad.to_degrees() * 1e6).round() / 1e6),
                    describe(o)
                ),
            ));
        }
    }
    if s.walls {
        let d = wall_distance(s.start, b);
        if d < contact {
            return Err(fail(
                "agv.start",
                format!(
                    "{start} is {d:.2} m from the walls of world.bounds {}, closer than {} m (half the {footprint}'s length): the vehicle would start in contact",
                    quad(b),
                    num(contact)
                ),
            ));
        }
        probe.obstacles = Vec::new();
        probe.walls = true;
        if start_gap(&probe, length, width) <= 0.0 {
            return Err(fail(
                "agv.start",
                format!(
                    "{start}: the {footprint} touches the walls of world.bounds {}",
                    quad(b)
                ),
            ));
        }
    }
    let goal = pt(s.goal);
    let half_width = width / 2.0;
    let reach = half_width - s.goal_tolerance;
    let unreachable = |d: f64, what: String| {
        fail(
            "agv.goal",
            format!(
                "{goal} is {d:.2} m from {what}: the axle must come within goal_tolerance {} m of it, and the {footprint} keeps it {} m from anything",
                num(s.goal_tolerance),
                num(half_width)
            ),
        )
    };
    for (i, o) in s.obstacles.iter().enumerate() {
        if o.is_moving() {
            continue;
        }
        let d = distance_to(s.goal, o.center, o.shape);
        if d <= 0.0 {
            return Err(fail(
                "agv.goal",
                format!("{goal} is inside obstacles[{i}] ({})", describe(o)),
            ));
        }
        if d < reach {
            return Err(unreachable(d, format!("obstacles[{i}] ({})", describe(o))));
        }
    }
    if s.walls {
        let d = wall_distance(s.goal, b);
        if d < reach {
            return Err(unreachable(
                d,
                format!("the walls of world.bounds {}", quad(b)),
            ));
        }
    }
    Ok(())
}

impl Scenario {
    /// What is legal but will likely make a run fail, one `key: reason`
    /// each; empty when nothing stands out:
    ///
    /// - no NAV-200 fix anywhere on the straight route start -> goal: at
    ///   every point 0.5 m apart along it, outside static obstacles, fewer than
    ///   3 reflectors at 1.2-28.5 m with a line of sight past the static
    ///   obstacles (the ray caster's; walls and moving obstacles are not
    ///   counted as blocking). The simulated NAV-200 itself looks at range
    ///   only, so this is the real device's view;
    /// - the straight route, less the goal tolerance, takes longer at
    ///   cruise speed than the time limit, before any detour.
    pub fn warnings(&self) -> Vec<String> {
        let mut out = Vec::new();
        out.extend(self.nav_coverage_warning());
        out.extend(self.time_warning());
        out
    }

    /// Reflectors the NAV-200 would see from `p`.
    fn visible_reflectors(&self, sight: &Geometry, p: [f64; 2]) -> usize {
        self.reflectors
            .iter()
            .filter(|r| {
                let d = (r[0] - p[0]).hypot(r[1] - p[1]);
                (NAV_MIN_RANGE_M..=NAV_MAX_RANGE_M).contains(&d)
                    && sight
                        .cast(p, (r[1] - p[1]).atan2(r[0] - p[0]))
                        .is_none_or(|hit| hit >= d - SIGHT_SLACK_M)
            })
            .count()
    }

    fn nav_coverage_warning(&self) -> Option<String> {
        let statics: Vec<&Obstacle> = self.obstacles.iter().filter(|o| !o.is_moving()).collect();
        let sight = Geometry {
            shapes: statics.iter().map(|o| (o.center, o.shape)).collect(),
            walls: None,
        };
        let (a, b) = (self.start, self.goal);
        let length = (b[0] - a[0]).hypot(b[1] - a[1]);
        let n = ((length / ROUTE_SAMPLE_M).ceil() as usize).max(1);
        let (mut free, mut blind) = (0usize, 0usize);
        for k in 0..=n {
            let f = k as f64 / n as f64;
            let p = [a[0] + (b[0] - a[0]) * f, a[1] + (b[1] - a[1]) * f];
            // The vehicle goes round an obstacle, not through it.
            if statics
                .iter()
                .any(|o| distance_to(p, o.center, o.shape) <= 0.0)
            {
                continue;
            }
            free += 1;
            if self.visible_reflectors(&sight, p) < NAV_MIN_REFLECTORS {
                blind += 1;
            }
        }
        // A gap on the way is not hopeless: the fusion dead-reckons
        // through it (and the simulated device sees through obstacles).
        if free == 0 || blind < free {
            return None;
        }
        Some(format!(
            "reflectors: no NAV-200 fix anywhere on the straight route from agv.start {} to agv.goal {} ({length:.1} m): at every point of it fewer than {NAV_MIN_REFLECTORS} of the {} reflectors are within {NAV_MIN_RANGE_M}-{NAV_MAX_RANGE_M} m in line of sight; the vehicle would drive on dead reckoning alone",
            pt(a),
            pt(b),
            self.reflectors.len()
        ))
    }

    fn time_warning(&self) -> Option<String> {
        let length = (self.goal[0] - self.start[0]).hypot(self.goal[1] - self.start[1]);
        let to_go = (length - self.goal_tolerance).max(0.0);
        let need = to_go / self.cruise_speed;
        (need > self.time_limit_s).then(|| {
            format!(
                "time_limit_s: {} s is too short: the straight route is {length:.1} m ({to_go:.2} m to within goal_tolerance), {need:.1} s at cruise_speed {} m/s before any detour",
                num(self.time_limit_s),
                num(self.cruise_speed)
            )
        })
    }
}

/// The judge's clearance of the footprint at `probe`'s start, heading and
/// t = 0, against `probe`'s obstacles and walls.
fn start_gap(probe: &Scenario, length: f64, width: f64) -> f64 {
    Judge::new(probe, length, width, "check").clearance(
        probe.start[0],
        probe.start[1],
        probe.start_heading_rad,
        0.0,
    )
}
