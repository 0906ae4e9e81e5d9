//! Scenario files, format v1 (SCENARIOS.md): read strictly (an unknown or
//! misspelt key is an error, never a silent default), then validated, so
//! every error names the file, the key and the reason. The raw serde types
//! mirror the file; the public types are what the simulators use.
use crate::scenario_check;
use agv_shared::params::locate_toml_error;
use serde::Deserialize;
use std::path::{Path, PathBuf};
use toml::Spanned;

/// Largest coordinate anywhere (positions, bounds, reflectors), m: 10 km
/// either way from the origin is no hall an AGV drives in.
const MAX_COORD_M: f64 = 10_000.0;
/// Largest obstacle size or radius, m (10 km).
const MAX_SIZE_M: f64 = 10_000.0;
/// Longest time limit, s: a day.
const MAX_TIME_LIMIT_S: f64 = 86_400.0;
/// Fastest anything moves, vehicle or obstacle, m/s: an AGV's 0.5 m/s, a
/// walking person's 1.5, a forklift's 5 all fit; 1e300 does not.
const MAX_SPEED_MPS: f64 = 10.0;
/// Largest goal tolerance, m.
const MAX_GOAL_TOLERANCE_M: f64 = 10.0;
/// Largest heading either way, deg: four turns.
const MAX_HEADING_DEG: f64 = 1440.0;
/// Latest obstacle start_s/stop_s, s: the default stop_s, "never".
const MAX_OBSTACLE_TIME_S: f64 = 1e9;
/// Largest 1-sigma range or position noise (LMS-151, NAV-200), m: both
/// devices are good to a few cm; a metre is already a broken sensor.
const MAX_NOISE_M: f64 = 1.0;
/// Largest 1-sigma NAV-200 heading noise, deg.
const MAX_HEADING_NOISE_DEG: f64 = 10.0;
/// Largest relative 1-sigma encoder noise: 100 %.
const MAX_ENCODER_NOISE: f64 = 1.0;

/// A fixed-size array in the file (`[x, y]`, the bounds), read as a list
/// with its place in the file so that a wrong count is an error naming the
/// key and the line: serde's `[f64; 2]` silently drops a third item.
type RawList = Spanned<Vec<f64>>;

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
    /// Signed, as TOML integers are, so that a negative seed is our error
    /// naming the key.
    #[serde(default)]
    seed: i64,
    #[serde(default = "default_time_limit")]
    time_limit_s: f64,
    agv: Option<RawAgv>,
    #[serde(default)]
    sensors: RawSensors,
    #[serde(default)]
    world: RawWorld,
    /// `None` (absent: the default ring) is not `Some([])` (an error).
    reflectors: Option<Vec<RawReflector>>,
    #[serde(default)]
    obstacles: Vec<RawObstacle>,
}

