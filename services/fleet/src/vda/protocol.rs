//! The protocol's identity: its version and the MQTT topic layout, in one
//! place (VDA 5050 3.0 changes both).
use std::fmt;

/// The protocol version written into every header's `version` field.
pub const VERSION: &str = "2.1.0";

/// The major version as it appears in the topic (`uagv/v2/...`).
pub const MAJOR: &str = "v2";

/// Whether `version` ("2.1.0", "2.0.0") is of the major version spoken.
pub fn same_major(version: &str) -> bool {
    version.split('.').next() == VERSION.split('.').next()
}

/// The last topic level: which message travels on the topic.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Leaf {
    Order,
    InstantActions,
    State,
    Visualization,
    Connection,
    Factsheet,
}

impl Leaf {
    /// The topic level exactly as the spec spells it.
    pub const fn as_str(self) -> &'static str {
        match self {
            Self::Order => "order",
            Self::InstantActions => "instantActions",
            Self::State => "state",
            Self::Visualization => "visualization",
            Self::Connection => "connection",
            Self::Factsheet => "factsheet",
        }
    }
}

impl fmt::Display for Leaf {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// The MQTT topic `interfaceName/majorVersion/manufacturer/serialNumber/leaf`,
/// e.g. `uagv/v2/Acme/AGV-1/order`.
pub fn topic(interface: &str, manufacturer: &str, serial: &str, leaf: Leaf) -> String {
    format!("{interface}/{MAJOR}/{manufacturer}/{serial}/{leaf}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn topics_follow_the_spec_layout() {
        assert_eq!(
            topic("uagv", "Acme", "AGV-1", Leaf::Order),
            "uagv/v2/Acme/AGV-1/order"
        );
        assert_eq!(
            topic("uagv", "Acme", "AGV-1", Leaf::InstantActions),
            "uagv/v2/Acme/AGV-1/instantActions"
        );
        let leaves = [
            (Leaf::State, "state"),
            (Leaf::Visualization, "visualization"),
            (Leaf::Connection, "connection"),
            (Leaf::Factsheet, "factsheet"),
        ];
        for (leaf, name) in leaves {
            assert_eq!(topic("uagv", "M", "S", leaf), format!("uagv/v2/M/S/{name}"));
        }
    }

    #[test]
    fn major_matches_version() {
        assert_eq!(
            format!("v{}", VERSION.split('.').next().unwrap_or("")),
            MAJOR
        );
    }
}
