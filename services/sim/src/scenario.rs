//! Scenario files, format v1 (SCENARIOS.md): read strictly (an unknown or
//! misspelt key is an error, never a silent default), then validated, so
//! every error names the file, the key and the reason. The raw serde types
//! mirror the file; the public types are what the simulators use.
use agv_shared::params::locate_toml_error;
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// A scenario that cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{file}: {key}: {reason}")]
pub struct ScenarioError {
    /// The file.
    pub file: PathBuf,
    /// The key, dotted, with array indices (`obstacles[1].radius`).
    pub key: String,
    /// What is wrong.
    pub reason: String,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawScenario {
    format: Option<i64>,
    name: Option<String>,
    #[serde(default)]
    description: String,
    #[serde(default)]
    seed: u64,
    #[serde(default = "default_time_limit")]
    time_limit_s: f64,
    agv: Option<RawAgv>,
    #[serde(default)]
    sensors: RawSensors,
    #[serde(default)]
    world: RawWorld,
    #[serde(default)]
    reflectors: Vec<RawReflector>,
    #[serde(default)]
    obstacles: Vec<RawObstacle>,
}

fn default_time_limit() -> f64 {
    600.0
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawAgv {
    start: Option<[f64; 2]>,
    start_heading_deg: Option<f64>,
    goal: Option<[f64; 2]>,
    #[serde(default = "default_cruise")]
    cruise_speed: f64,
    #[serde(default = "default_max_speed")]
    max_speed: f64,
    #[serde(default = "default_tolerance")]
    goal_tolerance: f64,
}

fn default_cruise() -> f64 {
    0.25
}
fn default_max_speed() -> f64 {
    0.5
}
fn default_tolerance() -> f64 {
    0.25
}

/// Sensor noise and range (defaults: the thesis values).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RawSensors {
    /// 1-sigma LMS-151 range noise, m.
    pub lms_range_noise_m: f64,
    /// Planning range of the LMS-151, m.
    pub lms_max_range_m: f64,
    /// 1-sigma NAV-200 position noise, m.
    pub nav_position_noise_m: f64,
    /// 1-sigma NAV-200 heading noise, deg.
    pub nav_heading_noise_deg: f64,
    /// Relative 1-sigma on wheel-speed feedback.
    pub encoder_noise: f64,
}

impl Default for RawSensors {
    fn default() -> Self {
        Self {
            lms_range_noise_m: 0.01,
            lms_max_range_m: 20.0,
            nav_position_noise_m: 0.01,
            nav_heading_noise_deg: 0.1,
            encoder_noise: 0.0,
        }
    }
}

/// The sensors block.
pub type Sensors = RawSensors;

#[derive(Debug, Deserialize)]
#[serde(default, deny_unknown_fields)]
struct RawWorld {
    bounds: [f64; 4],
    walls: bool,
}

impl Default for RawWorld {
    fn default() -> Self {
        Self {
            bounds: [-40.0, -25.0, 40.0, 25.0],
            walls: false,
        }
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawReflector {
    at: [f64; 2],
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawObstacle {
    shape: String,
    center: [f64; 2],
    size: Option<[f64; 2]>,
    #[serde(default)]
    heading_deg: f64,
    radius: Option<f64>,
    velocity: Option<[f64; 2]>,
    #[serde(default)]
    start_s: f64,
    #[serde(default = "forever")]
    stop_s: f64,
    path: Option<Vec<[f64; 2]>>,
    speed: Option<f64>,
    #[serde(default, rename = "loop")]
    looped: bool,
}

fn forever() -> f64 {
    1e9
}

/// An obstacle's shape.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shape {
    /// A rectangle.
    Box {
        /// Extent along its own x and y, m.
        size: [f64; 2],
        /// Orientation, rad.
        heading_rad: f64,
    },
    /// A circle.
    Disc {
        /// Radius, m.
        radius: f64,
    },
}

/// How an obstacle moves.
#[derive(Debug, Clone, PartialEq)]
pub enum Motion {
    /// It does not.
    Static,
    /// Constant velocity between `start_s` and `stop_s`.
    Velocity {
        /// m/s.
        velocity: [f64; 2],
        /// Still at the centre until then, s.
        start_s: f64,
        /// Stays where it is after this, s.
        stop_s: f64,
    },
    /// Waypoints from the centre, at `speed`.
    Path {
        /// The waypoints after the centre, m.
        points: Vec<[f64; 2]>,
        /// m/s.
        speed: f64,
        /// Back and forth when true.
        looped: bool,
        /// Starts walking then, s.
        start_s: f64,
        /// Stops walking then, s.
        stop_s: f64,
    },
}

/// An obstacle.
#[derive(Debug, Clone, PartialEq)]
pub struct Obstacle {
    /// Position at t = start, m.
    pub center: [f64; 2],
    /// Its shape.
    pub shape: Shape,
    /// Its motion.
    pub motion: Motion,
}

impl Obstacle {
    /// Whether it ever moves.
    pub fn is_moving(&self) -> bool {
        self.motion != Motion::Static
    }

    /// Position and velocity at time `t` (s).
    pub fn state_at(&self, t: f64) -> ([f64; 2], [f64; 2]) {
        match &self.motion {
            Motion::Static => (self.center, [0.0, 0.0]),
            Motion::Velocity {
                velocity,
                start_s,
                stop_s,
            } => {
                let moving = (t - start_s).clamp(0.0, stop_s - start_s);
                let v = if t > *start_s && t < *stop_s {
                    *velocity
                } else {
                    [0.0, 0.0]
                };
                (
                    [
                        self.center[0] + velocity[0] * moving,
                        self.center[1] + velocity[1] * moving,
                    ],
                    v,
                )
            }
            Motion::Path {
                points,
                speed,
                looped,
                start_s,
                stop_s,
            } => {
                let mut route = vec![self.center];
                route.extend(points.iter().copied());
                let walked = speed * (t - start_s).clamp(0.0, stop_s - start_s);
                let moving = t > *start_s && t < *stop_s;
                walk(&route, walked, *looped, *speed, moving)
            }
        }
    }
}

/// Position and velocity after `distance` along `route`.
fn walk(
    route: &[[f64; 2]],
    distance: f64,
    looped: bool,
    speed: f64,
    moving: bool,
) -> ([f64; 2], [f64; 2]) {
    let legs: Vec<(usize, f64)> = route
        .windows(2)
        .enumerate()
        .map(|(i, w)| (i, (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1])))
        .collect();
    let total: f64 = legs.iter().map(|l| l.1).sum();
    if total <= 0.0 {
        return (route[0], [0.0, 0.0]);
    }
    let (mut d, mut reverse) = (distance, false);
    if looped {
        let period = 2.0 * total;
        d = distance.rem_euclid(period);
        if d > total {
            d = period - d;
            reverse = true;
        }
    } else if d >= total {
        return (route[route.len() - 1], [0.0, 0.0]);
    }
    for (i, len) in legs {
        if d <= len || i == route.len() - 2 {
            let (a, b) = (route[i], route[i + 1]);
            let f = if len > 0.0 { (d / len).min(1.0) } else { 0.0 };
            let dir = if len > 0.0 {
                [(b[0] - a[0]) / len, (b[1] - a[1]) / len]
            } else {
                [0.0, 0.0]
            };
            let sign = if reverse { -1.0 } else { 1.0 };
            let v = if moving {
                [dir[0] * speed * sign, dir[1] * speed * sign]
            } else {
                [0.0, 0.0]
            };
            return ([a[0] + (b[0] - a[0]) * f, a[1] + (b[1] - a[1]) * f], v);
        }
        d -= len;
    }
    (route[route.len() - 1], [0.0, 0.0])
}

/// A parsed, validated scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// The scenario's name.
    pub name: String,
    /// Free text.
    pub description: String,
    /// Seeds every noise source.
    pub seed: u64,
    /// The run fails past this, s.
    pub time_limit_s: f64,
    /// Start position, m.
    pub start: [f64; 2],
    /// Start heading, rad (default: facing the goal).
    pub start_heading_rad: f64,
    /// Goal, m.
    pub goal: [f64; 2],
    /// Cruise speed, m/s.
    pub cruise_speed: f64,
    /// Top speed, m/s.
    pub max_speed: f64,
    /// Goal reached within this, m.
    pub goal_tolerance: f64,
    /// Sensors.
    pub sensors: Sensors,
    /// World bounds: xmin, ymin, xmax, ymax.
    pub bounds: [f64; 4],
    /// Whether the bounds are walls.
    pub walls: bool,
    /// NAV-200 reflectors, m.
    pub reflectors: Vec<[f64; 2]>,
    /// Obstacles.
    pub obstacles: Vec<Obstacle>,
}

impl Scenario {
    /// Reads and validates `path`.
    pub fn load(path: &Path) -> Result<Self, ScenarioError> {
        let text = std::fs::read_to_string(path).map_err(|e| ScenarioError {
            file: path.to_owned(),
            key: "<file>".into(),
            reason: e.to_string(),
        })?;
        Self::from_toml(&text, path)
    }