fn default_time_limit() -> f64 {
    600.0
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawAgv {
    start: Option<RawList>,
    start_heading_deg: Option<f64>,
    goal: Option<RawList>,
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

#[derive(Debug, Default, Deserialize)]
#[serde(default, deny_unknown_fields)]
struct RawWorld {
    bounds: Option<RawList>,
    walls: bool,
}

/// The world's bounds when the file gives none.
const DEFAULT_BOUNDS: [f64; 4] = [-40.0, -25.0, 40.0, 25.0];

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawReflector {
    at: RawList,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawObstacle {
    shape: String,
    center: RawList,
    size: Option<RawList>,
    #[serde(default)]
    heading_deg: f64,
    radius: Option<f64>,
    velocity: Option<RawList>,
    #[serde(default)]
    start_s: f64,
    #[serde(default = "forever")]
    stop_s: f64,
    path: Option<Vec<RawList>>,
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
    /// Whether `reflectors` is the default ring ([`default_reflectors`]):
    /// the file names none.
    pub reflectors_default: bool,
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
        let seed = u64::try_from(raw.seed).map_err(|_| {
            fail(
                "seed",
                format!("must be zero or positive, got {}", raw.seed),
            )
        })?;
        positive(&fail, "time_limit_s", raw.time_limit_s)?;
        at_most(
            &fail,
            "time_limit_s",
            raw.time_limit_s,
            MAX_TIME_LIMIT_S,
            "s (a day)",
        )?;
        let agv = raw
            .agv
            .ok_or_else(|| fail("agv", "the [agv] table is required".into()))?;
        let start = agv
            .start
            .as_ref()
            .ok_or_else(|| fail("agv.start", "required, [x, y]".into()))?;
        let goal = agv
            .goal
            .as_ref()
            .ok_or_else(|| fail("agv.goal", "required, [x, y]".into()))?;
        let start = position(&fail, text, "agv.start", start)?;
        let goal = position(&fail, text, "agv.goal", goal)?;
        for (key, v) in [
            ("agv.cruise_speed", agv.cruise_speed),
            ("agv.max_speed", agv.max_speed),
        ] {
            positive(&fail, key, v)?;
            at_most(&fail, key, v, MAX_SPEED_MPS, "m/s")?;
        }
        positive(&fail, "agv.goal_tolerance", agv.goal_tolerance)?;
        at_most(
            &fail,
            "agv.goal_tolerance",
            agv.goal_tolerance,
            MAX_GOAL_TOLERANCE_M,
            "m",
        )?;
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
            Some(h) => heading(&fail, "agv.start_heading_deg", h)?,
            None => (goal[1] - start[1]).atan2(goal[0] - start[0]),
        };
        let s = raw.sensors;
        for (key, v, max, unit) in [
            (
                "sensors.lms_range_noise_m",
                s.lms_range_noise_m,
                MAX_NOISE_M,
                "m",
            ),
            (
                "sensors.nav_position_noise_m",
                s.nav_position_noise_m,
                MAX_NOISE_M,
                "m",
            ),
            (
                "sensors.nav_heading_noise_deg",
                s.nav_heading_noise_deg,
                MAX_HEADING_NOISE_DEG,
                "deg",
            ),
            (
                "sensors.encoder_noise",
                s.encoder_noise,
                MAX_ENCODER_NOISE,
                "(relative: 100 %)",
            ),
        ] {
            if !v.is_finite() || v < 0.0 {
                return Err(fail(
                    key,
                    format!("must be zero or positive, got {}", num(v)),
                ));
            }
            at_most(&fail, key, v, max, unit)?;
        }
        positive(&fail, "sensors.lms_max_range_m", s.lms_max_range_m)?;
        at_most(
            &fail,
            "sensors.lms_max_range_m",
            s.lms_max_range_m,
            crate::sensors::DEVICE_RANGE_M,
            "m (the LMS-151's own range)",
        )?;
        let b = match &raw.world.bounds {
            None => DEFAULT_BOUNDS,
            Some(list) => {
                let b = match list.get_ref().as_slice() {
                    &[x0, y0, x1, y1] => [x0, y0, x1, y1],
                    other => {
                        return Err(fail(
                            "world.bounds",
                            format!(
                                "expected [xmin, ymin, xmax, ymax], got {}{}",
                                values(other.len()),
                                line_of(text, list)
                            ),
                        ));
                    }
                };
                if let Some(v) = b.iter().find(|v| v.is_finite() && v.abs() > MAX_COORD_M) {
                    return Err(fail(
                        "world.bounds",
                        format!(
                            "{} must be within +-{MAX_COORD_M} m, got {}",
                            quad(b),
                            num(*v)
                        ),
                    ));
                }
                b
            }
        };
        if !b.iter().all(|v| v.is_finite()) || b[0] >= b[2] || b[1] >= b[3] {
            return Err(fail(
                "world.bounds",
                format!("{b:?} is not [xmin, ymin, xmax, ymax] with min < max"),
            ));
        }
        let reflectors_default = raw.reflectors.is_none();
        let reflectors = match &raw.reflectors {
            None => {
                let ring = default_reflectors(b);
                scenario_check::default_ring(&fail, &ring, b)?;
                ring
            }
            Some(given) if given.is_empty() => {
                return Err(fail(
                    "reflectors",
                    "empty; omit the key for the default ring, or give at least 3".into(),
                ));
            }
            Some(given) => {
                let mut out = Vec::with_capacity(given.len());
                for (i, r) in given.iter().enumerate() {
                    out.push(position(
                        &fail,
                        text,
                        &format!("reflectors[{i}].at"),
                        &r.at,
                    )?);
                }
                scenario_check::reflector_layout(&fail, &out)?;
                out
            }
        };
        let mut obstacles = Vec::with_capacity(raw.obstacles.len());
        for (i, o) in raw.obstacles.into_iter().enumerate() {
            obstacles.push(obstacle(&fail, text, i, o)?);
        }
        let scenario = Self {
            name,
            description: raw.description,
            seed,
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
            reflectors_default,
            obstacles,
        };
        scenario_check::placement(&fail, &scenario)?;
        Ok(scenario)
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

/// How errors are made: key and reason; the file is the caller's.
pub(crate) type Fail<'a> = dyn Fn(&str, String) -> ScenarioError + 'a;

fn positive(fail: &Fail<'_>, key: &str, v: f64) -> Result<(), ScenarioError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(fail(
            key,
            format!("must be a positive number, got {}", num(v)),
        ))
    }
}

/// `v <= max`, `unit` said after the limit.
fn at_most(fail: &Fail<'_>, key: &str, v: f64, max: f64, unit: &str) -> Result<(), ScenarioError> {
    if v <= max {
        Ok(())
    } else {
        Err(fail(
            key,
            format!("must be at most {} {unit}, got {}", num(max), num(v)),
        ))
    }
}

