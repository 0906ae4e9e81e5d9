//! ISO 8601 UTC timestamps for message headers, without a date crate: the
//! headers only ever need "now" in one fixed format.
use std::time::{SystemTime, UNIX_EPOCH};

/// Formats nanoseconds since the Unix epoch as `YYYY-MM-DDTHH:MM:SS.mmmZ`
/// (milliseconds truncated, not rounded, so a stamp never lies in the future).
pub fn iso8601_utc(unix_ns: u128) -> String {
    let millis = (unix_ns / 1_000_000) % 1000;
    let secs = unix_ns / 1_000_000_000;
    let (year, month, day) = civil_from_days(secs / 86_400);
    let sod = secs % 86_400;
    format!(
        "{year:04}-{month:02}-{day:02}T{:02}:{:02}:{:02}.{millis:03}Z",
        sod / 3600,
        (sod / 60) % 60,
        sod % 60
    )
}

/// The current wall-clock time as [`iso8601_utc`]; a clock set before 1970
/// yields the epoch rather than failing.
pub fn now_iso8601() -> String {
    let ns = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map(|d| d.as_nanos())
        .unwrap_or(0);
    iso8601_utc(ns)
}

/// Days since 1970-01-01 to (year, month, day) in the proleptic Gregorian
/// calendar: H. Hinnant's `civil_from_days`, restricted to dates after the
/// epoch so everything stays unsigned.
fn civil_from_days(days: u128) -> (u128, u128, u128) {
    // Shift the epoch to 0000-03-01 so leap days fall at the end of a year.
    let z = days + 719_468;
    let era = z / 146_097;
    let doe = z % 146_097; // day of era, 0..=146096
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365; // 0..=399
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100); // day of year from March 1st
    let mp = (5 * doy + 2) / 153; // month from March, 0..=11
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + u128::from(month <= 2);
    (year, month, day)
}

#[cfg(test)]
mod tests {
    use super::*;

    const S: u128 = 1_000_000_000;

    #[test]
    fn known_dates() {
        assert_eq!(iso8601_utc(0), "1970-01-01T00:00:00.000Z");
        assert_eq!(iso8601_utc(951_782_400 * S), "2000-02-29T00:00:00.000Z");
        assert_eq!(iso8601_utc(1_709_251_199 * S), "2024-02-29T23:59:59.000Z");
        assert_eq!(
            iso8601_utc(1_797_165_296 * S + 789_654_321),
            "2026-12-13T12:34:56.789Z"
        );
        // 2100 is not a leap year.
        assert_eq!(iso8601_utc(4_107_542_400 * S), "2100-03-01T00:00:00.000Z");
        assert_eq!(iso8601_utc(4_107_542_399 * S), "2100-02-28T23:59:59.000Z");
    }

    #[test]
    fn milliseconds_truncate() {
        assert_eq!(iso8601_utc(999_999_999), "1970-01-01T00:00:00.999Z");
        assert_eq!(iso8601_utc(86_400 * S - 1), "1970-01-01T23:59:59.999Z");
    }

    #[test]
    fn now_has_the_fixed_shape() {
        let now = now_iso8601();
        assert_eq!(now.len(), 24, "{now}");
        assert!(now.ends_with('Z') && now.as_bytes()[10] == b'T', "{now}");
        assert!(now.as_str() > "2024-01-01", "{now}");
    }
}
