//! Stamps in the run's clock, and the clocks that need no transport.
use core::cell::Cell;
use core::time::Duration;

/// A point in the run's clock, ns.
#[derive(Debug, Default, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Stamp(pub u64);

impl Stamp {
    /// From nanoseconds.
    pub const fn from_ns(ns: u64) -> Self {
        Self(ns)
    }
    /// Nanoseconds.
    pub const fn ns(self) -> u64 {
        self.0
    }
    /// Seconds, for arithmetic in algorithms.
    pub fn secs_f64(self) -> f64 {
        self.0 as f64 * 1e-9
    }
    /// `self + d`, saturating.
    pub fn after(self, d: Duration) -> Self {
        Self(self.0.saturating_add(duration_ns(d)))
    }
    /// Time from `earlier` to `self`; zero if `earlier` is later.
    pub fn since(self, earlier: Stamp) -> Duration {
        Duration::from_nanos(self.0.saturating_sub(earlier.0))
    }
}

pub(super) fn duration_ns(d: Duration) -> u64 {
    u64::try_from(d.as_nanos()).unwrap_or(u64::MAX)
}

/// The one time interface every service uses.
pub trait Clock {
    /// Now, in the run's clock.
    fn now(&self) -> Stamp;
}

/// CLOCK_MONOTONIC: the same clock in every process on the host, so stamps
/// from different processes compare.
#[derive(Debug, Default, Clone, Copy)]
pub struct MonotonicClock;

impl MonotonicClock {
    /// CLOCK_MONOTONIC in ns.
    pub fn now_ns() -> u64 {
        let mut ts = libc::timespec {
            tv_sec: 0,
            tv_nsec: 0,
        };
        // SAFETY: `ts` is a valid timespec; CLOCK_MONOTONIC always exists on Linux.
        unsafe { libc::clock_gettime(libc::CLOCK_MONOTONIC, &mut ts) };
        (ts.tv_sec as u64)
            .saturating_mul(1_000_000_000)
            .saturating_add(ts.tv_nsec as u64)
    }
}

impl Clock for MonotonicClock {
    fn now(&self) -> Stamp {
        Stamp(Self::now_ns())
    }
}

/// A hand-advanced clock for tests and the in-process simulation.
#[derive(Debug, Default)]
pub struct ManualClock(Cell<u64>);

impl ManualClock {
    /// A clock at `start`.
    pub fn new(start: Stamp) -> Self {
        Self(Cell::new(start.0))
    }
    /// Move forward by `d`.
    pub fn advance(&self, d: Duration) {
        self.0.set(self.0.get().saturating_add(duration_ns(d)));
    }
    /// Jump to `t` (may go backwards: tests of out-of-order input need it).
    pub fn set(&self, t: Stamp) {
        self.0.set(t.0);
    }
}

impl Clock for ManualClock {
    fn now(&self) -> Stamp {
        Stamp(self.0.get())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn monotonic_clock_never_goes_back() {
        let clock = MonotonicClock;
        let a = clock.now();
        let b = clock.now();
        assert!(b >= a);
        assert!(a.ns() > 0);
    }

    #[test]
    fn manual_clock_moves_only_when_told() {
        let clock = ManualClock::new(Stamp::from_ns(5));
        assert_eq!(clock.now(), Stamp(5));
        clock.advance(Duration::from_millis(1));
        assert_eq!(clock.now(), Stamp(1_000_005));
        clock.set(Stamp(3));
        assert_eq!(clock.now(), Stamp(3));
    }

    #[test]
    fn stamp_arithmetic_saturates() {
        assert_eq!(
            Stamp(u64::MAX).after(Duration::from_secs(1)),
            Stamp(u64::MAX)
        );
        assert_eq!(Stamp(1).since(Stamp(10)), Duration::ZERO);
        assert_eq!(Stamp(10).since(Stamp(1)), Duration::from_nanos(9));
    }
}
