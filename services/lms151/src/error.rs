//! Why a telegram could not be read. Every variant says where (the token
//! index) and what was found, so a log line is enough to find the fault.
/// A CoLa-A telegram that does not parse.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ParseError {
    /// The telegram ended before token `index`.
    #[error("telegram ends before token {index}")]
    Truncated {
        /// Token index.
        index: usize,
    },
    /// Token `index` is not text.
    #[error("token {index} is not ASCII text")]
    NotText {
        /// Token index.
        index: usize,
    },
    /// Token `index` is not a number.
    #[error("token {index} {token:?} is not a CoLa-A number")]
    BadNumber {
        /// Token index.
        index: usize,
        /// The token.
        token: String,
    },
    /// Token `index` is out of range for its field.
    #[error("token {index}: value {value} out of range")]
    OutOfRange {
        /// Token index.
        index: usize,
        /// The value.
        value: i64,
    },
    /// Token `index` is not what the format requires.
    #[error("token {index}: expected {expected:?}, found {found:?}")]
    Unexpected {
        /// Token index.
        index: usize,
        /// What the format requires.
        expected: &'static str,
        /// What was there.
        found: String,
    },
    /// Tokens left over after the telegram's last field.
    #[error("{extra} unexpected token(s) after the end, from token {index}")]
    TrailingTokens {
        /// Index of the first extra token.
        index: usize,
        /// How many bytes were left.
        extra: usize,
    },
}
