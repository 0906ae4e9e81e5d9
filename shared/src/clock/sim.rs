//! Simulated time, carried on the `clock` topic, and the clock chosen on the
//! command line.
use super::stamp::{Clock, MonotonicClock, Stamp, duration_ns};
use crate::msg::ClockTick;
use crate::topics::CLOCK;
use crate::transport::error::TransportError;
use crate::transport::publisher::Publisher;
use crate::transport::subscriber::Subscriber;
use core::cell::Cell;
use core::time::Duration;
use iceoryx2::prelude::*;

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
