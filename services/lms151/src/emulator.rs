//! An LMS-151 on loopback TCP, speaking CoLa-A as the device does: login,
//! scan configuration (25 Hz at 0.25 deg or 50 Hz at 0.5 deg, the only
//! pairs an LMS1xx accepts), output range, data content, start/stop
//! measurement, status, `Run`, polled and streamed LMDscandata, and `sFA`
//! for what it does not accept. The ranges come from a [`ScanSource`]: a
//! synthetic one here, the simulated world's raycast later. Time comes
//! from a [`RunClock`]: wall time standing alone, the simulation's time in
//! the world, so the device scans at 25 Hz of *simulated* time whatever
//! the time-scale.
use crate::command::{CLIENT_PASSWORD, SERVICE_PASSWORD, Telegram, error_reply, sopas_error};
use crate::framing::{Framer, frame};
use crate::scandata::{Channel, ScanData};
use crate::values::{hex, hex_i32};
use std::io::{ErrorKind, Read, Write};
use std::net::{TcpListener, TcpStream};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

/// First beam of the LMS1xx, 1/10000 deg (LMS frame).
pub const START_ANGLE: i32 = -450_000;
/// Last beam, 1/10000 deg.
pub const STOP_ANGLE: i32 = 2_250_000;

/// The run's time since the emulator started.
pub type RunClock<'a> = &'a (dyn Fn() -> Duration + Send + Sync);

/// Distances for one scan.
pub trait ScanSource: Send {
    /// Writes `ranges_mm.len()` distances (mm; 0 = no echo) for beams at
    /// `first_deg + i * step_deg` in the LMS frame (90 deg ahead), as the
    /// world was at `measured` (the device clock's time the telegram gives
    /// for the scan: a scan sent late, caught up, is of its own moment).
    fn fill(
        &mut self,
        scan_index: u64,
        measured: Duration,
        first_deg: f64,
        step_deg: f64,
        ranges_mm: &mut [u16],
    );
}

/// Every beam at the same distance.
#[derive(Debug, Clone, Copy)]
pub struct UniformSource(pub u16);

impl ScanSource for UniformSource {
    fn fill(&mut self, _: u64, _: Duration, _: f64, _: f64, ranges_mm: &mut [u16]) {
        ranges_mm.fill(self.0);
    }
}

/// Fault injection, for tests of the driver's robustness.
#[derive(Debug, Clone, Copy, Default)]
pub struct Faults {
    /// Before every n-th scan: junk bytes and a frame cut short.
    pub garbage_every: Option<u64>,
}

/// The device's state across connections.
#[derive(Debug, Clone)]
pub struct Device {
    /// Serial number.
    pub serial: u32,
    /// Scan frequency, 1/100 Hz.
    pub frequency: u32,
    /// Angular resolution, 1/10000 deg.
    pub resolution: u32,
    measuring: bool,
    telegram_counter: u16,
    scan_counter: u16,
}

impl Default for Device {
    fn default() -> Self {
        Self {
            serial: 0x0100_0151,
            frequency: 2500,
            resolution: 2500,
            measuring: false,
            telegram_counter: 0,
            scan_counter: 0,
        }
    }
}

/// One client's session state.
#[derive(Debug, Default, Clone)]
pub struct Session {
    /// User level logged in (0 = none).
    pub level: u8,
    /// Whether LMDscandata is streamed to this client.
    pub streaming: bool,
}

impl Device {
    /// Beams at the current resolution over -45..225 deg.
    pub fn beams(&self) -> usize {
        ((STOP_ANGLE - START_ANGLE) as u32 / self.resolution) as usize + 1
    }

    /// The scan period.
    pub fn period(&self) -> Duration {
        Duration::from_secs_f64(100.0 / f64::from(self.frequency))
    }

    /// The next scan telegram from `source`, transmitted at `now` (the
    /// device's microsecond clock, which wraps after about 71 minutes).
    pub fn scan(&mut self, source: &mut dyn ScanSource, streamed: bool, now: Duration) -> String {
        self.scan_data(source, streamed, now).format()
    }

