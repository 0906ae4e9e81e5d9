//! The LMS-151 driver's link: TCP, the SOPAS session, the scan stream, and
//! what to do when any of it fails. It connects (retrying with exponential
//! back-off while the device is absent or booting), logs in, configures
//! the scan, starts measuring, logs out with `Run`, subscribes to
//! LMDscandata and reads the stream. Silence past the timeout, a dropped
//! connection or a refused command means: close, back off, start again.
//! Malformed telegrams and garbage are counted and skipped, never fatal.
use crate::command::{CLIENT_PASSWORD, Telegram};
use crate::framing::{Framer, FramingStats, frame};
use crate::scandata::ScanData;
use std::io::{ErrorKind, Read, Write};
use std::net::{TcpStream, ToSocketAddrs};
use std::time::{Duration, Instant};

/// Link settings.
#[derive(Debug, Clone)]
pub struct DriverConfig {
    /// `host:port` of the device.
    pub device: String,
    /// Scan frequency, 1/100 Hz: 2500 (with 0.25 deg) or 5000 (0.5 deg).
    pub frequency: u32,
    /// Waiting for one reply.
    pub reply_timeout: Duration,
    /// No scan for this long while streaming means the link is dead.
    pub silence_timeout: Duration,
    /// First back-off after a failure; doubles up to `backoff_max`.
    pub backoff_min: Duration,
    /// Longest back-off.
    pub backoff_max: Duration,
    /// Waiting for the device to report "ready for measurement" (it can
    /// take tens of seconds after power-up).
    pub ready_timeout: Duration,
}

impl DriverConfig {
    /// Defaults for `device` at 25 Hz.
    pub fn new(device: &str) -> Self {
        Self {
            device: device.to_owned(),
            frequency: 2500,
            reply_timeout: Duration::from_secs(5),
            // Three periods at 25 Hz plus margin, like the reference drivers.
            silence_timeout: Duration::from_millis(500),
            backoff_min: Duration::from_millis(100),
            backoff_max: Duration::from_secs(5),
            ready_timeout: Duration::from_secs(30),
        }
    }
}

/// What the link has seen.
#[derive(Debug, Default, Clone, Copy, PartialEq, Eq)]
pub struct DriverStats {
    /// Successful sessions (connect + configure).
    pub sessions: u64,
    /// Failed connection attempts.
    pub connect_failures: u64,
    /// Sessions lost (timeouts, resets, refused commands).
    pub sessions_lost: u64,
    /// Scans delivered.
    pub scans: u64,
    /// Telegrams that did not parse.
    pub malformed: u64,
    /// Framing counters (garbage, truncated, oversized).
    pub framing: FramingStats,
}

impl DriverStats {
    /// Everything that went wrong, as events, for a heartbeat's error
    /// counter (garbage is counted in bytes, separately).
    pub fn errors(&self) -> u64 {
        self.connect_failures
            + self.sessions_lost
            + self.malformed
            + self.framing.truncated
            + self.framing.oversized
    }
}