/// An angle in degrees, to radians: finite and at most four turns either
/// way (1e12 deg is a typo, not a heading).
fn heading(fail: &Fail<'_>, key: &str, deg: f64) -> Result<f64, ScenarioError> {
    if deg.is_finite() && deg.abs() <= MAX_HEADING_DEG {
        Ok(deg.to_radians())
    } else {
        Err(fail(
            key,
            format!(
                "must be finite and within +-{MAX_HEADING_DEG} deg, got {}",
                num(deg)
            ),
        ))
    }
}

/// A `[x, y]` of finite numbers: exactly two, not a third dropped.
fn pair(fail: &Fail<'_>, text: &str, key: &str, list: &RawList) -> Result<[f64; 2], ScenarioError> {
    let p = match list.get_ref().as_slice() {
        &[x, y] => [x, y],
        other => {
            return Err(fail(
                key,
                format!(
                    "expected [x, y], got {}{}",
                    values(other.len()),
                    line_of(text, list)
                ),
            ));
        }
    };
    finite2(fail, key, p)?;
    Ok(p)
}

/// A `pair` that is a place: within +-`MAX_COORD_M`.
fn position(
    fail: &Fail<'_>,
    text: &str,
    key: &str,
    list: &RawList,
) -> Result<[f64; 2], ScenarioError> {
    let p = pair(fail, text, key, list)?;
    if p.iter().all(|c| c.abs() <= MAX_COORD_M) {
        Ok(p)
    } else {
        Err(fail(
            key,
            format!("{} must be within +-{MAX_COORD_M} m", pt(p)),
        ))
    }
}

fn finite2(fail: &Fail<'_>, key: &str, v: [f64; 2]) -> Result<(), ScenarioError> {
    if v.iter().all(|c| c.is_finite()) {
        Ok(())
    } else {
        Err(fail(key, format!("{v:?} has a non-finite coordinate")))
    }
}

/// "1 value", "3 values".
fn values(n: usize) -> String {
    if n == 1 {
        "1 value".to_owned()
    } else {
        format!("{n} values")
    }
}

/// " (line N)" of a value in the file, as `locate_toml_error` says it.
fn line_of<T>(text: &str, v: &Spanned<T>) -> String {
    let before = text.get(..v.span().start).unwrap_or(text);
    format!(" (line {})", before.matches('\n').count() + 1)
}

