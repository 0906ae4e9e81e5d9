//! Requests and replies (docs/protocols.md#requests-and-replies). Integers are
//! little-endian; positions are int32 mm; the orientation is a 16-bit binary
//! angle (65536 = 360 deg), read as signed: -32768..32767 = -180..180 deg.
use crate::frame::Frame;

/// Quality values that mean "no valid position".
pub const NO_POSITION: [u8; 2] = [0xFE, 0xFF];

/// Binary angle to radians.
pub fn bdeg_to_rad(raw: u16) -> f64 {
    f64::from(raw as i16) / 32768.0 * core::f64::consts::PI
}

/// Radians to a binary angle (wraps).
pub fn rad_to_bdeg(rad: f64) -> u16 {
    let turns = rad / core::f64::consts::TAU;
    let frac = turns - turns.floor();
    ((frac * 65536.0).round() as u32 & 0xFFFF) as u16
}

/// A position fix (`PP` reply).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Position {
    /// x, mm.
    pub x_mm: i32,
    /// y, mm.
    pub y_mm: i32,
    /// Orientation, binary angle.
    pub orientation: u16,
    /// Quality; 0xFE and 0xFF mean no valid position.
    pub quality: u8,
    /// Reflectors used.
    pub reflectors: u8,
}

impl Position {
    /// Whether the device had a position.
    pub fn is_valid(&self) -> bool {
        !NO_POSITION.contains(&self.quality)
    }
}

/// What the host asks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Request {
    /// `SA`: enter standby.
    Standby,
    /// `PA`: enter positioning.
    Positioning,
    /// `PN`: positioning with a sliding mean over `n` fixes.
    PositioningMean(u8),
    /// `PP`: get position.
    GetPosition,
    /// `PV`: get position, aided by the world-frame speed (mm/s, bdeg/s).
    GetPositionWithSpeed {
        /// vx, mm/s.
        vx: i16,
        /// vy, mm/s.
        vy: i16,
        /// omega, binary degrees per second.
        omega: i16,
    },
    /// `PL`: change layer.
    ChangeLayer(u8),
    /// `UA`: enter upload.
    Upload,
    /// `UR`: upload the next reflector of a layer.
    UploadNext(u8),
    /// `DA`: enter download.
    Download,
    /// `DR`: download one reflector (number 0xFF ends the list).
    DownloadReflector {
        /// Layer.
        layer: u8,
        /// Number.
        number: u8,
        /// x, mm.
        x_mm: i32,
        /// y, mm.
        y_mm: i32,
    },
}

/// What the device answers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reply {
    /// A command acknowledged without data (`SA`, `PA`, `UA`, `DA`).
    Ack {
        /// Mode letter.
        mode: u8,
        /// Function letter.
        function: u8,
    },
    /// `PP`.
    Position(Position),
    /// `UR`: a reflector, or number > 32 at the end of the list.
    Reflector {
        /// Layer.
        layer: u8,
        /// Number.
        number: u8,
        /// x, mm.
        x_mm: i32,
        /// y, mm.
        y_mm: i32,
    },
    /// `DR`: a reflector stored.
    Stored {
        /// Layer.
        layer: u8,
        /// Number.
        number: u8,
    },
    /// `PL`: the layer now in use.
    Layer(u8),
    /// Function `E`: the command failed.
    Error {
        /// The failed command's function letter.
        function: u8,
        /// Error class.
        class: u8,
        /// Error group (mode).
        group: u8,
        /// Error specification (1 unknown command, 3 wrong command, ...).
        spec: u8,
    },
}

fn i32_at(d: &[u8], at: usize) -> Option<i32> {
    Some(i32::from_le_bytes(d.get(at..at + 4)?.try_into().ok()?))
}
/// Layer, number, X, Y: the data of a reflector in DR requests and UR
/// replies (10 bytes).
fn reflector_data(layer: u8, number: u8, x_mm: i32, y_mm: i32) -> Vec<u8> {
    let mut d = vec![layer, number];
    d.extend(x_mm.to_le_bytes());
    d.extend(y_mm.to_le_bytes());
    d
}

fn i16_at(d: &[u8], at: usize) -> Option<i16> {
    Some(i16::from_le_bytes(d.get(at..at + 2)?.try_into().ok()?))
}

