//! The run's clock. No service reads `Instant::now()` for its logic: it asks
//! a [`Clock`], which is the monotonic wall clock on the vehicle and the
//! simulated clock (published on the `clock` topic by the simulator) in sim.
//! Every sample stamp is in this clock.
use crate::msg::ClockTick;
use crate::topics::CLOCK;
use crate::transport::{Publisher, Subscriber, TransportError};
use core::cell::Cell;
use core::time::Duration;
use iceoryx2::prelude::*;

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

fn duration_ns(d: Duration) -> u64 {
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

/// Simulated time as last published on the `clock` topic. It steps with
/// the simulator's ticks rather than interpolating, so every process sees the
/// same time for the same tick and a paused simulation is really paused.
pub struct SimClock {
    ticks: Subscriber<ClockTick>,
    last: Cell<Option<ClockTick>>,
}

impl SimClock {
    /// Follow the ticks arriving on `ticks`.
    pub fn new(ticks: Subscriber<ClockTick>) -> Self {
        Self {
            ticks,
            last: Cell::new(None),
        }
    }

    /// The last tick seen, if any.
    pub fn last_tick(&self) -> Option<ClockTick> {
        self.refresh();
        self.last.get()
    }

    /// The subscriber, e.g. to wake a wait loop on ticks.
    pub fn subscriber(&self) -> &Subscriber<ClockTick> {
        &self.ticks
    }

    fn refresh(&self) {
        // A receive error leaves the last known time in place: time never
        // jumps back because the transport hiccuped.
        if let Ok(Some(tick)) = self.ticks.poll_latest() {
            self.last.set(Some(tick));
        }
    }
}

impl Clock for SimClock {
    /// Simulated now; 0 before the first tick arrives.
    fn now(&self) -> Stamp {
        self.refresh();
        Stamp(self.last.get().map_or(0, |t| t.header.stamp_ns))
    }
}

/// Owns simulated time: advances it tick by tick and publishes each tick on
/// the `clock` topic. Pacing (how fast ticks follow each other in wall time)
/// is the caller's: the simulator may pace to a time-scale or run lock-step.
pub struct SimClockSource {
    publisher: Publisher<ClockTick>,
    now_ns: u64,
    tick_ns: u64,
    time_scale: f64,
}

impl SimClockSource {
    /// Simulated time starts at `start` and advances by `tick` per
    /// [`SimClockSource::advance`]; `time_scale` is only reported.
    pub fn new(
        node: &Node<ipc::Service>,
        start: Stamp,
        tick: Duration,
        time_scale: f64,
    ) -> Result<Self, TransportError> {
        Ok(Self {
            publisher: Publisher::new(node, &CLOCK)?,
            now_ns: start.ns(),
            tick_ns: duration_ns(tick).max(1),
            time_scale,
        })
    }

    /// Advances by one tick and publishes the new time.
    pub fn advance(&mut self) -> Result<Stamp, TransportError> {
        self.step();
        self.publish()
    }

    /// Advances by one tick without publishing.
    pub fn step(&mut self) {
        self.now_ns = self.now_ns.saturating_add(self.tick_ns);
    }

    /// Publishes the current time.
    pub fn publish(&mut self) -> Result<Stamp, TransportError> {
        let tick = ClockTick {
            wall_ns: MonotonicClock::now_ns(),
            time_scale: self.time_scale,
            tick_ns: self.tick_ns,
            ..ClockTick::default()
        };
        self.publisher.publish(tick, Stamp(self.now_ns))?;
        Ok(Stamp(self.now_ns))
    }

    /// The tick length.
    pub fn tick(&self) -> Duration {
        Duration::from_nanos(self.tick_ns)
    }
}

impl Clock for SimClockSource {
    fn now(&self) -> Stamp {
        Stamp(self.now_ns)
    }
}

/// The clock chosen on the command line (`--clock wall|sim`).
pub enum RunClock {
    /// The monotonic wall clock.
    Wall(MonotonicClock),
    /// The simulator's clock (boxed: it holds a subscriber port).
    Sim(Box<SimClock>),
}

impl Clock for RunClock {
    fn now(&self) -> Stamp {
        match self {
            RunClock::Wall(c) => c.now(),
            RunClock::Sim(c) => c.now(),
        }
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