    /// The next scan as the device's telegram content, before encoding:
    /// what the reference simulation hands the driver's conversion.
    pub fn scan_data(
        &mut self,
        source: &mut dyn ScanSource,
        streamed: bool,
        now: Duration,
    ) -> ScanData {
        let n = self.beams();
        let mut ranges = vec![0u16; n];
        source.fill(
            u64::from(self.scan_counter),
            now,
            f64::from(START_ANGLE) / 10_000.0,
            f64::from(self.resolution) / 10_000.0,
            &mut ranges,
        );
        self.telegram_counter = self.telegram_counter.wrapping_add(1);
        self.scan_counter = self.scan_counter.wrapping_add(1);
        // The source casts the whole sweep at `now`, so the telegram says
        // it was measured then: a real device's first beam is ~0.75 of a
        // period older than its transmission, and saying so here made
        // every emulated scan 30 ms older than its content (the driver
        // stamps by what the telegram says, `device_clock::DeviceClock`).
        let now_us = now.as_micros() as u32;
        ScanData {
            streamed,
            version: 1,
            device_number: 1,
            serial: self.serial,
            status: [0, 0],
            telegram_counter: self.telegram_counter,
            scan_counter: self.scan_counter,
            time_since_start_us: now_us,
            time_of_transmission_us: now_us,
            inputs: [0, 0],
            outputs: [7, 0],
            reserved: 0,
            scan_frequency: self.frequency,
            measurement_frequency: 360,
            encoders: Vec::new(),
            channels16: vec![Channel {
                content: "DIST1".into(),
                scale: 1.0,
                offset: 0.0,
                start_angle: START_ANGLE,
                angle_step: self.resolution as u16,
                values: ranges,
            }],
            channels8: Vec::new(),
            position: None,
            name: None,
            comment: None,
            time: None,
            event: None,
        }
    }

    /// The reply to one request (none for telegrams that want none).
    pub fn respond(
        &mut self,
        session: &mut Session,
        payload: &[u8],
        source: &mut dyn ScanSource,
        now: Duration,
    ) -> Option<String> {
        let Ok(t) = Telegram::split(payload) else {
            return Some(error_reply(sopas_error::COLA_A_INVALID_CHARACTER));
        };
        let mut p = t.cursor();
        let logged_in = session.level >= 3;
        let reply = match (t.kind, t.name) {
            ("sMN", "SetAccessMode") => {
                let level = p.uint(4).unwrap_or(0);
                let password = p.token();
                let ok = match (level, password) {
                    (3, Ok(pw)) => pw == CLIENT_PASSWORD,
                    (4, Ok(pw)) => pw == SERVICE_PASSWORD,
                    _ => false,
                };
                if ok {
                    session.level = level as u8;
                }
                format!("sAN SetAccessMode {}", u8::from(ok))
            }
            ("sRN", "LMPscancfg") => format!("sRA LMPscancfg {}", self.scan_config()),
            ("sMN", "mLMPsetscancfg") if !logged_in => {
                error_reply(sopas_error::METHOD_ACCESS_DENIED)
            }
            ("sMN", "mLMPsetscancfg") => {
                let (Ok(freq), Ok(_sectors), Ok(res)) = (p.int(), p.int(), p.int()) else {
                    return Some(error_reply(sopas_error::BUFFER_UNDERFLOW));
                };
                let status = match (freq, res) {
                    (2500, 2500) | (5000, 5000) => 0,
                    (2500 | 5000, _) => 2,
                    (_, 2500 | 5000) => 1,
                    _ => 3,
                };
                if status == 0 {
                    self.frequency = freq as u32;
                    self.resolution = res as u32;
                }
                format!("sAN mLMPsetscancfg {status} {}", self.scan_config())
            }
            ("sRN", "LMPoutputRange") => format!("sRA LMPoutputRange 1 {}", self.scan_area()),
            ("sWN", "LMPoutputRange") | ("sWN", "LMDscandatacfg") if !logged_in => {
                error_reply(sopas_error::VARIABLE_WRITE_ACCESS_DENIED)
            }
            ("sWN", "LMPoutputRange") => "sWA LMPoutputRange".into(),
            ("sWN", "LMDscandatacfg") => "sWA LMDscandatacfg".into(),
            ("sRN", "LMDscandatacfg") => "sRA LMDscandatacfg 1 0 0 0 0 0 0 0 0 0 0 1".into(),
            ("sMN", "LMCstartmeas") => {
                self.measuring = true;
                "sAN LMCstartmeas 0".into()
            }
            ("sMN", "LMCstopmeas") => {
                self.measuring = false;
                "sAN LMCstopmeas 0".into()
            }
            ("sRN", "STlms") => format!(
                "sRA STlms {} 0 8 00:00:00 8 01.01.06 0 0 0",
                if self.measuring { 7 } else { 3 }
            ),
            ("sRN", "SCdevicestate") => "sRA SCdevicestate 1".into(),
            ("sMN", "Run") => {
                session.level = 0;
                "sAN Run 1".into()
            }
            ("sMN", "mEEwriteall") => "sAN mEEwriteall 1".into(),
            ("sRN", "DeviceIdent") => "sRA DeviceIdent 7 LMS151 8 V1.80.1".into(),
            ("sRN", "SerialNumber") => format!("sRA SerialNumber 8 {:08}", self.serial),
            ("sRN", "FirmwareVersion") => "sRA FirmwareVersion 8 V1.80.1".into(),
            ("sRN", "LMDscandata") => self.scan(source, false, now),
            ("sEN", "LMDscandata") => match p.uint(1) {
                Ok(on) => {
                    session.streaming = on == 1;
                    format!("sEA LMDscandata {on}")
                }
                Err(_) => error_reply(sopas_error::BUFFER_UNDERFLOW),
            },
            ("sEN", _) => error_reply(sopas_error::EVENT_UNKNOWN),
            ("sMN", _) => error_reply(sopas_error::METHOD_UNKNOWN),
            ("sRN" | "sWN", _) => error_reply(sopas_error::VARIABLE_UNKNOWN),
            _ => error_reply(sopas_error::UNKNOWN_COLA_COMMAND),
        };
        Some(reply)
    }

