//! The LMDscandata telegram (a poll's `sRA` or a stream's `sSN`), every
//! field, in CoLa-A. Token layout (docs/protocols.md#lmdscandata-token-layout, LMS1xx):
//!
//! | token | field |
//! |---|---|
//! | 0, 1 | `sRA`/`sSN`, `LMDscandata` |
//! | 2, 3, 4 | version, device number, serial number |
//! | 5, 6 | device status (2 x u8) |
//! | 7, 8 | telegram counter, scan counter (u16, wrapping) |
//! | 9, 10 | time since power-up, time of transmission (us, u32) |
//! | 11-14 | digital inputs, outputs (2 x u8 each) |
//! | 15 | reserved / layer angle |
//! | 16, 17 | scan frequency (1/100 Hz), measurement frequency (100 Hz) |
//! | 18 | encoders N, then N x (position u32, speed u16) |
//! | then | 16-bit channels N16, each: content, scale REAL, offset REAL, start angle i32 (1/10000 deg), step u16, n, n values |
//! | then | 8-bit channels N8, the same with u8 values |
//! | then | position flag (+ 6 REAL, rotation type), name flag (+ flex string), comment flag (+ flex string), time flag (+ year, month, day, hour, min, sec, us), event flag (+ `FDIN`, u32, u32, i32) |
use crate::error::ParseError;
use crate::values::{self, Cursor};

/// Values per channel accepted (the LMS-151 sends at most 1081).
pub const MAX_VALUES: usize = 4096;
const MAX_CHANNELS: u64 = 8;
const MAX_ENCODERS: u64 = 3;
const MAX_STRING: usize = 64;

/// One measurement channel (DIST1, RSSI1, ...).
#[derive(Debug, Clone, PartialEq)]
pub struct Channel {
    /// `DIST1`, `DIST2`, `RSSI1`, `RSSI2`.
    pub content: String,
    /// Scale factor (1.0 on the LMS1xx).
    pub scale: f32,
    /// Scale offset.
    pub offset: f32,
    /// Angle of the first value, 1/10000 deg (LMS frame: 90 deg ahead).
    pub start_angle: i32,
    /// Angle between values, 1/10000 deg.
    pub angle_step: u16,
    /// The values (mm for DIST, digits for RSSI).
    pub values: Vec<u16>,
}

/// The device clock block.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DeviceTime {
    /// Year.
    pub year: u16,
    /// Month, day, hour, minute, second.
    pub month: u8,
    /// Day.
    pub day: u8,
    /// Hour.
    pub hour: u8,
    /// Minute.
    pub minute: u8,
    /// Second.
    pub second: u8,
    /// Microseconds.
    pub microsecond: u32,
}

/// The event block.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Event {
    /// Encoder position.
    pub encoder_position: u32,
    /// Event time, us.
    pub time_us: u32,
    /// Angle, 1/10000 deg.
    pub angle: i32,
}

/// A whole LMDscandata telegram.
#[derive(Debug, Clone, PartialEq)]
pub struct ScanData {
    /// True for a streamed `sSN`, false for a polled `sRA`.
    pub streamed: bool,
    /// Telegram version.
    pub version: u16,
    /// Device number.
    pub device_number: u16,
    /// Serial number.
    pub serial: u32,
    /// Device status bytes (`0 0` ok).
    pub status: [u8; 2],
    /// Telegram counter.
    pub telegram_counter: u16,
    /// Scan counter.
    pub scan_counter: u16,
    /// Time of the first point, us since power-up.
    pub time_since_start_us: u32,
    /// Time of transmission, us since power-up.
    pub time_of_transmission_us: u32,
    /// Digital inputs.
    pub inputs: [u8; 2],
    /// Digital outputs.
    pub outputs: [u8; 2],
    /// Reserved (layer angle; 0 on the LMS1xx).
    pub reserved: u16,
    /// Scan frequency, 1/100 Hz.
    pub scan_frequency: u32,
    /// Measurement frequency, 100 Hz.
    pub measurement_frequency: u32,
    /// Encoders: (position, speed).
    pub encoders: Vec<(u32, u16)>,
    /// 16-bit channels.
    pub channels16: Vec<Channel>,
    /// 8-bit channels (values fit in u8).
    pub channels8: Vec<Channel>,
    /// Position block: x, y, z, rotations x, y, z, rotation type.
    pub position: Option<([f32; 6], u8)>,
    /// Device name.
    pub name: Option<String>,
    /// Comment.
    pub comment: Option<String>,
    /// Device time.
    pub time: Option<DeviceTime>,
    /// Event.
    pub event: Option<Event>,
}

