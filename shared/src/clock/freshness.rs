//! How old a sample is against its deadline.
use super::stamp::Stamp;
use core::time::Duration;

/// How old a sample is against its deadline.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Freshness {
    /// Younger than the deadline.
    Fresh {
        /// Its age.
        age: Duration,
    },
    /// Older than the deadline: treat as missing.
    Stale {
        /// Its age.
        age: Duration,
    },
    /// Never received.
    Missing,
}

impl Freshness {
    /// True only for [`Freshness::Fresh`].
    pub fn is_fresh(self) -> bool {
        matches!(self, Freshness::Fresh { .. })
    }
}

/// Judges a sample stamped `stamp` at `now` against `max_age`. A stamp a
/// little ahead of `now` (another process read the clock later) counts as
/// age zero.
pub fn freshness(stamp: Option<Stamp>, now: Stamp, max_age: Duration) -> Freshness {
    match stamp {
        None => Freshness::Missing,
        Some(stamp) => {
            let age = now.since(stamp);
            if age <= max_age {
                Freshness::Fresh { age }
            } else {
                Freshness::Stale { age }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn freshness_compares_age_with_deadline() {
        let deadline = Duration::from_millis(100);
        assert_eq!(freshness(None, Stamp(0), deadline), Freshness::Missing);
        assert_eq!(
            freshness(Some(Stamp(0)), Stamp(100_000_000), deadline),
            Freshness::Fresh { age: deadline }
        );
        assert_eq!(
            freshness(Some(Stamp(0)), Stamp(100_000_001), deadline),
            Freshness::Stale {
                age: Duration::from_nanos(100_000_001)
            }
        );
        assert!(freshness(Some(Stamp(5)), Stamp(1), deadline).is_fresh());
    }
}