/// A number for a message: as written when it is ordinary, in exponent
/// form when huge or tiny (1e300, not 301 digits).
pub(crate) fn num(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 || (1e-4..1e9).contains(&a) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// `[x, y]` for a message.
pub(crate) fn pt(p: [f64; 2]) -> String {
    format!("[{}, {}]", num(p[0]), num(p[1]))
}

/// `[xmin, ymin, xmax, ymax]` for a message.
pub(crate) fn quad(b: [f64; 4]) -> String {
    format!(
        "[{}, {}, {}, {}]",
        num(b[0]),
        num(b[1]),
        num(b[2]),
        num(b[3])
    )
}

fn obstacle(
    fail: &Fail<'_>,
    text: &str,
    i: usize,
    o: RawObstacle,
) -> Result<Obstacle, ScenarioError> {
    let key = |k: &str| format!("obstacles[{i}].{k}");
    let center = position(fail, text, &key("center"), &o.center)?;
    let heading_rad = heading(fail, &key("heading_deg"), o.heading_deg)?;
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
                .as_ref()
                .ok_or_else(|| fail(&key("size"), "a box needs size = [x, y]".into()))?;
            let size = pair(fail, text, &key("size"), size)?;
            if !size.iter().all(|s| s.is_finite() && *s > 0.0) {
                return Err(fail(&key("size"), format!("{size:?} must be positive")));
            }
            if size.iter().any(|s| *s > MAX_SIZE_M) {
                return Err(fail(
                    &key("size"),
                    format!("{} must be at most {MAX_SIZE_M} m", pt(size)),
                ));
            }
            Shape::Box { size, heading_rad }
        }
        "disc" => {
            if o.size.is_some() {
                return Err(fail(&key("size"), "a disc has a radius, not a size".into()));
            }
            let radius = o
                .radius
                .ok_or_else(|| fail(&key("radius"), "a disc needs a radius".into()))?;
            positive(fail, &key("radius"), radius)?;
            at_most(fail, &key("radius"), radius, MAX_SIZE_M, "m")?;
            Shape::Disc { radius }
        }
        other => {
            return Err(fail(
                &key("shape"),
                format!("{other:?} is not \"box\" or \"disc\""),
            ));
        }
    };
    for (k, v) in [("start_s", o.start_s), ("stop_s", o.stop_s)] {
        if v.is_finite() && v > MAX_OBSTACLE_TIME_S {
            return Err(fail(
                &key(k),
                format!(
                    "must be at most {} s (the default stop_s: never), got {}",
                    num(MAX_OBSTACLE_TIME_S),
                    num(v)
                ),
            ));
        }
    }
    if !(o.start_s.is_finite() && o.stop_s.is_finite() && o.start_s >= 0.0 && o.start_s <= o.stop_s)
    {
        // The one that is wrong by itself, else the later one.
        let wrong = if o.start_s.is_finite() && o.start_s >= 0.0 {
            "stop_s"
        } else {
            "start_s"
        };
        return Err(fail(
            &key(wrong),
            format!(
                "start_s {} and stop_s {} must satisfy 0 <= start <= stop",
                o.start_s, o.stop_s
            ),
        ));
    }
    let motion = match (&o.velocity, &o.path) {
        (Some(_), Some(_)) => {
            return Err(fail(&key("path"), "give velocity or path, not both".into()));
        }
        (Some(v), None) => {
            if o.speed.is_some() {
                return Err(fail(&key("speed"), "speed only goes with a path".into()));
            }
            let v = pair(fail, text, &key("velocity"), v)?;
            let speed = v[0].hypot(v[1]);
            if speed > MAX_SPEED_MPS {
                return Err(fail(
                    &key("velocity"),
                    format!(
                        "{} is {} m/s; must be at most {MAX_SPEED_MPS} m/s",
                        pt(v),
                        num(speed)
                    ),
                ));
            }
            Motion::Velocity {
                velocity: v,
                start_s: o.start_s,
                stop_s: o.stop_s,
            }
        }
        (None, Some(raw_points)) => {
            if raw_points.is_empty() {
                return Err(fail(&key("path"), "needs at least one waypoint".into()));
            }
            let mut points = Vec::with_capacity(raw_points.len());
            for (j, p) in raw_points.iter().enumerate() {
                points.push(position(
                    fail,
                    text,
                    &format!("obstacles[{i}].path[{j}]"),
                    p,
                )?);
            }
            let speed = o
                .speed
                .ok_or_else(|| fail(&key("speed"), "a path needs a speed".into()))?;
            positive(fail, &key("speed"), speed)?;
            at_most(fail, &key("speed"), speed, MAX_SPEED_MPS, "m/s")?;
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
        center,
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

    /// Four reflectors around the MINIMAL route (0, 0) -> (10, 0), 8 m off it.
    const REFLECTORS: &str = "[[reflectors]]\nat = [0.0, 8.0]\n[[reflectors]]\nat = [10.0, 8.0]\n[[reflectors]]\nat = [0.0, -8.0]\n[[reflectors]]\nat = [10.0, -8.0]\n";

    /// MINIMAL with its [agv] lines changed and `rest` after it.
    fn minimal(agv_from: &str, agv_to: &str, rest: &str) -> String {
        format!("{}{rest}", MINIMAL.replace(agv_from, agv_to))
    }

    fn err(text: &str) -> ScenarioError {
        match parse(text) {
            Ok(s) => panic!("accepted: {s:?}\n---\n{text}"),
            Err(e) => e,
        }
    }

    /// `err` and check the key and a part of the reason.
    fn rejects(text: &str, key: &str, reason: &str) {
        let e = err(text);
        assert_eq!(e.key, key, "{e}\n---\n{text}");
        assert!(
            e.reason.contains(reason),
            "{e:?} lacks {reason:?}\n---\n{text}"
        );
    }

    #[test]
    fn pairs_with_the_wrong_number_of_items_name_the_key_and_the_count() {
        let e = err(&minimal("start = [0.0, 0.0]", "start = [-6, 0, 3]", ""));
        assert_eq!(e.key, "agv.start");
        assert!(
            e.to_string()
                .starts_with("t.toml: agv.start: expected [x, y], got 3 values (line 4)"),
            "{e}"
        );
        rejects(
            &minimal("goal = [10.0, 0.0]", "goal = [10.0]", ""),
            "agv.goal",
            "expected [x, y], got 1 value (line 5)",
        );
        rejects(
            &minimal("goal = [10.0, 0.0]", "goal = []", ""),
            "agv.goal",
            "got 0 values",
        );
        rejects(
            &format!("{MINIMAL}{REFLECTORS}[[reflectors]]\nat = [5.0, 9.0, 1.0]\n"),
            "reflectors[4].at",
            "expected [x, y], got 3 values",
        );
        let disc = "[[obstacles]]\nshape = \"disc\"\nradius = 0.3\n";
        rejects(
            &format!("{MINIMAL}{disc}center = [5.0, 5.0]\n{disc}center = [5.0, 5.0, 0.0]\n"),
            "obstacles[1].center",
            "got 3 values",
        );
        rejects(
            &format!("{MINIMAL}{disc}center = [5.0, 5.0]\nvelocity = [0.1, 0.0, 0.0]\n"),
            "obstacles[0].velocity",
            "got 3 values",
        );
        rejects(
            &format!(
                "{MINIMAL}{disc}center = [5.0, 5.0]\nspeed = 1.0\npath = [[5.0, 6.0], [5.0, 7.0, 1.0]]\n"
            ),
            "obstacles[0].path[1]",
            "got 3 values",
        );
        rejects(
            &format!(
                "{MINIMAL}[[obstacles]]\nshape = \"box\"\ncenter = [5.0, 5.0]\nsize = [1.0, 1.0, 1.0]\n"
            ),
            "obstacles[0].size",
            "got 3 values",
        );
        rejects(
            &format!("{MINIMAL}[world]\nbounds = [-40.0, -25.0, 40.0, 25.0, 1.0]\n"),
            "world.bounds",
            "expected [xmin, ymin, xmax, ymax], got 5 values",
        );
        rejects(
            &format!("{MINIMAL}[world]\nbounds = [-40.0, -25.0, 40.0]\n"),
            "world.bounds",
            "got 3 values",
        );
        // The right counts still load.
        let s = parse(&format!(
            "{MINIMAL}{disc}center = [5.0, 5.0]\nspeed = 1.0\npath = [[5.0, 6.0], [5.0, 7.0]]\n[world]\nbounds = [-30.0, -20.0, 30.0, 20.0]\n"
        ))
        .expect("pairs");
        assert_eq!(s.bounds, [-30.0, -20.0, 30.0, 20.0]);
        assert_eq!(s.start, [0.0, 0.0]);
    }

    #[test]
    fn explicitly_empty_reflectors_are_rejected_and_absent_ones_are_the_default_ring() {
        rejects(
            "format = 1\nname = \"m\"\nreflectors = []\n[agv]\nstart = [0.0, 0.0]\ngoal = [10.0, 0.0]\n",
            "reflectors",
            "empty; omit the key for the default ring, or give at least 3",
        );
        let s = parse(MINIMAL).expect("absent");
        assert!(s.reflectors_default);
        assert_eq!(s.reflectors, default_reflectors(s.bounds));
        let s = parse(&format!("{MINIMAL}{REFLECTORS}")).expect("given");
        assert!(!s.reflectors_default);
        assert_eq!(s.reflectors.len(), 4);
    }

    #[test]
    fn too_few_duplicate_or_collinear_reflectors_are_rejected() {
        let at = |points: &[[f64; 2]]| -> String {
            points
                .iter()
                .map(|p| format!("[[reflectors]]\nat = [{:?}, {:?}]\n", p[0], p[1]))
                .collect()
        };
        rejects(
            &format!("{MINIMAL}{}", at(&[[0.0, 8.0], [10.0, 8.0]])),
            "reflectors",
            "2 reflectors; the NAV-200 needs at least 3",
        );
        rejects(
            &format!(
                "{MINIMAL}{}",
                at(&[[0.0, 8.0], [10.0, 8.0], [0.0, -8.0], [0.0, -8.0]])
            ),
            "reflectors[3].at",
            "same place as reflectors[2]",
        );
        rejects(
            &format!(
                "{MINIMAL}{}",
                at(&[[0.0, 8.0], [10.0, 8.0], [0.0, -8.0], [0.01, -8.0]])
            ),
            "reflectors[3].at",
            "same place as reflectors[2]",
        );
        rejects(
            &format!(
                "{MINIMAL}{}",
                at(&[[-10.0, 8.0], [0.0, 8.0], [10.0, 8.0], [20.0, 8.001]])
            ),
            "reflectors",
            "collinear",
        );
        rejects(
            &format!(
                "{MINIMAL}{}",
                at(&[[0.0, -5.0], [1.0, -3.0], [2.0, -1.0], [5.0, 5.0]])
            ),
            "reflectors",
            "collinear",
        );
        // The default ring of a hall too small for it: 2 reflectors.
        rejects(
            "format = 1\nname = \"m\"\n[agv]\nstart = [0.0, -1.0]\ngoal = [0.0, 1.0]\n[world]\nbounds = [-3.0, -5.0, 3.0, 5.0]\n",
            "reflectors",
            "absent, and the default ring for world.bounds [-3, -5, 3, 5] will not do: 2 reflectors; the NAV-200 needs at least 3; give [[reflectors]]",
        );
        // Off a line by more than the criterion: accepted.
        parse(&format!(
            "{MINIMAL}{}",
            at(&[[-10.0, 8.0], [0.0, 8.0], [10.0, 8.0], [20.0, 8.5]])
        ))
        .expect("not collinear");
        parse(&format!(
            "{MINIMAL}{}",
            at(&[[0.0, 8.0], [10.0, 8.0], [0.0, -8.0], [0.1, -8.0]])
        ))
        .expect("10 cm apart");
    }

    #[test]
    fn a_start_or_goal_in_an_obstacle_or_outside_the_hall_is_rejected() {
        let disc = |c: [f64; 2], r: f64| {
            format!(
                "[[obstacles]]\nshape = \"disc\"\ncenter = [{:?}, {:?}]\nradius = {r:?}\n",
                c[0], c[1]
            )
        };
        let boxed = |c: [f64; 2], size: [f64; 2]| {
            format!(
                "[[obstacles]]\nshape = \"box\"\ncenter = [{:?}, {:?}]\nsize = [{:?}, {:?}]\n",
                c[0], c[1], size[0], size[1]
            )
        };
        let far = disc([-20.0, -20.0], 0.5);
        let e = err(&format!("{MINIMAL}{far}{}", boxed([10.0, 0.5], [2.0, 2.0])));
        assert_eq!(
            e.to_string(),
            "t.toml: agv.goal: [10, 0] is inside obstacles[1] (box 2 x 2 m at [10, 0.5])"
        );
        rejects(
            &format!("{MINIMAL}{}", disc([0.2, 0.0], 0.3)),
            "agv.start",
            "[0, 0] is inside obstacles[0] (disc r 0.3 m at [0.2, 0])",
        );
        // Moving: where it is at t = 0.
        rejects(
            &format!(
                "{MINIMAL}{}velocity = [0.0, 1.0]\nstart_s = 5.0\n",
                disc([0.0, 0.1], 0.3)
            ),
            "agv.start",
            "is inside obstacles[0] (disc r 0.3 m at [0, 0.1], moving; there at t = 0)",
        );
        // 0.4 m beside a box: the footprint (0.3 m half width) clears it,
        // but not by half its length.
        rejects(
            &format!("{MINIMAL}{}", boxed([0.0, 1.0], [2.0, 1.2])),
            "agv.start",
            "is 0.40 m from obstacles[0] (box 2 x 1.2 m at [0, 1]), closer than 0.5 m",
        );
        // 0.55 m from the point, but over the footprint's front left corner.
        rejects(
            &format!("{MINIMAL}{}", disc([0.6, 0.36], 0.15)),
            "agv.start",
            "the 1 x 0.6 m footprint at heading 0 deg touches obstacles[0]",
        );
        // Rotated boxes as the judge turns them.
        let e = err(&format!(
            "{MINIMAL}[[obstacles]]\nshape = \"box\"\ncenter = [10.0, 2.0]\nsize = [6.0, 0.2]\nheading_deg = 90.0\n"
        ));
        assert_eq!(e.key, "agv.goal", "{e}");
        assert!(
            e.reason
                .contains("inside obstacles[0] (box 6 x 0.2 m at [10, 2], heading 90 deg)"),
            "{e}"
        );
        parse(&format!(
            "{MINIMAL}[[obstacles]]\nshape = \"box\"\ncenter = [10.0, 2.0]\nsize = [6.0, 0.2]\n"
        ))
        .expect("unturned it lies 1.9 m beside the goal");
        rejects(
            &minimal("start = [0.0, 0.0]", "start = [-50.0, 0.0]", ""),
            "agv.start",
            "[-50, 0] is outside world.bounds [-40, -25, 40, 25]",
        );
        let walls = "[world]\nbounds = [-5.0, -10.0, 9.0, 10.0]\nwalls = true\n";
        rejects(
            &format!("{MINIMAL}{REFLECTORS}{walls}"),
            "agv.goal",
            "[10, 0] is outside world.bounds [-5, -10, 9, 10] (walls)",
        );
        let walls = "[world]\nbounds = [-0.3, -10.0, 20.0, 10.0]\nwalls = true\n";
        rejects(
            &format!("{MINIMAL}{REFLECTORS}{walls}"),
            "agv.start",
            "is 0.30 m from the walls",
        );
        // The goal 2 cm from a box: the axle cannot come within the 0.25 m
        // tolerance with the footprint's 0.3 m half width.
        rejects(
            &format!("{MINIMAL}{}", boxed([10.0, 0.52], [2.0, 1.0])),
            "agv.goal",
            "is 0.02 m from obstacles[0] (box 2 x 1 m at [10, 0.52])",
        );
        // Close but free: loads.
        parse(&format!(
            "{MINIMAL}{}{}",
            boxed([0.0, 1.2], [2.0, 1.2]),
            boxed([10.0, 0.6], [2.0, 1.0])
        ))
        .expect("0.6 m and 0.1 m clear");
        // A moving obstacle over the goal at t = 0 is no reason.
        parse(&format!(
            "{MINIMAL}{}velocity = [0.0, 1.0]\n",
            disc([10.0, 0.0], 0.3)
        ))
        .expect("it moves away");
    }

    #[test]
    fn absurd_headings_are_rejected() {
        let heading = |v: &str| {
            minimal(
                "goal = [10.0, 0.0]",
                &format!("goal = [10.0, 0.0]\nstart_heading_deg = {v}"),
                "",
            )
        };
        let reason = "must be finite and within +-1440 deg";
        rejects(&heading("1e12"), "agv.start_heading_deg", reason);
        rejects(&heading("1e12"), "agv.start_heading_deg", "got 1e12");
        rejects(&heading("inf"), "agv.start_heading_deg", reason);
        rejects(&heading("nan"), "agv.start_heading_deg", reason);
        rejects(&heading("-1440.5"), "agv.start_heading_deg", reason);
        let s = parse(&heading("-1440.0")).expect("four turns");
        assert!((s.start_heading_rad + 8.0 * core::f64::consts::PI).abs() < 1e-9);
        let obstacle = |v: &str| {
            format!(
                "{MINIMAL}[[obstacles]]\nshape = \"box\"\ncenter = [5.0, 5.0]\nsize = [1.0, 1.0]\nheading_deg = {v}\n"
            )
        };
        rejects(&obstacle("1e12"), "obstacles[0].heading_deg", reason);
        rejects(&obstacle("-inf"), "obstacles[0].heading_deg", reason);
        parse(&obstacle("1440.0")).expect("four turns");
    }

    #[test]
    fn absurd_numbers_are_rejected_with_their_range() {
        let top = |line: &str| MINIMAL.replace("[agv]\n", &format!("{line}\n[agv]\n"));
        let agv = |line: &str| format!("{MINIMAL}{line}\n");
        let sensors = |line: &str| format!("{MINIMAL}[sensors]\n{line}\n");
        let obstacle = |lines: &str| {
            format!(
                "{MINIMAL}[[obstacles]]\nshape = \"disc\"\ncenter = [5.0, 5.0]\nradius = 0.3\n{lines}\n"
            )
        };
        let cases: Vec<(String, &str, &str)> = vec![
            (
                top("time_limit_s = 1e300"),
                "time_limit_s",
                "at most 86400 s (a day), got 1e300",
            ),
            (top("time_limit_s = nan"), "time_limit_s", "positive"),
            (top("seed = -1"), "seed", "zero or positive, got -1"),
            (
                agv("cruise_speed = 1e300\nmax_speed = 1e300"),
                "agv.cruise_speed",
                "at most 10 m/s",
            ),
            (
                agv("max_speed = 11.0"),
                "agv.max_speed",
                "at most 10 m/s, got 11",
            ),
            (
                agv("goal_tolerance = 1e300"),
                "agv.goal_tolerance",
                "at most 10 m",
            ),
            (
                minimal("start = [0.0, 0.0]", "start = [1e300, 0.0]", ""),
                "agv.start",
                "within +-10000 m",
            ),
            (
                minimal("goal = [10.0, 0.0]", "goal = [10.0, nan]", ""),
                "agv.goal",
                "non-finite",
            ),
            (
                sensors("lms_range_noise_m = 1e300"),
                "sensors.lms_range_noise_m",
                "at most 1 m",
            ),
            (
                sensors("nav_position_noise_m = 2.0"),
                "sensors.nav_position_noise_m",
                "at most 1 m",
            ),
            (
                sensors("nav_heading_noise_deg = 1e300"),
                "sensors.nav_heading_noise_deg",
                "at most 10 deg",
            ),
            (
                sensors("encoder_noise = 1e300"),
                "sensors.encoder_noise",
                "at most 1",
            ),
            (
                sensors("lms_range_noise_m = -0.1"),
                "sensors.lms_range_noise_m",
                "zero or positive",
            ),
            (
                sensors("lms_max_range_m = 1e300"),
                "sensors.lms_max_range_m",
                "at most 50 m (the LMS-151's own range)",
            ),
            (
                format!("{MINIMAL}[world]\nbounds = [-1e300, -25.0, 40.0, 25.0]\n"),
                "world.bounds",
                "within +-10000 m",
            ),
            (
                format!("{MINIMAL}{REFLECTORS}[[reflectors]]\nat = [1e300, 0.0]\n"),
                "reflectors[4].at",
                "within +-10000 m",
            ),
            (
                format!(
                    "{MINIMAL}[[obstacles]]\nshape = \"disc\"\ncenter = [5.0, 5.0]\nradius = 1e300\n"
                ),
                "obstacles[0].radius",
                "at most 10000 m",
            ),
            (
                format!(
                    "{MINIMAL}[[obstacles]]\nshape = \"box\"\ncenter = [5.0, 5.0]\nsize = [1e300, 1.0]\n"
                ),
                "obstacles[0].size",
                "at most 10000 m",
            ),
            (
                format!(
                    "{MINIMAL}[[obstacles]]\nshape = \"disc\"\ncenter = [5e300, 5.0]\nradius = 0.3\n"
                ),
                "obstacles[0].center",
                "within +-10000 m",
            ),
            (
                obstacle("velocity = [1e300, 0.0]"),
                "obstacles[0].velocity",
                "at most 10 m/s",
            ),
            (
                obstacle("path = [[5.0, 6.0]]\nspeed = 1e300"),
                "obstacles[0].speed",
                "at most 10 m/s",
            ),
            (
                obstacle("path = [[5.0, 1e300]]\nspeed = 1.0"),
                "obstacles[0].path[0]",
                "within +-10000 m",
            ),
            (
                obstacle("velocity = [0.0, 1.0]\nstop_s = 1e300"),
                "obstacles[0].stop_s",
                "at most 1e9 s",
            ),
            (
                obstacle("velocity = [0.0, 1.0]\nstart_s = 1e300"),
                "obstacles[0].start_s",
                "at most 1e9 s",
            ),
        ];
        for (text, key, reason) in &cases {
            rejects(text, key, reason);
        }
        // The limits themselves are legal.
        parse(&format!(
            "{}[sensors]\nlms_range_noise_m = 1.0\nnav_heading_noise_deg = 10.0\nencoder_noise = 1.0\nlms_max_range_m = 50.0\n",
            MINIMAL.replace("[agv]\n", "time_limit_s = 86400.0\nseed = 9223372036854775807\n[agv]\n")
                .replace("goal = [10.0, 0.0]\n", "goal = [10.0, 0.0]\nmax_speed = 10.0\ncruise_speed = 10.0\n")
        ))
        .expect("at the limits");
    }

    #[test]
    fn warns_when_no_nav_fix_is_possible_on_the_straight_route() {
        assert_eq!(
            parse(&format!("{MINIMAL}{REFLECTORS}"))
                .expect("ok")
                .warnings(),
            Vec::<String>::new()
        );
        assert_eq!(parse(MINIMAL).expect("ok").warnings(), Vec::<String>::new());
        // All 40 m or more from the route: out of the NAV-200's 28.5 m.
        let far = "[[reflectors]]\nat = [0.0, 40.0]\n[[reflectors]]\nat = [10.0, 40.0]\n[[reflectors]]\nat = [0.0, -40.0]\n";
        let w = parse(&format!("{MINIMAL}{far}")).expect("legal").warnings();
        assert_eq!(w.len(), 1, "{w:?}");
        assert!(
            w[0].starts_with("reflectors: no NAV-200 fix anywhere on the straight route"),
            "{w:?}"
        );
        // In range, but a long rack hides the two on its far side.
        let rack = "[[obstacles]]\nshape = \"box\"\ncenter = [5.0, 4.0]\nsize = [50.0, 0.4]\n";
        let w = parse(&format!("{MINIMAL}{REFLECTORS}{rack}"))
            .expect("legal")
            .warnings();
        assert_eq!(w.len(), 1, "{w:?}");
        assert!(
            w[0].contains("no NAV-200 fix anywhere") && w[0].contains("line of sight"),
            "{w:?}"
        );
        // Three near the start only: the last 15 m of a 36 m route have
        // none, but a gap is dead-reckoned through: no warning.
        let near = "[[reflectors]]\nat = [-5.0, 5.0]\n[[reflectors]]\nat = [-5.0, -5.0]\n[[reflectors]]\nat = [-8.0, 0.0]\n";
        let text = format!(
            "{}{near}",
            MINIMAL.replace("goal = [10.0, 0.0]", "goal = [36.0, 0.0]")
        );
        assert_eq!(
            parse(&text).expect("legal").warnings(),
            Vec::<String>::new()
        );
        // Moved on so that the start is out of their range too: none anywhere.
        let text = format!(
            "{}{near}",
            MINIMAL
                .replace("start = [0.0, 0.0]", "start = [21.0, 0.0]")
                .replace("goal = [10.0, 0.0]", "goal = [36.0, 0.0]")
        );
        let w = parse(&text).expect("legal").warnings();
        assert_eq!(w.len(), 1, "{w:?}");
        assert!(w[0].contains("(15.0 m): at every point of it fewer than 3 of the 3 reflectors are within 1.2-28.5 m"), "{w:?}");
    }

    #[test]
    fn warns_when_the_goal_is_farther_than_the_time_limit_allows() {
        // 10 m less the 0.25 m tolerance at 0.25 m/s: 39 s.
        let text = |t: &str| MINIMAL.replace("[agv]\n", &format!("time_limit_s = {t}\n[agv]\n"));
        let w = parse(&text("30.0")).expect("legal").warnings();
        assert_eq!(w.len(), 1, "{w:?}");
        assert!(w[0].starts_with("time_limit_s: 30 s is too short"), "{w:?}");
        assert!(w[0].contains("39.0 s at cruise_speed 0.25 m/s"), "{w:?}");
        assert!(parse(&text("40.0")).expect("legal").warnings().is_empty());
    }

    /// Every scenario of the repo loads; the thesis ones without a warning.
    #[test]
    fn every_repo_scenario_loads() {
        let mut seen = 0;
        for entry in std::fs::read_dir(scenarios_dir())
            .expect("tests/scenarios")
            .flatten()
        {
            let path = entry.path();
            if path.extension().is_some_and(|e| e == "toml") {
                let s = Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"));
                let warnings = s.warnings();
                for w in &warnings {
                    eprintln!("{}: warning: {w}", path.display());
                }
                if s.name.starts_with("thesis-") {
                    assert!(warnings.is_empty(), "{}: {warnings:?}", s.name);
                }
                seen += 1;
            }
        }
        assert!(seen >= 3, "{seen}");
    }
}