fn u8_of(c: &mut Cursor<'_>) -> Result<u8, ParseError> {
    Ok(c.uint(u64::from(u8::MAX))? as u8)
}
fn u16_of(c: &mut Cursor<'_>) -> Result<u16, ParseError> {
    Ok(c.uint(u64::from(u16::MAX))? as u16)
}
fn u32_of(c: &mut Cursor<'_>) -> Result<u32, ParseError> {
    Ok(c.uint(u64::from(u32::MAX))? as u32)
}
fn flag(c: &mut Cursor<'_>) -> Result<bool, ParseError> {
    Ok(c.uint(1)? == 1)
}

fn channel(c: &mut Cursor<'_>, max_value: u64) -> Result<Channel, ParseError> {
    let content = c.token()?.to_owned();
    let scale = c.real()?;
    let offset = c.real()?;
    let start_angle = c.i32()?;
    let angle_step = u16_of(c)?;
    let n = c.uint(MAX_VALUES as u64)? as usize;
    let mut values = Vec::with_capacity(n);
    for _ in 0..n {
        values.push(c.uint(max_value)? as u16);
    }
    Ok(Channel {
        content,
        scale,
        offset,
        start_angle,
        angle_step,
        values,
    })
}

impl ScanData {
    /// Parses a payload (without STX/ETX).
    pub fn parse(payload: &[u8]) -> Result<Self, ParseError> {
        let mut c = Cursor::new(payload);
        let index = c.index();
        let streamed = match c.token()? {
            "sSN" => true,
            "sRA" => false,
            other => {
                return Err(ParseError::Unexpected {
                    index,
                    expected: "sRA or sSN",
                    found: other.to_owned(),
                });
            }
        };
        c.expect("LMDscandata")?;
        let version = u16_of(&mut c)?;
        let device_number = u16_of(&mut c)?;
        let serial = u32_of(&mut c)?;
        let status = [u8_of(&mut c)?, u8_of(&mut c)?];
        let telegram_counter = u16_of(&mut c)?;
        let scan_counter = u16_of(&mut c)?;
        let time_since_start_us = u32_of(&mut c)?;
        let time_of_transmission_us = u32_of(&mut c)?;
        let inputs = [u8_of(&mut c)?, u8_of(&mut c)?];
        let outputs = [u8_of(&mut c)?, u8_of(&mut c)?];
        let reserved = u16_of(&mut c)?;
        let scan_frequency = u32_of(&mut c)?;
        let measurement_frequency = u32_of(&mut c)?;
        let n_encoders = c.uint(MAX_ENCODERS)?;
        let mut encoders = Vec::with_capacity(n_encoders as usize);
        for _ in 0..n_encoders {
            encoders.push((u32_of(&mut c)?, u16_of(&mut c)?));
        }
        let n16 = c.uint(MAX_CHANNELS)?;
        let mut channels16 = Vec::with_capacity(n16 as usize);
        for _ in 0..n16 {
            channels16.push(channel(&mut c, u64::from(u16::MAX))?);
        }
        let n8 = c.uint(MAX_CHANNELS)?;
        let mut channels8 = Vec::with_capacity(n8 as usize);
        for _ in 0..n8 {
            channels8.push(channel(&mut c, u64::from(u8::MAX))?);
        }
        let position = if flag(&mut c)? {
            let mut p = [0f32; 6];
            for v in &mut p {
                *v = c.real()?;
            }
            Some((p, u8_of(&mut c)?))
        } else {
            None
        };
        let name = if flag(&mut c)? {
            Some(c.flex_string(MAX_STRING)?)
        } else {
            None
        };
        let comment = if flag(&mut c)? {
            Some(c.flex_string(MAX_STRING)?)
        } else {
            None
        };
        let time = if flag(&mut c)? {
            Some(DeviceTime {
                year: u16_of(&mut c)?,
                month: u8_of(&mut c)?,
                day: u8_of(&mut c)?,
                hour: u8_of(&mut c)?,
                minute: u8_of(&mut c)?,
                second: u8_of(&mut c)?,
                microsecond: u32_of(&mut c)?,
            })
        } else {
            None
        };
        let event = if flag(&mut c)? {
            c.expect("FDIN")?;
            Some(Event {
                encoder_position: u32_of(&mut c)?,
                time_us: u32_of(&mut c)?,
                angle: c.i32()?,
            })
        } else {
            None
        };
        if !c.is_empty() {
            return Err(ParseError::TrailingTokens {
                index: c.index(),
                extra: 1,
            });
        }
        Ok(Self {
            streamed,
            version,
            device_number,
            serial,
            status,
            telegram_counter,
            scan_counter,
            time_since_start_us,
            time_of_transmission_us,
            inputs,
            outputs,
            reserved,
            scan_frequency,
            measurement_frequency,
            encoders,
            channels16,
            channels8,
            position,
            name,
            comment,
            time,
            event,
        })
    }

