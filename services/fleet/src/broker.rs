//! Where the master control's broker is: `mqtt://HOST:PORT` (plain, for a
//! broker on the vehicle's own loopback) or `mqtts://HOST:PORT` (TLS).
use core::fmt;

/// A broker address, checked.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Broker {
    /// Host name or address.
    pub host: String,
    /// TCP port.
    pub port: u16,
    /// TLS (`mqtts://`).
    pub tls: bool,
}

/// A `--broker` value that is not a broker address; carries the value.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("--broker {value:?}: {reason} (expected mqtt://HOST:PORT or mqtts://HOST:PORT)")]
pub struct BadBroker {
    /// What was given.
    pub value: String,
    /// What is wrong with it.
    pub reason: &'static str,
}

impl Broker {
    /// Parses `mqtt://HOST:PORT` or `mqtts://HOST:PORT` (port 1883 or 8883
    /// when left out).
    pub fn parse(value: &str) -> Result<Self, BadBroker> {
        let bad = |reason| BadBroker {
            value: value.chars().take(200).collect(),
            reason,
        };
        let (tls, rest) = if let Some(rest) = value.strip_prefix("mqtts://") {
            (true, rest)
        } else if let Some(rest) = value.strip_prefix("mqtt://") {
            (false, rest)
        } else {
            return Err(bad("the scheme must be mqtt:// or mqtts://"));
        };
        if rest.contains(['/', '@', '?', '#']) || rest.chars().any(char::is_whitespace) {
            return Err(bad(
                "only HOST:PORT may follow the scheme (credentials go in a file)",
            ));
        }
        let (host, port) = match rest.rsplit_once(':') {
            // An IPv6 address is written [::1]:1883.
            Some((host, port))
                if !host.is_empty() && (!host.contains(':') || host.starts_with('[')) =>
            {
                let port: u16 = port
                    .parse()
                    .map_err(|_| bad("the port is not a number in 1-65535"))?;
                (host, port)
            }
            _ if !rest.is_empty() && !rest.contains(':') => (rest, if tls { 8883 } else { 1883 }),
            _ => return Err(bad("no host")),
        };
        if port == 0 {
            return Err(bad("the port is not a number in 1-65535"));
        }
        let host = host.trim_start_matches('[').trim_end_matches(']');
        if host.is_empty() || host.len() > 253 {
            return Err(bad("no host, or a host name over 253 characters"));
        }
        Ok(Self {
            host: host.to_owned(),
            port,
            tls,
        })
    }
}

impl fmt::Display for Broker {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let scheme = if self.tls { "mqtts" } else { "mqtt" };
        match self.host.contains(':') {
            true => write!(f, "{scheme}://[{}]:{}", self.host, self.port),
            false => write!(f, "{scheme}://{}:{}", self.host, self.port),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn addresses_parse_and_print_back() {
        for (text, host, port, tls) in [
            ("mqtt://127.0.0.1:1883", "127.0.0.1", 1883, false),
            ("mqtts://broker.factory:8884", "broker.factory", 8884, true),
            ("mqtt://localhost", "localhost", 1883, false),
            ("mqtts://[::1]:8883", "::1", 8883, true),
        ] {
            let b = Broker::parse(text).unwrap_or_else(|e| panic!("{e}"));
            assert_eq!((b.host.as_str(), b.port, b.tls), (host, port, tls));
            assert_eq!(Broker::parse(&b.to_string()), Ok(b));
        }
    }

    #[test]
    fn bad_addresses_name_the_value() {
        for text in [
            "",
            "127.0.0.1:1883",
            "http://host:80",
            "mqtt://",
            "mqtt://:1883",
            "mqtt://host:0",
            "mqtt://host:65536",
            "mqtt://host:port",
            "mqtt://user:secret@host:1883",
            "mqtt://host:1883/path",
            "mqtt://ho st:1883",
        ] {
            let e = Broker::parse(text).expect_err(text);
            assert!(e.to_string().contains(&format!("{text:?}")), "{e}");
        }
        let long = format!("mqtt://{}:1883", "h".repeat(300));
        assert!(Broker::parse(&long).is_err());
    }
}