    /// Parses and validates `text`; `file` is for errors only.
    pub fn from_toml(text: &str, file: &Path) -> Result<Self, ScenarioError> {
        let fail = |key: &str, reason: String| ScenarioError {
            file: file.to_owned(),
            key: key.to_owned(),
            reason,
        };
        let raw: RawScenario = toml::from_str(text).map_err(|e| {
            let (key, reason) = locate_toml_error(text, &e);
            fail(&key, reason)
        })?;
        match raw.format {
            Some(1) => {}
            Some(v) => {
                return Err(fail(
                    "format",
                    format!("format {v} is not supported; this reads format 1"),
                ));
            }
            None => return Err(fail("format", "required (format = 1)".into())),
        }
        let name = raw
            .name
            .filter(|n| !n.trim().is_empty())
            .ok_or_else(|| fail("name", "required".into()))?;
        positive(&fail, "time_limit_s", raw.time_limit_s)?;
        let agv = raw
            .agv
            .ok_or_else(|| fail("agv", "the [agv] table is required".into()))?;
        let start = agv
            .start
            .ok_or_else(|| fail("agv.start", "required, [x, y]".into()))?;
        let goal = agv
            .goal
            .ok_or_else(|| fail("agv.goal", "required, [x, y]".into()))?;
        finite2(&fail, "agv.start", start)?;
        finite2(&fail, "agv.goal", goal)?;
        positive(&fail, "agv.cruise_speed", agv.cruise_speed)?;
        positive(&fail, "agv.max_speed", agv.max_speed)?;
        positive(&fail, "agv.goal_tolerance", agv.goal_tolerance)?;
        if agv.cruise_speed > agv.max_speed {
            return Err(fail(
                "agv.cruise_speed",
                format!(
                    "{} m/s is above max_speed {} m/s",
                    agv.cruise_speed, agv.max_speed
                ),
            ));
        }
        let start_heading_rad = match agv.start_heading_deg {
            Some(h) if h.is_finite() => h.to_radians(),
            Some(h) => {
                return Err(fail(
                    "agv.start_heading_deg",
                    format!("must be finite, got {h}"),
                ));
            }
            None => (goal[1] - start[1]).atan2(goal[0] - start[0]),
        };
        let s = raw.sensors;
        for (key, v) in [
            ("sensors.lms_range_noise_m", s.lms_range_noise_m),
            ("sensors.nav_position_noise_m", s.nav_position_noise_m),
            ("sensors.nav_heading_noise_deg", s.nav_heading_noise_deg),
            ("sensors.encoder_noise", s.encoder_noise),
        ] {
            if !v.is_finite() || v < 0.0 {
                return Err(fail(key, format!("must be zero or positive, got {v}")));
            }
        }
        positive(&fail, "sensors.lms_max_range_m", s.lms_max_range_m)?;
        let b = raw.world.bounds;
        if !b.iter().all(|v| v.is_finite()) || b[0] >= b[2] || b[1] >= b[3] {
            return Err(fail(
                "world.bounds",
                format!("{b:?} is not [xmin, ymin, xmax, ymax] with min < max"),
            ));
        }
        let mut reflectors = Vec::with_capacity(raw.reflectors.len());
        for (i, r) in raw.reflectors.iter().enumerate() {
            finite2(&fail, &format!("reflectors[{i}].at"), r.at)?;
            reflectors.push(r.at);
        }
        if reflectors.is_empty() {
            reflectors = default_reflectors(b);
        }
        let mut obstacles = Vec::with_capacity(raw.obstacles.len());
        for (i, o) in raw.obstacles.into_iter().enumerate() {
            obstacles.push(obstacle(&fail, i, o)?);
        }
        Ok(Self {
            name,
            description: raw.description,
            seed: raw.seed,
            time_limit_s: raw.time_limit_s,
            start,
            start_heading_rad,
            goal,
            cruise_speed: agv.cruise_speed,
            max_speed: agv.max_speed,
            goal_tolerance: agv.goal_tolerance,
            sensors: s,
            bounds: b,
            walls: raw.world.walls,
            reflectors,
            obstacles,
        })
    }
}

/// Reflectors every 12 m along the bounds, 2 m inside them, when a scenario
/// names none.
pub fn default_reflectors(b: [f64; 4]) -> Vec<[f64; 2]> {
    let (x0, y0, x1, y1) = (b[0] + 2.0, b[1] + 2.0, b[2] - 2.0, b[3] - 2.0);
    let mut out = Vec::new();
    let mut x = x0;
    while x <= x1 {
        out.push([x, y0]);
        out.push([x, y1]);
        x += 12.0;
    }
    out
}

type Fail<'a> = dyn Fn(&str, String) -> ScenarioError + 'a;

fn positive(fail: &Fail<'_>, key: &str, v: f64) -> Result<(), ScenarioError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(fail(key, format!("must be a positive number, got {v}")))
    }
}