/// Why a session ended.
#[derive(Debug, thiserror::Error)]
pub enum LinkError {
    /// Socket trouble.
    #[error("i/o: {0}")]
    Io(#[from] std::io::Error),
    /// No reply, or no scan, in time.
    #[error("timed out waiting for {0}")]
    Timeout(&'static str),
    /// The device refused a command.
    #[error("{command} refused: {reply}")]
    Refused {
        /// The command.
        command: &'static str,
        /// The reply.
        reply: String,
    },
    /// The caller asked to stop.
    #[error("stopped")]
    Stopped,
}

/// The caller's side of the link.
pub trait Events {
    /// A scan arrived at `received`.
    fn scan(&mut self, scan: &ScanData, received: Instant);
    /// Called at least every 100 ms; return false to stop the driver.
    fn idle(&mut self, stats: &DriverStats) -> bool;
}

/// The link.
pub struct Driver {
    config: DriverConfig,
    stats: DriverStats,
    framer: Framer,
}

const POLL: Duration = Duration::from_millis(20);

impl Driver {
    /// A driver for `config.device`.
    pub fn new(config: DriverConfig) -> Self {
        Self {
            config,
            stats: DriverStats::default(),
            framer: Framer::new(),
        }
    }

    /// Counters.
    pub fn stats(&self) -> DriverStats {
        let mut s = self.stats;
        s.framing = self.framer.stats();
        s
    }

    /// Runs until `events.idle` returns false.
    pub fn run(&mut self, events: &mut dyn Events) {
        let mut backoff = self.config.backoff_min;
        loop {
            match self.connect(events) {
                Ok(stream) => {
                    let result = self.session(stream, events);
                    match result {
                        Err(LinkError::Stopped) => return,
                        Err(e) => {
                            self.stats.sessions_lost += 1;
                            tracing::warn!(device = %self.config.device, "session lost: {e}");
                        }
                        Ok(()) => {}
                    }
                    backoff = self.config.backoff_min;
                }
                Err(LinkError::Stopped) => return,
                Err(e) => {
                    self.stats.connect_failures += 1;
                    if self.stats.connect_failures.is_power_of_two() {
                        tracing::warn!(device = %self.config.device, failures = self.stats.connect_failures, "cannot connect: {e}");
                    }
                }
            }
            // Back off, still answering the caller's idle calls.
            let until = Instant::now() + backoff;
            while Instant::now() < until {
                if !events.idle(&self.stats()) {
                    return;
                }
                std::thread::sleep(POLL.min(until.saturating_duration_since(Instant::now())));
            }
            backoff = (backoff * 2).min(self.config.backoff_max);
        }
    }

    fn connect(&mut self, events: &mut dyn Events) -> Result<TcpStream, LinkError> {
        if !events.idle(&self.stats()) {
            return Err(LinkError::Stopped);
        }
        let addr = self
            .config
            .device
            .to_socket_addrs()?
            .next()
            .ok_or(LinkError::Timeout("an address"))?;
        let stream = TcpStream::connect_timeout(&addr, Duration::from_secs(1))?;
        stream.set_nodelay(true)?;
        stream.set_read_timeout(Some(POLL))?;
        self.framer.reset();
        Ok(stream)
    }

    fn session(&mut self, mut stream: TcpStream, events: &mut dyn Events) -> Result<(), LinkError> {
        let res = if self.config.frequency == 5000 {
            "+5000"
        } else {
            "+2500"
        };
        let freq = format!("+{}", self.config.frequency);
        self.request(
            &mut stream,
            events,
            &format!("sMN SetAccessMode 03 {CLIENT_PASSWORD}"),
            "sAN",
            "SetAccessMode",
            "SetAccessMode",
            |p| p == b"1",
        )?;
        self.request(
            &mut stream,
            events,
            &format!("sMN mLMPsetscancfg {freq} +1 {res} -450000 +2250000"),
            "sAN",
            "mLMPsetscancfg",
            "mLMPsetscancfg",
            |p| p.starts_with(b"0 "),
        )?;
        self.request(
            &mut stream,
            events,
            "sWN LMDscandatacfg 01 00 1 1 0 00 00 0 0 0 0 +1",
            "sWA",
            "LMDscandatacfg",
            "LMDscandatacfg",
            |_| true,
        )?;
        self.request(
            &mut stream,
            events,
            "sMN LMCstartmeas",
            "sAN",
            "LMCstartmeas",
            "LMCstartmeas",
            |p| p == b"0",
        )?;
        let ready_by = Instant::now() + self.config.ready_timeout;
        loop {
            let ready = self.request(
                &mut stream,
                events,
                "sRN STlms",
                "sRA",
                "STlms",
                "STlms",
                |_| true,
            )?;
            if ready.starts_with(b"7") {
                break;
            }
            if Instant::now() > ready_by {
                return Err(LinkError::Timeout("the device to become ready"));
            }
            std::thread::sleep(Duration::from_millis(200));
        }
        self.request(&mut stream, events, "sMN Run", "sAN", "Run", "Run", |p| {
            p == b"1"
        })?;
        self.request(
            &mut stream,
            events,
            "sEN LMDscandata 1",
            "sEA",
            "LMDscandata",
            "sEN LMDscandata",
            |p| p == b"1",
        )?;
        self.stats.sessions += 1;
        tracing::info!(device = %self.config.device, "streaming");
        self.stream(&mut stream, events)
    }

    /// Sends `request` and waits for the reply of `kind` `name`, skipping
    /// anything else (scans in particular). Returns its parameters.
    #[allow(clippy::too_many_arguments)]
    fn request(
        &mut self,
        stream: &mut TcpStream,
        events: &mut dyn Events,
        request: &str,
        kind: &str,
        name: &str,
        label: &'static str,
        accept: impl Fn(&[u8]) -> bool,
    ) -> Result<Vec<u8>, LinkError> {
        stream.write_all(&frame(request))?;
        let deadline = Instant::now() + self.config.reply_timeout;
        let mut buf = [0u8; 8192];
        loop {
            let mut reply: Option<Result<Vec<u8>, String>> = None;
            match stream.read(&mut buf) {
                Ok(0) => return Err(LinkError::Io(ErrorKind::ConnectionReset.into())),
                Ok(n) => self.framer.push(&buf[..n], |payload| {
                    if reply.is_some() {
                        return;
                    }
                    if let Ok(t) = Telegram::split(payload) {
                        if t.kind == kind && t.name == name {
                            reply = Some(if accept(t.params) {
                                Ok(t.params.to_vec())
                            } else {
                                Err(String::from_utf8_lossy(payload).into_owned())
                            });
                        } else if t.kind == "sFA" {
                            reply = Some(Err(String::from_utf8_lossy(payload).into_owned()));
                        }
                    }
                }),
                Err(e)
                    if matches!(
                        e.kind(),
                        ErrorKind::WouldBlock | ErrorKind::TimedOut | ErrorKind::Interrupted
                    ) => {}
                Err(e) => return Err(e.into()),
            }
            match reply {
                Some(Ok(params)) => return Ok(params),
                Some(Err(reply)) => {
                    return Err(LinkError::Refused {
                        command: label,
                        reply,
                    });
                }
                None => {}
            }
            if !events.idle(&self.stats()) {
                return Err(LinkError::Stopped);
            }
            if Instant::now() > deadline {
                return Err(LinkError::Timeout(label));
            }
        }
    }

    fn stream(&mut self, stream: &mut TcpStream, events: &mut dyn Events) -> Result<(), LinkError> {
        let mut buf = vec![0u8; 64 * 1024];
        let mut last_scan = Instant::now();
        loop {
            match stream.read(&mut buf) {
                Ok(0) => return Err(LinkError::Io(ErrorKind::ConnectionReset.into())),
                Ok(n) => {
                    let received = Instant::now();
                    let mut malformed = 0;
                    let mut scans = 0;
                    self.framer.push(&buf[..n], |payload| {
                        if !payload.starts_with(b"sSN LMDscandata ") {
                            return; // late replies, other events: not ours
                        }
                        match ScanData::parse(payload) {
                            Ok(scan) => {
                                scans += 1;
                                events.scan(&scan, received);
                            }
                            Err(e) => {
                                malformed += 1;
                                tracing::debug!("malformed scan telegram: {e}");
                            }
                        }
                    });
                    self.stats.scans += scans;
                    self.stats.malformed += malformed;
                    if scans > 0 {
                        last_scan = received;
                    }
                }
                Err(e)
                    if matches!(
                        e.kind(),
                        ErrorKind::WouldBlock | ErrorKind::TimedOut | ErrorKind::Interrupted
                    ) => {}
                Err(e) => return Err(e.into()),
            }
            if !events.idle(&self.stats()) {
                // Leave the device quiet for the next client.
                let _ = stream.write_all(&frame("sEN LMDscandata 0"));
                return Err(LinkError::Stopped);
            }
            if last_scan.elapsed() > self.config.silence_timeout {
                return Err(LinkError::Timeout("scans"));
            }
        }
    }
}
