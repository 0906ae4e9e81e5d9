//! What a scenario is once read and validated: the types the simulators
//! use.
use serde::Deserialize;
use std::path::PathBuf;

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
    /// Whether `reflectors` is the default ring ([`default_reflectors`](super::default_reflectors)):
    /// the file names none.
    pub reflectors_default: bool,
    /// Obstacles.
    pub obstacles: Vec<Obstacle>,
}