    /// The payload as the device sends it (hex numbers, no leading zeros).
    pub fn format(&self) -> String {
        use values::{flex_string, hex, hex_i32, real};
        let mut t: Vec<String> = vec![
            if self.streamed { "sSN" } else { "sRA" }.to_owned(),
            "LMDscandata".to_owned(),
        ];
        for v in [
            u32::from(self.version),
            u32::from(self.device_number),
            self.serial,
            u32::from(self.status[0]),
            u32::from(self.status[1]),
            u32::from(self.telegram_counter),
            u32::from(self.scan_counter),
            self.time_since_start_us,
            self.time_of_transmission_us,
            u32::from(self.inputs[0]),
            u32::from(self.inputs[1]),
            u32::from(self.outputs[0]),
            u32::from(self.outputs[1]),
            u32::from(self.reserved),
            self.scan_frequency,
            self.measurement_frequency,
            self.encoders.len() as u32,
        ] {
            t.push(hex(v));
        }
        for (position, speed) in &self.encoders {
            t.push(hex(*position));
            t.push(hex(u32::from(*speed)));
        }
        for list in [&self.channels16, &self.channels8] {
            t.push(hex(list.len() as u32));
            for ch in list {
                t.push(ch.content.clone());
                t.push(real(ch.scale));
                t.push(real(ch.offset));
                t.push(hex_i32(ch.start_angle));
                t.push(hex(u32::from(ch.angle_step)));
                t.push(hex(ch.values.len() as u32));
                t.extend(ch.values.iter().map(|v| hex(u32::from(*v))));
            }
        }
        match &self.position {
            Some((p, kind)) => {
                t.push("1".into());
                t.extend(p.iter().map(|v| real(*v)));
                t.push(hex(u32::from(*kind)));
            }
            None => t.push("0".into()),
        }
        for text in [&self.name, &self.comment] {
            match text {
                Some(s) => {
                    t.push("1".into());
                    t.push(flex_string(s));
                }
                None => t.push("0".into()),
            }
        }
        match &self.time {
            Some(d) => {
                t.push("1".into());
                for v in [
                    u32::from(d.year),
                    u32::from(d.month),
                    u32::from(d.day),
                    u32::from(d.hour),
                    u32::from(d.minute),
                    u32::from(d.second),
                    d.microsecond,
                ] {
                    t.push(hex(v));
                }
            }
            None => t.push("0".into()),
        }
        match &self.event {
            Some(e) => {
                t.push("1".into());
                t.push("FDIN".into());
                t.push(hex(e.encoder_position));
                t.push(hex(e.time_us));
                t.push(hex_i32(e.angle));
            }
            None => t.push("0".into()),
        }
        t.join(" ")
    }

