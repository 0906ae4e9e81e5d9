//! CoLa-A values: a cursor over a payload's space-separated tokens, and the
//! encodings. A number without a sign is upper-case hex without leading
//! zeros; with `+` or `-` it is decimal. A REAL is the 8 hex digits of its
//! IEEE-754 bits. A flex string is a hex length, a space, then exactly that
//! many characters, spaces included, so the cursor never splits blindly.
use crate::error::ParseError;

/// Reads tokens from a payload, left to right.
#[derive(Debug, Clone)]
pub struct Cursor<'a> {
    text: &'a [u8],
    pos: usize,
    index: usize,
}

impl<'a> Cursor<'a> {
    /// A cursor at the start of `payload`.
    pub fn new(payload: &'a [u8]) -> Self {
        Self {
            text: payload,
            pos: 0,
            index: 0,
        }
    }

    /// Index of the next token, for error messages.
    pub fn index(&self) -> usize {
        self.index
    }

    /// True when nothing but spaces is left.
    pub fn is_empty(&self) -> bool {
        self.text[self.pos..].iter().all(|&b| b == b' ')
    }

    /// The next token.
    pub fn token(&mut self) -> Result<&'a str, ParseError> {
        while self.pos < self.text.len() && self.text[self.pos] == b' ' {
            self.pos += 1;
        }
        let start = self.pos;
        while self.pos < self.text.len() && self.text[self.pos] != b' ' {
            self.pos += 1;
        }
        if start == self.pos {
            return Err(ParseError::Truncated { index: self.index });
        }
        let token = core::str::from_utf8(&self.text[start..self.pos])
            .map_err(|_| ParseError::NotText { index: self.index })?;
        self.index += 1;
        Ok(token)
    }

    /// The next token, which must be `expected`.
    pub fn expect(&mut self, expected: &'static str) -> Result<(), ParseError> {
        let index = self.index;
        let token = self.token()?;
        if token == expected {
            Ok(())
        } else {
            Err(ParseError::Unexpected {
                index,
                expected,
                found: token.to_owned(),
            })
        }
    }

    /// An integer: hex, or decimal with a sign; as i64 so that both u32
    /// and i32 fit.
    pub fn int(&mut self) -> Result<i64, ParseError> {
        let index = self.index;
        let token = self.token()?;
        parse_int(token).ok_or_else(|| ParseError::BadNumber {
            index,
            token: token.to_owned(),
        })
    }

    /// An unsigned integer that must fit in `max`.
    pub fn uint(&mut self, max: u64) -> Result<u64, ParseError> {
        let index = self.index;
        let value = self.int()?;
        u64::try_from(value)
            .ok()
            .filter(|v| *v <= max)
            .ok_or(ParseError::OutOfRange { index, value })
    }

    /// A signed 32-bit integer (hex two's complement or signed decimal).
    pub fn i32(&mut self) -> Result<i32, ParseError> {
        let index = self.index;
        let value = self.int()?;
        if (i64::from(i32::MIN)..=i64::from(u32::MAX)).contains(&value) {
            // Hex tokens are the 32-bit pattern: reinterpret.
            Ok(value as u32 as i32)
        } else {
            Err(ParseError::OutOfRange { index, value })
        }
    }

    /// A REAL: 8 hex digits of the IEEE-754 bits.
    pub fn real(&mut self) -> Result<f32, ParseError> {
        let index = self.index;
        let token = self.token()?;
        u32::from_str_radix(token, 16)
            .ok()
            .filter(|_| token.len() <= 8)
            .map(f32::from_bits)
            .ok_or_else(|| ParseError::BadNumber {
                index,
                token: token.to_owned(),
            })
    }

    /// A flex string: hex length, one space, that many bytes.
    pub fn flex_string(&mut self, max_len: usize) -> Result<String, ParseError> {
        let index = self.index;
        let len = self.uint(max_len as u64)? as usize;
        if len == 0 {
            return Ok(String::new());
        }
        // Exactly one separator after the length, then raw characters.
        if self.pos >= self.text.len() || self.text[self.pos] != b' ' {
            return Err(ParseError::Truncated { index });
        }
        let start = self.pos + 1;
        let end = start + len;
        if end > self.text.len() {
            return Err(ParseError::Truncated { index });
        }
        let text = core::str::from_utf8(&self.text[start..end])
            .map_err(|_| ParseError::NotText { index })?;
        self.pos = end;
        self.index += 1;
        Ok(text.to_owned())
    }
}

/// Parses a CoLa-A integer token.
pub fn parse_int(token: &str) -> Option<i64> {
    match token.as_bytes().first()? {
        b'+' | b'-' => token.parse::<i64>().ok(),
        _ if token.len() <= 8 => i64::from_str_radix(token, 16)
            .ok()
            .filter(|_| token.bytes().all(|b| b.is_ascii_hexdigit())),
        _ => None,
    }
}

/// Hex, upper case, no leading zeros (the device's reply form).
pub fn hex(value: u32) -> String {
    format!("{value:X}")
}

/// A signed value as its 32-bit two's-complement hex.
pub fn hex_i32(value: i32) -> String {
    format!("{:X}", value as u32)
}

/// A REAL as 8 hex digits.
pub fn real(value: f32) -> String {
    format!("{:08X}", value.to_bits())
}

/// A flex string: hex length, space, characters.
pub fn flex_string(text: &str) -> String {
    if text.is_empty() {
        "0".to_owned()
    } else {
        format!("{:X} {text}", text.len())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_in_both_notations() {
        assert_eq!(parse_int("1388"), Some(5000));
        assert_eq!(parse_int("+5000"), Some(5000));
        assert_eq!(parse_int("-450000"), Some(-450_000));
        assert_eq!(parse_int("21D"), Some(541));
        assert_eq!(parse_int("zz"), None);
        assert_eq!(parse_int("+1x"), None);
        assert_eq!(parse_int("123456789"), None);
        let mut c = Cursor::new(b"FFF92230 3F800000");
        assert_eq!(c.i32(), Ok(-450_000));
        assert_eq!(c.real(), Ok(1.0));
        assert_eq!(hex_i32(-450_000), "FFF92230");
        assert_eq!(real(0.1), "3DCCCCCD");
    }

    #[test]
    fn flex_strings_may_contain_spaces() {
        let mut c = Cursor::new(b"B not defined 0 1");
        assert_eq!(c.flex_string(16).as_deref(), Ok("not defined"));
        assert_eq!(c.uint(1), Ok(0));
        assert_eq!(c.uint(1), Ok(1));
        assert!(c.is_empty());
        let mut short = Cursor::new(b"10 abc");
        assert!(matches!(
            short.flex_string(32),
            Err(ParseError::Truncated { .. })
        ));
    }
}
