//! `instantActions`: actions to run now, outside any order.
use serde::{Deserialize, Serialize};

use super::header::Header;
use super::order::Action;

/// A batch of actions (e.g. `startPause`, `cancelOrder`) to execute at once.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct InstantActions {
    #[serde(flatten)]
    pub header: Header,
    pub actions: Vec<Action>,
}