    /// The channel called `content`, if sent.
    pub fn channel(&self, content: &str) -> Option<&Channel> {
        self.channels16
            .iter()
            .chain(&self.channels8)
            .find(|c| c.content == content)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// A real LMS1xx telegram (docs/protocols.md#lmdscandata-token-layout): 50 Hz, 0.5 deg,
    /// output window 10-20 deg, 21 points, trailing blocks off.
    const MINIMAL: &str = "sRA LMDscandata 1 1 89A27F 0 0 343 347 27477BA9 2747813B 0 0 7 0 0 1388 168 0 1 DIST1 3F800000 00000000 186A0 1388 15 8A1 8A5 8AB 8AC 8A6 8AC 8B6 8C8 8C2 8C9 8CB 8C4 8E4 8E1 8EB 8E0 8F5 908 8FC 907 906 0 0 0 0 0 0";

    #[test]
    fn real_minimal_telegram_parses_field_by_field() {
        let s = ScanData::parse(MINIMAL.as_bytes()).expect("parse");
        assert!(!s.streamed);
        assert_eq!(s.serial, 0x89A27F);
        assert_eq!(s.status, [0, 0]);
        assert_eq!((s.telegram_counter, s.scan_counter), (0x343, 0x347));
        assert_eq!(s.time_since_start_us, 0x27477BA9);
        assert_eq!(s.outputs, [7, 0]);
        assert_eq!(s.scan_frequency, 5000);
        assert_eq!(s.measurement_frequency, 0x168);
        let dist = s.channel("DIST1").expect("DIST1");
        assert_eq!(dist.scale, 1.0);
        assert_eq!(dist.start_angle, 100_000);
        assert_eq!(dist.angle_step, 5000);
        assert_eq!(dist.values.len(), 21);
        assert_eq!(dist.values[0], 0x8A1);
        assert_eq!(dist.values[20], 0x906);
        assert_eq!(s.name, None);
        // The device's own form comes back byte for byte.
        assert_eq!(s.format(), MINIMAL);
    }

    #[test]
    fn name_with_time_block_and_a_name_with_spaces() {
        let mut values = String::new();
        for i in 0..541 {
            values.push_str(&format!(" {:X}", 1000 + i));
        }
        let text = format!(
            "sRA LMDscandata 1 1 8D4C04 0 0 45FF 37 280F6 28A73 0 0 7 0 0 1388 168 0 1 DIST1 3F800000 00000000 FFF92230 1388 21D{values} 0 0 1 7 Derecha 0 1 7B2 1 1 0 2A 27 28870 0"
        );
        let s = ScanData::parse(text.as_bytes()).expect("parse");
        assert_eq!(s.channel("DIST1").map(|c| c.values.len()), Some(541));
        assert_eq!(s.channel("DIST1").map(|c| c.start_angle), Some(-450_000));
        assert_eq!(s.name.as_deref(), Some("Derecha"));
        let t = s.time.expect("time");
        assert_eq!(
            (t.year, t.minute, t.second, t.microsecond),
            (1970, 42, 39, 166_000)
        );
        assert_eq!(s.format(), text);

        let spaced = MINIMAL.replace(" 0 0 0 0 0 0", " 0 0 1 B not defined 0 0 0");
        let s = ScanData::parse(spaced.as_bytes()).expect("parse");
        assert_eq!(s.name.as_deref(), Some("not defined"));
    }

    #[test]
    fn broken_telegrams_say_where() {
        let cut = &MINIMAL[..MINIMAL.len() - 20];
        assert!(matches!(
            ScanData::parse(cut.as_bytes()),
            Err(ParseError::Truncated { .. })
        ));
        let bad = MINIMAL.replace("8A5", "8G5");
        assert_eq!(
            ScanData::parse(bad.as_bytes()),
            Err(ParseError::BadNumber {
                index: 27,
                token: "8G5".into()
            })
        );
        let too_many = MINIMAL.replace(" 1388 15 ", " 1388 FFFF ");
        assert!(matches!(
            ScanData::parse(too_many.as_bytes()),
            Err(ParseError::OutOfRange { .. })
        ));
        let extra = format!("{MINIMAL} 7");
        assert!(matches!(
            ScanData::parse(extra.as_bytes()),
            Err(ParseError::TrailingTokens { .. })
        ));
    }

    fn arb_channel(max: u16) -> impl Strategy<Value = Channel> {
        (
            prop::sample::select(vec!["DIST1", "DIST2", "RSSI1", "RSSI2"]),
            any::<i32>(),
            any::<u16>(),
            prop::collection::vec(0..=max, 0..40),
        )
            .prop_map(|(content, start_angle, angle_step, values)| Channel {
                content: content.to_owned(),
                scale: 1.0,
                offset: 0.0,
                start_angle,
                angle_step,
                values,
            })
    }

    fn arb_scan() -> impl Strategy<Value = ScanData> {
        (
            (
                any::<bool>(),
                any::<u16>(),
                any::<u32>(),
                any::<[u8; 2]>(),
                any::<u16>(),
                any::<u32>(),
            ),
            prop::collection::vec((any::<u32>(), any::<u16>()), 0..3),
            prop::collection::vec(arb_channel(u16::MAX), 0..3),
            prop::collection::vec(arb_channel(255), 0..2),
            prop::option::of("[ -~]{0,20}"),
            prop::option::of((any::<u16>(), any::<u32>())),
        )
            .prop_map(
                |(head, encoders, channels16, channels8, name, time)| ScanData {
                    streamed: head.0,
                    version: 1,
                    device_number: head.1,
                    serial: head.2,
                    status: head.3,
                    telegram_counter: head.4,
                    scan_counter: head.4.wrapping_add(1),
                    time_since_start_us: head.5,
                    time_of_transmission_us: head.5.wrapping_add(100),
                    inputs: [0, 0],
                    outputs: [7, 0],
                    reserved: 0,
                    scan_frequency: 2500,
                    measurement_frequency: 360,
                    encoders,
                    channels16,
                    channels8,
                    position: None,
                    name,
                    comment: None,
                    time: time.map(|(year, us)| DeviceTime {
                        year,
                        month: 1,
                        day: 2,
                        hour: 3,
                        minute: 4,
                        second: 5,
                        microsecond: us,
                    }),
                    event: None,
                },
            )
    }

    proptest! {
        #[test]
        fn formatted_telegrams_parse_back_identically(scan in arb_scan()) {
            let text = scan.format();
            prop_assert_eq!(ScanData::parse(text.as_bytes()), Ok(scan));
        }

        #[test]
        fn arbitrary_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..2000)) {
            let _ = ScanData::parse(&bytes);
        }

        #[test]
        fn mutated_real_telegrams_never_panic(cut in 0usize..400, byte in any::<u8>(), at in 0usize..400) {
            let mut bytes = MINIMAL.as_bytes().to_vec();
            let at = at.min(bytes.len() - 1);
            bytes[at] = byte;
            bytes.truncate(cut.max(1).min(bytes.len()));
            let _ = ScanData::parse(&bytes);
        }
    }
}
