//! The NAV-200 driver's link: open the port (retrying while it is absent),
//! enter standby, then positioning with a sliding mean, then poll the
//! position. Replies are checked (length, BCC) by the framer, which
//! resynchronises on garbage; a timeout or an error reply is reported, never
//! turned into a stale position; repeated timeouts re-run the set-up, and a
//! vanished port is reopened.
use crate::frame::{Frame, Framer, FramerStats};
use crate::message::{Position, Reply, Request};
use crate::serial::{open_port, wait_readable};
use std::fs::File;
use std::io::{Read, Write};
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// Link settings.
#[derive(Debug, Clone)]
pub struct DriverConfig {
    /// The serial port.
    pub port: PathBuf,
    /// Waiting for one reply (the device answers once per ~125 ms cycle).
    pub reply_timeout: Duration,
    /// Consecutive timeouts before the set-up is run again.
    pub timeouts_before_reinit: u32,
    /// Sliding mean the device averages over (PN).
    pub sliding_mean: u8,
    /// First wait before reopening a port that failed; doubles up to
    /// `backoff_max`.
    pub backoff_min: Duration,
    /// Longest wait before reopening.
    pub backoff_max: Duration,
}

impl DriverConfig {
    /// The link a parameter file's `[nav200]` gives, on `port`.
    pub fn from_params(port: PathBuf, p: &agv_shared::params::Nav200Params) -> Self {
        Self {
            port,
            reply_timeout: Duration::from_millis(p.reply_timeout_ms),
            timeouts_before_reinit: p.timeouts_before_reinit,
            sliding_mean: p.sliding_mean,
            backoff_min: Duration::from_millis(p.backoff_min_ms),
            backoff_max: Duration::from_millis(p.backoff_max_ms),
        }
    }

    /// The default `[nav200]` on `port`.
    pub fn new(port: PathBuf) -> Self {
        Self::from_params(port, &agv_shared::params::Nav200Params::default())
    }
}

/// What one poll gave.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Poll {
    /// A reply, valid or "no position" (check `Position::is_valid`).
    Position(Position),
    /// No reply in time.
    Timeout,
    /// The device answered with an error.
    Error,
}

/// Counters.
#[derive(Debug, Default, Clone, Copy, PartialEq, Eq)]
pub struct DriverStats {
    /// Positions received.
    pub positions: u64,
    /// Requests without a reply in time.
    pub timeouts: u64,
    /// Error replies.
    pub device_errors: u64,
    /// Port opens that failed.
    pub open_failures: u64,
    /// Framing counters.
    pub framing: FramerStats,
}

impl DriverStats {
    /// Failure events, for a heartbeat.
    pub fn errors(&self) -> u64 {
        self.timeouts + self.device_errors + self.open_failures + self.framing.bad_checksums
    }
}

/// The caller's side.
pub trait Events {
    /// One poll's outcome; `requested` and `received` bracket the
    /// measurement.
    fn poll(&mut self, outcome: Poll, requested: Instant, received: Instant, stats: &DriverStats);
    /// Called at least every 100 ms; false stops the driver.
    fn idle(&mut self, stats: &DriverStats) -> bool;
}

/// The link.
pub struct Driver {
    config: DriverConfig,
    framer: Framer,
    stats: DriverStats,
}

impl Driver {
    /// A driver for `config.port`.
    pub fn new(config: DriverConfig) -> Self {
        Self {
            config,
            framer: Framer::new(),
            stats: DriverStats::default(),
        }
    }

    /// Counters.
    pub fn stats(&self) -> DriverStats {
        DriverStats {
            framing: self.framer.stats(),
            ..self.stats
        }
    }