fn finite2(fail: &Fail<'_>, key: &str, v: [f64; 2]) -> Result<(), ScenarioError> {
    if v.iter().all(|c| c.is_finite()) {
        Ok(())
    } else {
        Err(fail(key, format!("{v:?} has a non-finite coordinate")))
    }
}

fn obstacle(fail: &Fail<'_>, i: usize, o: RawObstacle) -> Result<Obstacle, ScenarioError> {
    let key = |k: &str| format!("obstacles[{i}].{k}");
    finite2(fail, &key("center"), o.center)?;
    let shape = match o.shape.as_str() {
        "box" => {
            if o.radius.is_some() {
                return Err(fail(
                    &key("radius"),
                    "a box has a size, not a radius".into(),
                ));
            }
            let size = o
                .size
                .ok_or_else(|| fail(&key("size"), "a box needs size = [x, y]".into()))?;
            if !size.iter().all(|s| s.is_finite() && *s > 0.0) {
                return Err(fail(&key("size"), format!("{size:?} must be positive")));
            }
            if !o.heading_deg.is_finite() {
                return Err(fail(&key("heading_deg"), "must be finite".into()));
            }
            Shape::Box {
                size,
                heading_rad: o.heading_deg.to_radians(),
            }
        }
        "disc" => {
            if o.size.is_some() {
                return Err(fail(&key("size"), "a disc has a radius, not a size".into()));
            }
            let radius = o
                .radius
                .ok_or_else(|| fail(&key("radius"), "a disc needs a radius".into()))?;
            positive(fail, &key("radius"), radius)?;
            Shape::Disc { radius }
        }
        other => {
            return Err(fail(
                &key("shape"),
                format!("{other:?} is not \"box\" or \"disc\""),
            ));
        }
    };
    if !(o.start_s.is_finite() && o.stop_s.is_finite() && o.start_s >= 0.0 && o.start_s <= o.stop_s)
    {
        return Err(fail(
            &key("stop_s"),
            format!(
                "start_s {} and stop_s {} must satisfy 0 <= start <= stop",
                o.start_s, o.stop_s
            ),
        ));
    }
    let motion = match (o.velocity, o.path) {
        (Some(_), Some(_)) => {
            return Err(fail(&key("path"), "give velocity or path, not both".into()));
        }
        (Some(v), None) => {
            finite2(fail, &key("velocity"), v)?;
            Motion::Velocity {
                velocity: v,
                start_s: o.start_s,
                stop_s: o.stop_s,
            }
        }
        (None, Some(points)) => {
            if points.is_empty() {
                return Err(fail(&key("path"), "needs at least one waypoint".into()));
            }
            for (j, p) in points.iter().enumerate() {
                finite2(fail, &format!("obstacles[{i}].path[{j}]"), *p)?;
            }
            let speed = o
                .speed
                .ok_or_else(|| fail(&key("speed"), "a path needs a speed".into()))?;
            positive(fail, &key("speed"), speed)?;
            Motion::Path {
                points,
                speed,
                looped: o.looped,
                start_s: o.start_s,
                stop_s: o.stop_s,
            }
        }
        (None, None) => {
            if o.speed.is_some() {
                return Err(fail(&key("speed"), "speed only goes with a path".into()));
            }
            Motion::Static
        }
    };
    Ok(Obstacle {
        center: o.center,
        shape,
        motion,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scenarios_dir() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/scenarios")
    }

    fn parse(text: &str) -> Result<Scenario, ScenarioError> {
        Scenario::from_toml(text, Path::new("t.toml"))
    }

    const MINIMAL: &str =
        "format = 1\nname = \"m\"\n[agv]\nstart = [0.0, 0.0]\ngoal = [10.0, 0.0]\n";

    #[test]
    fn every_thesis_scenario_parses_unchanged() {
        for name in ["thesis-static", "thesis-transversal", "thesis-longitudinal"] {
            let s = Scenario::load(&scenarios_dir().join(format!("{name}.toml"))).expect(name);
            assert_eq!(s.name, name);
            assert_eq!(s.reflectors.len(), 12);
        }
        let t = Scenario::load(&scenarios_dir().join("thesis-transversal.toml")).expect("load");
        let person = t
            .obstacles
            .iter()
            .find(|o| o.is_moving())
            .expect("a person");
        assert_eq!(person.shape, Shape::Disc { radius: 0.3 });
        // Still until 78 s, then 0.3 m/s along +y.
        assert_eq!(person.state_at(50.0), ([0.0, -6.0], [0.0, 0.0]));
        let (p, v) = person.state_at(88.0);
        assert!((p[1] - -3.0).abs() < 1e-9 && v == [0.0, 0.3], "{p:?} {v:?}");
    }

    /// The shared reference scenarios, where a checkout has them beside it
    /// (CI does; a user's clone need not): every file parses unchanged.
    #[test]
    fn every_shared_scenario_parses_when_present() {
        let shared = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/scenarios");
        let Ok(entries) = std::fs::read_dir(&shared) else {
            eprintln!(
                "no {} here; the repo's copies are checked above",
                shared.display()
            );
            return;
        };
        for entry in entries.flatten() {
            let path = entry.path();
            if path.extension().is_some_and(|e| e == "toml") {
                Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"));
            }
        }
    }

    #[test]
    fn typos_and_bad_values_name_the_key() {
        let e = parse(&format!("{MINIMAL}cruise_sped = 0.3\n")).expect_err("typo");
        assert_eq!(e.key, "agv.cruise_sped");
        assert!(
            e.to_string()
                .starts_with("t.toml: agv.cruise_sped: unknown field"),
            "{e}"
        );
        let e = parse(&format!("{MINIMAL}[[obstacles]]\nshape = \"disc\"\ncenter = [1.0, 1.0]\nradius = 0.3\n[[obstacles]]\nshape = \"disc\"\ncenter = [1.0, 1.0]\nradus = 0.3\n")).expect_err("typo");
        assert_eq!(e.key, "obstacles[1].radus");
        let e = parse(&format!(
            "{MINIMAL}[[obstacles]]\nshape = \"cone\"\ncenter = [1.0, 1.0]\n"
        ))
        .expect_err("shape");
        assert_eq!(e.key, "obstacles[0].shape");
        let e = parse(&format!(
            "{MINIMAL}[[obstacles]]\nshape = \"box\"\ncenter = [1.0, 1.0]\n"
        ))
        .expect_err("size");
        assert_eq!(e.key, "obstacles[0].size");
        let e = parse("format = 2\nname = \"m\"\n").expect_err("format");
        assert_eq!(e.key, "format");
        let e = parse(&MINIMAL.replace("goal = [10.0, 0.0]\n", "")).expect_err("goal");
        assert_eq!(e.key, "agv.goal");
        let e = parse(&format!("{MINIMAL}max_speed = 0.1\n")).expect_err("cruise above max");
        assert_eq!(e.key, "agv.cruise_speed");
    }

    #[test]
    fn defaults_and_paths() {
        let s = parse(MINIMAL).expect("minimal");
        assert_eq!(s.time_limit_s, 600.0);
        assert_eq!(s.start_heading_rad, 0.0);
        assert!(!s.reflectors.is_empty(), "a default ring");
        let s = parse(&format!("{MINIMAL}[[obstacles]]\nshape = \"disc\"\ncenter = [0.0, -6.0]\nradius = 0.3\npath = [[0.0, 6.0]]\nspeed = 1.0\nloop = true\n")).expect("path");
        let o = &s.obstacles[0];
        assert_eq!(o.state_at(6.0).0, [0.0, 0.0]);
        assert_eq!(o.state_at(12.0).0, [0.0, 6.0]);
        let (p, v) = o.state_at(18.0);
        assert_eq!(p, [0.0, 0.0]);
        assert_eq!(v, [0.0, -1.0]);
    }
}
