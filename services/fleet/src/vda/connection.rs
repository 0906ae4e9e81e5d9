//! `connection`: the vehicle's link state, also its MQTT last will.
use serde::{Deserialize, Serialize};

use super::header::Header;

/// Published retained on connect (ONLINE), before a clean disconnect
/// (OFFLINE) and as the broker-sent last will (CONNECTIONBROKEN).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct Connection {
    #[serde(flatten)]
    pub header: Header,
    pub connection_state: ConnectionState,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "UPPERCASE")]
pub enum ConnectionState {
    Online,
    Offline,
    ConnectionBroken,
}