    /// `<freq> 1 <res> <start> <stop>`: the scan configuration as the
    /// device reports it (one sector).
    fn scan_config(&self) -> String {
        format!("{} 1 {}", hex(self.frequency), self.scan_area())
    }

    /// `<res> <start> <stop>`.
    fn scan_area(&self) -> String {
        format!(
            "{} {} {}",
            hex(self.resolution),
            hex_i32(START_ANGLE),
            hex_i32(STOP_ANGLE)
        )
    }

    /// Whether scans are being measured.
    pub fn measuring(&self) -> bool {
        self.measuring
    }
}

/// Serves one client at a time on `listener` until `stop` is set.
pub fn serve(
    listener: &TcpListener,
    device: &mut Device,
    source: &mut dyn ScanSource,
    faults: Faults,
    stop: &AtomicBool,
    clock: RunClock<'_>,
) -> std::io::Result<()> {
    listener.set_nonblocking(true)?;
    while !stop.load(Ordering::Relaxed) {
        match listener.accept() {
            Ok((stream, peer)) => {
                tracing::info!(%peer, "client connected");
                if let Err(e) = session(stream, device, source, faults, stop, clock) {
                    tracing::info!(%peer, "client gone: {e}");
                }
            }
            Err(e) if e.kind() == ErrorKind::WouldBlock => {
                std::thread::sleep(Duration::from_millis(5));
            }
            Err(e) => return Err(e),
        }
    }
    Ok(())
}

fn session(
    mut stream: TcpStream,
    device: &mut Device,
    source: &mut dyn ScanSource,
    faults: Faults,
    stop: &AtomicBool,
    clock: RunClock<'_>,
) -> std::io::Result<()> {
    stream.set_nonblocking(false)?;
    stream.set_read_timeout(Some(Duration::from_millis(2)))?;
    stream.set_nodelay(true)?;
    let mut framer = Framer::new();
    let mut session = Session::default();
    let mut buf = [0u8; 4096];
    let mut next_scan = clock();
    let mut streamed = 0u64;
    while !stop.load(Ordering::Relaxed) {
        match stream.read(&mut buf) {
            Ok(0) => return Ok(()),
            Ok(n) => {
                let mut replies = Vec::new();
                let now = clock();
                framer.push(&buf[..n], |payload| {
                    if let Some(r) = device.respond(&mut session, payload, source, now) {
                        replies.push(r);
                    }
                });
                for r in replies {
                    stream.write_all(&frame(&r))?;
                }
            }
            Err(e)
                if matches!(
                    e.kind(),
                    ErrorKind::WouldBlock | ErrorKind::TimedOut | ErrorKind::Interrupted
                ) => {}
            Err(e) => return Err(e),
        }
        let now = clock();
        if !(session.streaming && device.measuring) {
            next_scan = now;
            continue;
        }
        for measured in due_scans(&mut next_scan, now, device.period()) {
            streamed += 1;
            if faults
                .garbage_every
                .is_some_and(|n| n > 0 && streamed.is_multiple_of(n))
            {
                stream.write_all(b"\x00\xffgarbage\x02sSN LMDscandata 1 1 trunc")?;
            }
            let scan = device.scan(source, true, measured);
            stream.write_all(&frame(&scan))?;
        }
    }
    Ok(())
}

/// How far behind the emulator may fall and still send every scan it owes.
/// A real LMS1xx measures on its own clock and never skips a scan; the
/// emulator polls, and a loaded machine (or a fast time-scale, where a
/// 2 ms poll is 10 ms of simulated time) can wake it late. Late by more
/// than this, the clock has jumped (the run paused or the host stalled):
/// the emulator starts afresh rather than burst a backlog.
const MAX_CATCH_UP: u32 = 4;

