//! Who the vehicle is to the master control: interface name, manufacturer
//! and serial number, the levels of every topic. VDA 5050 allows
//! `A-Z a-z 0-9 _ . : -` in a serial number; the other two must at least
//! not break a topic (no `/`, no MQTT wildcard, no `$`).
use crate::vda::{Leaf, topic};

/// Longest identity part accepted (the factsheet's `idLen`).
pub const MAX_ID_LEN: usize = 64;

/// The vehicle's identity, checked.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Identity {
    /// Topic's first level (`uagv`).
    pub interface_name: String,
    /// Manufacturer.
    pub manufacturer: String,
    /// Serial number.
    pub serial_number: String,
}

/// An identity part that cannot be a topic level; carries the value.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{flag} {value:?}: {reason}")]
pub struct BadIdentity {
    /// The option it came from.
    pub flag: &'static str,
    /// What was given (cut at 100 characters).
    pub value: String,
    /// Why it is refused.
    pub reason: String,
}

fn check(flag: &'static str, value: &str, serial: bool) -> Result<String, BadIdentity> {
    let bad = |reason: String| BadIdentity {
        flag,
        value: value.chars().take(100).collect(),
        reason,
    };
    if value.is_empty() || value.len() > MAX_ID_LEN {
        return Err(bad(format!("must be 1 to {MAX_ID_LEN} characters")));
    }
    let allowed = |c: char| match serial {
        true => c.is_ascii_alphanumeric() || matches!(c, '_' | '.' | ':' | '-'),
        false => !c.is_control() && !matches!(c, '/' | '+' | '#' | '$'),
    };
    if let Some(c) = value.chars().find(|&c| !allowed(c)) {
        return Err(bad(match serial {
            true => format!("{c:?} is not allowed (use A-Z a-z 0-9 _ . : -)"),
            false => format!("{c:?} cannot be part of a topic level"),
        }));
    }
    Ok(value.to_owned())
}

impl Identity {
    /// Checks the three parts.
    pub fn new(interface: &str, manufacturer: &str, serial: &str) -> Result<Self, BadIdentity> {
        Ok(Self {
            interface_name: check("--interface-name", interface, false)?,
            manufacturer: check("--manufacturer", manufacturer, false)?,
            serial_number: check("--serial-number", serial, true)?,
        })
    }

    /// The topic for `leaf`.
    pub fn topic(&self, leaf: Leaf) -> String {
        topic(
            &self.interface_name,
            &self.manufacturer,
            &self.serial_number,
            leaf,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn topics_follow_the_suggested_levels() {
        let id = Identity::new("uagv", "KIT", "0001").expect("valid");
        assert_eq!(id.topic(Leaf::Order), "uagv/v2/KIT/0001/order");
        assert_eq!(
            id.topic(Leaf::InstantActions),
            "uagv/v2/KIT/0001/instantActions"
        );
    }

    #[test]
    fn parts_that_break_a_topic_are_refused() {
        for (m, s) in [
            ("", "1"),
            ("a/b", "1"),
            ("a+", "1"),
            ("#", "1"),
            ("$SYS", "1"),
            ("ok", "a/b"),
            ("ok", "a b"),
            ("ok", "ü"),
            ("ok", ""),
        ] {
            assert!(Identity::new("uagv", m, s).is_err(), "{m:?} {s:?}");
        }
        let long = "x".repeat(MAX_ID_LEN + 1);
        let e = Identity::new("uagv", "ok", &long).expect_err("too long");
        assert_eq!(e.flag, "--serial-number");
        assert!(Identity::new("uagv", "Maker GmbH", "AGV-01.a:b_c").is_ok());
    }
}