    /// Runs until `events.idle` returns false.
    pub fn run(&mut self, events: &mut dyn Events) {
        let mut backoff = self.config.backoff_min;
        loop {
            if !events.idle(&self.stats()) {
                return;
            }
            match open_port(&self.config.port, Duration::from_millis(100)) {
                Ok(port) => {
                    backoff = self.config.backoff_min;
                    match self.session(port, events) {
                        Ok(()) => return,
                        Err(e) => {
                            tracing::warn!(port = %self.config.port.display(), "link lost: {e}")
                        }
                    }
                }
                Err(e) => {
                    self.stats.open_failures += 1;
                    if self.stats.open_failures.is_power_of_two() {
                        tracing::warn!(port = %self.config.port.display(), "cannot open: {e}");
                    }
                }
            }
            let until = Instant::now() + backoff;
            while Instant::now() < until {
                if !events.idle(&self.stats()) {
                    return;
                }
                std::thread::sleep(Duration::from_millis(20));
            }
            backoff = (backoff * 2).min(self.config.backoff_max);
        }
    }

    /// Set-up then polling; Ok(()) when asked to stop, Err when the port
    /// failed.
    fn session(&mut self, mut port: File, events: &mut dyn Events) -> std::io::Result<()> {
        'setup: loop {
            for request in [
                Request::Standby,
                Request::PositioningMean(self.config.sliding_mean),
            ] {
                match self.transact(&mut port, request, events)? {
                    Some(Reply::Ack { .. }) => {}
                    Some(Reply::Error { .. }) => self.stats.device_errors += 1,
                    None if !events.idle(&self.stats()) => return Ok(()),
                    _ => continue 'setup,
                }
            }
            let mut timeouts = 0;
            loop {
                if !events.idle(&self.stats()) {
                    return Ok(());
                }
                let requested = Instant::now();
                let outcome = match self.transact(&mut port, Request::GetPosition, events)? {
                    Some(Reply::Position(p)) => {
                        timeouts = 0;
                        self.stats.positions += 1;
                        Poll::Position(p)
                    }
                    Some(Reply::Error { .. }) => {
                        self.stats.device_errors += 1;
                        Poll::Error
                    }
                    _ => {
                        timeouts += 1;
                        self.stats.timeouts += 1;
                        Poll::Timeout
                    }
                };
                events.poll(outcome, requested, Instant::now(), &self.stats());
                if timeouts >= self.config.timeouts_before_reinit {
                    continue 'setup;
                }
                if outcome == Poll::Error {
                    continue 'setup;
                }
            }
        }
    }

    /// Sends `request`, returns the first reply frame (None on timeout).
    fn transact(
        &mut self,
        port: &mut File,
        request: Request,
        events: &mut dyn Events,
    ) -> std::io::Result<Option<Reply>> {
        // Whatever is still on the line belongs to an older exchange.
        self.framer.clear();
        let bytes = request
            .frame()
            .encode()
            .map_err(|e| std::io::Error::other(e.to_string()))?;
        port.write_all(&bytes)?;
        let deadline = Instant::now() + self.config.reply_timeout;
        let mut buf = [0u8; 512];
        while Instant::now() < deadline {
            // Every pass, not only when the line is quiet: a reply that
            // trickles in over the whole timeout must not starve the
            // heartbeat (a loaded machine got the driver killed as hung).
            if !events.idle(&self.stats()) {
                return Ok(None);
            }
            if !wait_readable(port, Duration::from_millis(50))? {
                continue;
            }
            let n = match port.read(&mut buf) {
                Ok(0) => continue,
                Ok(n) => n,
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
                Err(e) => return Err(e),
            };
            let mut reply: Option<Frame> = None;
            self.framer.push(&buf[..n], |f| {
                if reply.is_none() {
                    reply = Some(f);
                }
            });
            if let Some(f) = reply {
                return Ok(Reply::parse(&f));
            }
        }
        Ok(None)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_the_figures_the_driver_was_tuned_with() {
        let c = DriverConfig::new(PathBuf::from("/dev/ttyUSB0"));
        assert_eq!((c.sliding_mean, c.timeouts_before_reinit), (4, 3));
        assert_eq!(c.reply_timeout, Duration::from_millis(500));
        assert_eq!(
            (c.backoff_min, c.backoff_max),
            (Duration::from_millis(100), Duration::from_secs(2))
        );
    }
}