impl Request {
    /// The request's frame.
    pub fn frame(&self) -> Frame {
        let f = |m: u8, fun: u8, data: Vec<u8>| Frame::new(m, fun, data);
        match *self {
            Request::Standby => f(b'S', b'A', vec![]),
            Request::Positioning => f(b'P', b'A', vec![]),
            Request::PositioningMean(n) => f(b'P', b'N', vec![n]),
            Request::GetPosition => f(b'P', b'P', vec![]),
            Request::GetPositionWithSpeed { vx, vy, omega } => {
                let mut d = Vec::with_capacity(6);
                d.extend(vx.to_le_bytes());
                d.extend(vy.to_le_bytes());
                d.extend(omega.to_le_bytes());
                f(b'P', b'V', d)
            }
            Request::ChangeLayer(l) => f(b'P', b'L', vec![l]),
            Request::Upload => f(b'U', b'A', vec![]),
            Request::UploadNext(l) => f(b'U', b'R', vec![l]),
            Request::Download => f(b'D', b'A', vec![]),
            Request::DownloadReflector {
                layer,
                number,
                x_mm,
                y_mm,
            } => f(b'D', b'R', reflector_data(layer, number, x_mm, y_mm)),
        }
    }

    /// Reads a request (the emulator's side); `None` for anything unknown
    /// or with the wrong data length.
    pub fn parse(frame: &Frame) -> Option<Self> {
        let d = &frame.data;
        Some(match (frame.mode, frame.function, d.len()) {
            (b'S', b'A', 0) => Request::Standby,
            (b'P', b'A', 0) => Request::Positioning,
            (b'P', b'N', 1) => Request::PositioningMean(d[0]),
            (b'P', b'P', 0) => Request::GetPosition,
            // PV (world frame) and Pw (vehicle frame) with omega, Pv without:
            // the emulator answers them alike, from the true pose.
            (b'P', b'V' | b'w', 6) => Request::GetPositionWithSpeed {
                vx: i16_at(d, 0)?,
                vy: i16_at(d, 2)?,
                omega: i16_at(d, 4)?,
            },
            (b'P', b'v', 4) => Request::GetPositionWithSpeed {
                vx: i16_at(d, 0)?,
                vy: i16_at(d, 2)?,
                omega: 0,
            },
            (b'P', b'L', 1) => Request::ChangeLayer(d[0]),
            (b'U', b'A', 0) => Request::Upload,
            (b'U', b'R', 1) => Request::UploadNext(d[0]),
            (b'D', b'A', 0) => Request::Download,
            (b'D', b'R', 10) => Request::DownloadReflector {
                layer: d[0],
                number: d[1],
                x_mm: i32_at(d, 2)?,
                y_mm: i32_at(d, 6)?,
            },
            _ => return None,
        })
    }
}

impl Reply {
    /// The reply's frame.
    pub fn frame(&self) -> Frame {
        match *self {
            Reply::Ack { mode, function } => Frame::new(mode, function, vec![]),
            Reply::Position(p) => {
                let mut d = Vec::with_capacity(12);
                d.extend(p.x_mm.to_le_bytes());
                d.extend(p.y_mm.to_le_bytes());
                d.extend(p.orientation.to_le_bytes());
                d.push(p.quality);
                d.push(p.reflectors);
                Frame::new(b'P', b'P', d)
            }
            Reply::Reflector {
                layer,
                number,
                x_mm,
                y_mm,
            } => Frame::new(b'U', b'R', reflector_data(layer, number, x_mm, y_mm)),
            Reply::Stored { layer, number } => Frame::new(b'D', b'R', vec![layer, number]),
            Reply::Layer(l) => Frame::new(b'P', b'L', vec![l]),
            Reply::Error {
                function,
                class,
                group,
                spec,
            } => Frame::new(b'P', b'E', vec![function, class, group, spec]),
        }
    }

