//! The raw serde types: they mirror the file, strictly (an unknown key is
//! an error).
use super::types::RawSensors;
use serde::Deserialize;
use toml::Spanned;

/// A fixed-size array in the file (`[x, y]`, the bounds), read as a list
/// with its place in the file so that a wrong count is an error naming the
/// key and the line: serde's `[f64; 2]` silently drops a third item.
pub(super) type RawList = Spanned<Vec<f64>>;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawScenario {
    pub(super) format: Option<i64>,
    pub(super) name: Option<String>,
    #[serde(default)]
    pub(super) description: String,
    /// Signed, as TOML integers are, so that a negative seed is our error
    /// naming the key.
    #[serde(default)]
    pub(super) seed: i64,
    #[serde(default = "default_time_limit")]
    pub(super) time_limit_s: f64,
    pub(super) agv: Option<RawAgv>,
    #[serde(default)]
    pub(super) sensors: RawSensors,
    #[serde(default)]
    pub(super) world: RawWorld,
    /// `None` (absent: the default ring) is not `Some([])` (an error).
    pub(super) reflectors: Option<Vec<RawReflector>>,
    #[serde(default)]
    pub(super) obstacles: Vec<RawObstacle>,
}

fn default_time_limit() -> f64 {
    600.0
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawAgv {
    pub(super) start: Option<RawList>,
    pub(super) start_heading_deg: Option<f64>,
    pub(super) goal: Option<RawList>,
    #[serde(default = "default_cruise")]
    pub(super) cruise_speed: f64,
    #[serde(default = "default_max_speed")]
    pub(super) max_speed: f64,
    #[serde(default = "default_tolerance")]
    pub(super) goal_tolerance: f64,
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

#[derive(Debug, Default, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub(super) struct RawWorld {
    pub(super) bounds: Option<RawList>,
    pub(super) walls: bool,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawReflector {
    pub(super) at: RawList,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawObstacle {
    pub(super) shape: String,
    pub(super) center: RawList,
    pub(super) size: Option<RawList>,
    #[serde(default)]
    pub(super) heading_deg: f64,
    pub(super) radius: Option<f64>,
    pub(super) velocity: Option<RawList>,
    #[serde(default)]
    pub(super) start_s: f64,
    #[serde(default = "forever")]
    pub(super) stop_s: f64,
    pub(super) path: Option<Vec<RawList>>,
    pub(super) speed: Option<f64>,
    #[serde(default, rename = "loop")]
    pub(super) looped: bool,
}

fn forever() -> f64 {
    1e9
}
