//! `visualization`: position and velocity at a higher rate than `state`.
use serde::{Deserialize, Serialize};

use super::header::Header;
use super::state::{AgvPosition, Velocity};

/// Every field is optional in the schema; we always send the header.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct Visualization {
    #[serde(flatten)]
    pub header: Header,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub agv_position: Option<AgvPosition>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity: Option<Velocity>,
}