    /// Reads a reply (the driver's side). An error is recognised by its
    /// function `E` and four data bytes whatever its mode (the mode byte
    /// of error replies is not documented).
    pub fn parse(frame: &Frame) -> Option<Self> {
        let d = &frame.data;
        Some(match (frame.mode, frame.function, d.len()) {
            (_, b'E', 4) => Reply::Error {
                function: d[0],
                class: d[1],
                group: d[2],
                spec: d[3],
            },
            (b'P', b'P', 12) => Reply::Position(Position {
                x_mm: i32_at(d, 0)?,
                y_mm: i32_at(d, 4)?,
                orientation: u16::from_le_bytes([d[8], d[9]]),
                quality: d[10],
                reflectors: d[11],
            }),
            (b'U', b'R', 10) => Reply::Reflector {
                layer: d[0],
                number: d[1],
                x_mm: i32_at(d, 2)?,
                y_mm: i32_at(d, 6)?,
            },
            (b'D', b'R', 2) => Reply::Stored {
                layer: d[0],
                number: d[1],
            },
            (b'P', b'L', 1) => Reply::Layer(d[0]),
            (mode, function, 0) => Reply::Ack { mode, function },
            _ => return None,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frame::Framer;
    use proptest::prelude::*;

    fn decode(bytes: &[u8]) -> Frame {
        let mut framer = Framer::new();
        let mut out = None;
        framer.push(bytes, |f| out = Some(f));
        out.expect("one frame")
    }

    #[test]
    fn brief_position_reply_decodes() {
        // x = 12345 mm, y = -6789 mm, 45 deg, quality 95, 4 reflectors.
        let wire = [
            0x02, 0x11, 0x50, 0x50, 0x39, 0x30, 0x00, 0x00, 0x7B, 0xE5, 0xFF, 0xFF, 0x00, 0x20,
            0x5F, 0x04, 0xFF,
        ];
        let reply = Reply::parse(&decode(&wire));
        let expected = Position {
            x_mm: 12345,
            y_mm: -6789,
            orientation: 0x2000,
            quality: 95,
            reflectors: 4,
        };
        assert_eq!(reply, Some(Reply::Position(expected)));
        assert!((bdeg_to_rad(0x2000) - core::f64::consts::FRAC_PI_4).abs() < 1e-12);
        assert_eq!(
            Reply::Position(expected).frame().encode().expect("encode"),
            wire.to_vec()
        );
    }

    #[test]
    fn brief_download_request_encodes() {
        let r = Request::DownloadReflector {
            layer: 0,
            number: 3,
            x_mm: 10000,
            y_mm: -2500,
        };
        let wire = [
            0x02, 0x0F, 0x44, 0x52, 0x00, 0x03, 0x10, 0x27, 0x00, 0x00, 0x3C, 0xF6, 0xFF, 0xFF,
            0xE5,
        ];
        assert_eq!(r.frame().encode().expect("encode"), wire.to_vec());
        assert_eq!(Request::parse(&decode(&wire)), Some(r));
    }

    #[test]
    fn errors_and_no_position_are_recognised() {
        let e = Frame::new(b'S', b'E', vec![b'P', 1, 7, 3]);
        assert_eq!(
            Reply::parse(&e),
            Some(Reply::Error {
                function: b'P',
                class: 1,
                group: 7,
                spec: 3
            })
        );
        let p = Position {
            x_mm: 0,
            y_mm: 0,
            orientation: 0,
            quality: 0xFE,
            reflectors: 1,
        };
        assert!(!p.is_valid());
        assert_eq!(Request::parse(&Frame::new(b'P', b'P', vec![1])), None);
    }

    #[test]
    fn binary_angles_round_trip() {
        for deg in [-179.9f64, -90.0, 0.0, 45.0, 135.0, 179.9] {
            let back = bdeg_to_rad(rad_to_bdeg(deg.to_radians())).to_degrees();
            assert!((back - deg).abs() < 0.006, "{deg} -> {back}");
        }
    }

    fn arb_request() -> impl Strategy<Value = Request> {
        prop_oneof![
            Just(Request::Standby),
            Just(Request::Positioning),
            any::<u8>().prop_map(Request::PositioningMean),
            Just(Request::GetPosition),
            (any::<i16>(), any::<i16>(), any::<i16>())
                .prop_map(|(vx, vy, omega)| Request::GetPositionWithSpeed { vx, vy, omega }),
            any::<u8>().prop_map(Request::ChangeLayer),
            Just(Request::Upload),
            any::<u8>().prop_map(Request::UploadNext),
            Just(Request::Download),
            (any::<u8>(), any::<u8>(), any::<i32>(), any::<i32>()).prop_map(
                |(layer, number, x_mm, y_mm)| Request::DownloadReflector {
                    layer,
                    number,
                    x_mm,
                    y_mm
                }
            ),
        ]
    }

    proptest! {
        #[test]
        fn requests_round_trip_through_the_wire(r in arb_request()) {
            let wire = r.frame().encode().expect("encode");
            prop_assert_eq!(Request::parse(&decode(&wire)), Some(r));
        }

        #[test]
        fn positions_round_trip_through_the_wire(x in any::<i32>(), y in any::<i32>(), o in any::<u16>(), q in any::<u8>(), n in any::<u8>()) {
            let p = Reply::Position(Position { x_mm: x, y_mm: y, orientation: o, quality: q, reflectors: n });
            let wire = p.frame().encode().expect("encode");
            prop_assert_eq!(Reply::parse(&decode(&wire)), Some(p));
        }

        #[test]
        fn any_frame_parses_or_is_refused_without_panic(m in any::<u8>(), f in any::<u8>(), d in prop::collection::vec(any::<u8>(), 0..30)) {
            let frame = Frame::new(m, f, d);
            let _ = Request::parse(&frame);
            let _ = Reply::parse(&frame);
        }
    }
}