/// The measurement times of the scans due by `now`, one `period` apart
/// from `next`, which moves past them.
fn due_scans(next: &mut Duration, now: Duration, period: Duration) -> Vec<Duration> {
    if now < *next {
        return Vec::new();
    }
    if now - *next >= period * MAX_CATCH_UP {
        *next = now + period;
        return vec![now];
    }
    let mut due = Vec::new();
    while *next <= now {
        due.push(*next);
        *next += period;
    }
    due
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_late_poll_sends_every_scan_it_owes_one_period_apart() {
        let period = Duration::from_millis(40);
        let ms = Duration::from_millis;
        let mut next = ms(1000);
        assert!(due_scans(&mut next, ms(999), period).is_empty());
        assert_eq!(due_scans(&mut next, ms(1010), period), [ms(1000)]);
        // Woken 70 ms late: the two scans owed, at their own times.
        assert_eq!(due_scans(&mut next, ms(1110), period), [ms(1040), ms(1080)]);
        assert_eq!(next, ms(1120));
        // A jump of many periods (a pause): one scan now, no burst.
        assert_eq!(due_scans(&mut next, ms(5000), period), [ms(5000)]);
        assert_eq!(next, ms(5040));
    }

    /// Remembers when each scan it filled was measured.
    struct Measured(Vec<Duration>);

    impl ScanSource for Measured {
        fn fill(&mut self, _: u64, measured: Duration, _: f64, _: f64, ranges: &mut [u16]) {
            self.0.push(measured);
            ranges.fill(1000);
        }
    }

    #[test]
    fn each_scan_is_filled_as_of_its_own_measurement_time() {
        let mut device = Device::default();
        let mut source = Measured(Vec::new());
        let ms = Duration::from_millis;
        for at in [ms(1040), ms(1080)] {
            device.scan_data(&mut source, true, at);
        }
        assert_eq!(source.0, [ms(1040), ms(1080)]);
    }

    fn ask(device: &mut Device, session: &mut Session, request: &str) -> String {
        device
            .respond(
                session,
                request.as_bytes(),
                &mut UniformSource(5000),
                Duration::ZERO,
            )
            .expect("a reply")
    }

    #[test]
    fn configuration_needs_a_login_and_only_device_pairs_are_accepted() {
        let mut d = Device::default();
        let mut s = Session::default();
        assert_eq!(
            ask(
                &mut d,
                &mut s,
                "sMN mLMPsetscancfg +5000 +1 +5000 -450000 +2250000"
            ),
            "sFA 1"
        );
        assert_eq!(
            ask(&mut d, &mut s, "sMN SetAccessMode 03 00000000"),
            "sAN SetAccessMode 0"
        );
        assert_eq!(
            ask(&mut d, &mut s, "sMN SetAccessMode 03 F4724744"),
            "sAN SetAccessMode 1"
        );
        assert!(
            ask(
                &mut d,
                &mut s,
                "sMN mLMPsetscancfg +5000 +1 +2500 -450000 +2250000"
            )
            .starts_with("sAN mLMPsetscancfg 2 ")
        );
        assert_eq!(
            ask(
                &mut d,
                &mut s,
                "sMN mLMPsetscancfg 1388 +1 1388 FFF92230 225510"
            ),
            "sAN mLMPsetscancfg 0 1388 1 1388 FFF92230 225510"
        );
        assert_eq!(d.beams(), 541);
        assert_eq!(ask(&mut d, &mut s, "sMN Run"), "sAN Run 1");
        assert_eq!(
            ask(&mut d, &mut s, "sWN LMPoutputRange 1 1388 FFF92230 225510"),
            "sFA A"
        );
    }

    #[test]
    fn unknown_requests_get_sopas_errors() {
        let mut d = Device::default();
        let mut s = Session::default();
        assert_eq!(ask(&mut d, &mut s, "sMN NoSuchMethod"), "sFA 2");
        assert_eq!(ask(&mut d, &mut s, "sRN NoSuchVariable"), "sFA 3");
        assert_eq!(ask(&mut d, &mut s, "sEN NoSuchEvent 1"), "sFA F");
        assert_eq!(ask(&mut d, &mut s, "xXX Foo"), "sFA C");
    }

    #[test]
    fn polled_scans_parse_with_the_full_field_of_view() {
        let mut d = Device::default();
        let mut s = Session::default();
        let reply = ask(&mut d, &mut s, "sRN LMDscandata");
        let scan = crate::scandata::ScanData::parse(reply.as_bytes()).expect("parse");
        let dist = scan.channel("DIST1").expect("DIST1");
        assert_eq!(dist.values.len(), 1081);
        assert_eq!(dist.start_angle, START_ANGLE);
        assert!(dist.values.iter().all(|&v| v == 5000));
    }
}
