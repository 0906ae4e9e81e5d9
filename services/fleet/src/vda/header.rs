//! The five fields every VDA 5050 message starts with.
use serde::{Deserialize, Serialize};

use super::protocol::VERSION;
use super::time;

/// Common header, flattened into every message.
///
/// `headerId` counts up per topic and sender; `timestamp` is ISO 8601 UTC.
/// Incoming headers keep the peer's `version` as sent, so the service can
/// reject a foreign major version instead of failing to parse.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct Header {
    pub header_id: u64,
    pub timestamp: String,
    pub version: String,
    pub manufacturer: String,
    pub serial_number: String,
}

impl Header {
    /// A header for an outgoing message with our [`VERSION`] and the given
    /// timestamp (use [`time::iso8601_utc`] for a deterministic one).
    pub fn new(
        header_id: u64,
        timestamp: impl Into<String>,
        manufacturer: impl Into<String>,
        serial_number: impl Into<String>,
    ) -> Self {
        Self {
            header_id,
            timestamp: timestamp.into(),
            version: VERSION.to_owned(),
            manufacturer: manufacturer.into(),
            serial_number: serial_number.into(),
        }
    }

    /// As [`Header::new`], stamped with the current wall-clock time.
    pub fn now(
        header_id: u64,
        manufacturer: impl Into<String>,
        serial_number: impl Into<String>,
    ) -> Self {
        Self::new(header_id, time::now_iso8601(), manufacturer, serial_number)
    }
}
