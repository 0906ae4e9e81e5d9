//! SOPAS commands and replies as CoLa-A telegrams: the command type (`sMN`,
//! `sRN`, `sWN`, `sEN`, and the replies `sAN`, `sRA`, `sWA`, `sEA`, `sSN`,
//! `sFA`), the name, and the parameter text. Replies are matched by type
//! and name, never by order: scans can arrive between a request and its
//! reply.
use crate::error::ParseError;
use crate::values::Cursor;

/// Login password hash of user level 3 ("authorised client").
pub const CLIENT_PASSWORD: &str = "F4724744";
/// Login password hash of user level 4 ("service").
pub const SERVICE_PASSWORD: &str = "81BE23AA";

/// SOPAS error codes used here (docs/protocols.md#sopas-error-codes).
pub mod sopas_error {
    /// A method called without the needed login.
    pub const METHOD_ACCESS_DENIED: u16 = 0x01;
    /// An unknown method.
    pub const METHOD_UNKNOWN: u16 = 0x02;
    /// An unknown variable.
    pub const VARIABLE_UNKNOWN: u16 = 0x03;
    /// A value out of range or impossible now.
    pub const LOCAL_CONDITION_FAILED: u16 = 0x04;
    /// Too few parameters.
    pub const BUFFER_UNDERFLOW: u16 = 0x08;
    /// A variable written without the needed login.
    pub const VARIABLE_WRITE_ACCESS_DENIED: u16 = 0x0A;
    /// An unknown command type.
    pub const UNKNOWN_COLA_COMMAND: u16 = 0x0C;
    /// An unknown event.
    pub const EVENT_UNKNOWN: u16 = 0x0F;
    /// Non-ASCII bytes in an ASCII command.
    pub const COLA_A_INVALID_CHARACTER: u16 = 0x11;
}

/// A telegram split into type, name and parameters.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Telegram<'a> {
    /// `sMN`, `sRA`, ...
    pub kind: &'a str,
    /// The variable, method or event name; for `sFA`, the error code text.
    pub name: &'a str,
    /// Everything after the name, without the separating space.
    pub params: &'a [u8],
}

impl<'a> Telegram<'a> {
    /// Splits a payload.
    pub fn split(payload: &'a [u8]) -> Result<Self, ParseError> {
        if payload.iter().any(|b| !b.is_ascii() || *b < 0x20) {
            // Flex strings may carry any printable text, but never control
            // bytes or binary: that is CoLa-B sent to the ASCII port.
            return Err(ParseError::NotText { index: 0 });
        }
        let mut c = Cursor::new(payload);
        let kind = c.token()?;
        let name = c.token()?;
        let used = kind.len() + 1 + name.len();
        let params = payload.get(used + 1..).unwrap_or(&[]);
        Ok(Self { kind, name, params })
    }

    /// A cursor over the parameters.
    pub fn cursor(&self) -> Cursor<'a> {
        Cursor::new(self.params)
    }

    /// For an `sFA`, the error code.
    pub fn sopas_error(&self) -> Option<u16> {
        (self.kind == "sFA")
            .then(|| u16::from_str_radix(self.name, 16).ok())
            .flatten()
    }
}

/// `sFA <code>`.
pub fn error_reply(code: u16) -> String {
    format!("sFA {code:X}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn telegrams_split_into_type_name_and_parameters() {
        let t = Telegram::split(b"sMN SetAccessMode 03 F4724744").expect("split");
        assert_eq!(
            (t.kind, t.name, t.params),
            ("sMN", "SetAccessMode", &b"03 F4724744"[..])
        );
        let t = Telegram::split(b"sAN Run").expect("split");
        assert_eq!(t.params, b"");
        let e = Telegram::split(b"sFA 11").expect("split");
        assert_eq!(e.sopas_error(), Some(0x11));
        assert!(Telegram::split(b"sMN\x01Run").is_err());
        assert!(Telegram::split(b"sMN").is_err());
    }
}
