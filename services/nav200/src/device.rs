//! The emulated NAV-200's behaviour: its modes, its reflector database and
//! its answers, one request frame in, one reply frame out. Where the device
//! is undocumented (docs/protocols.md#undocumented-behaviour), it follows the reference
//! driver's expectations: `PN` is answered with `PA`, errors echo the
//! request's mode with function `E`.
use crate::frame::Frame;
use crate::locate::{measure, quality, solve};
use crate::message::{Position, Reply, Request, rad_to_bdeg};
use agv_shared::noise::Noise;

/// Error classes, groups and specifications used (docs/protocols.md#error-replies).
mod error {
    pub const CLASS_USER: u8 = 1;
    pub const GROUP_IO: u8 = 1;
    pub const GROUP_POSITIONING: u8 = 7;
    pub const SPEC_UNKNOWN_COMMAND: u8 = 1;
    pub const SPEC_WRONG_COMMAND: u8 = 3;
    pub const SPEC_NO_REFLECTORS: u8 = 9;
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Mode {
    Standby,
    Positioning,
    Upload { next: usize },
    Download,
}

/// The device.
#[derive(Debug, Clone)]
pub struct Device {
    mode: Mode,
    layer: u8,
    /// (layer, number, x mm, y mm).
    reflectors: Vec<(u8, u8, i32, i32)>,
    last_fix: Option<[f64; 3]>,
    noise: Noise,
    bearing_sigma_rad: f64,
}

impl Device {
    /// A device in standby with `reflectors` (world, m) in layer 0.
    pub fn new(reflectors: &[(f64, f64)], bearing_sigma_rad: f64, seed: u64) -> Self {
        Self {
            mode: Mode::Standby,
            layer: 0,
            reflectors: reflectors
                .iter()
                .enumerate()
                .map(|(i, &(x, y))| {
                    (
                        0,
                        i as u8,
                        (x * 1000.0).round() as i32,
                        (y * 1000.0).round() as i32,
                    )
                })
                .collect(),
            last_fix: None,
            noise: Noise::new(seed),
            bearing_sigma_rad,
        }
    }

    fn layer_reflectors(&self) -> Vec<(f64, f64)> {
        self.reflectors
            .iter()
            .filter(|r| r.0 == self.layer)
            .map(|r| (f64::from(r.2) / 1000.0, f64::from(r.3) / 1000.0))
            .collect()
    }

    fn error(function: u8, group: u8, spec: u8) -> Reply {
        Reply::Error {
            function,
            class: error::CLASS_USER,
            group,
            spec,
        }
    }

    /// The reply to `request`; `truth` is where the device really is
    /// (x m, y m, heading rad).
    pub fn respond(&mut self, request: &Frame, truth: (f64, f64, f64)) -> Frame {
        let reply = match Request::parse(request) {
            None => Self::error(
                request.function,
                error::GROUP_IO,
                error::SPEC_UNKNOWN_COMMAND,
            ),
            Some(r) => self.handle(r, truth),
        };
        let mut frame = reply.frame();
        if matches!(reply, Reply::Error { .. }) {
            frame.mode = request.mode;
        }
        frame
    }

    fn handle(&mut self, request: Request, truth: (f64, f64, f64)) -> Reply {
        match request {
            Request::Standby => {
                self.mode = Mode::Standby;
                Reply::Ack {
                    mode: b'S',
                    function: b'A',
                }
            }
            Request::Positioning | Request::PositioningMean(_) => {
                if self.layer_reflectors().is_empty() {
                    return Self::error(b'A', error::GROUP_POSITIONING, error::SPEC_NO_REFLECTORS);
                }
                self.mode = Mode::Positioning;
                Reply::Ack {
                    mode: b'P',
                    function: b'A',
                }
            }
            Request::GetPosition | Request::GetPositionWithSpeed { .. } => {
                if self.mode != Mode::Positioning {
                    return Self::error(b'P', error::GROUP_POSITIONING, error::SPEC_WRONG_COMMAND);
                }
                let sigma = self.bearing_sigma_rad;
                let visible = self.layer_reflectors();
                let noise = &mut self.noise;
                let obs = measure(&visible, truth.0, truth.1, truth.2, || {
                    noise.gaussian(sigma)
                });
                match solve(&obs, self.last_fix) {
                    Some(fix) => {
                        self.last_fix = Some([fix.x, fix.y, fix.heading]);
                        Reply::Position(Position {
                            x_mm: (fix.x * 1000.0).round() as i32,
                            y_mm: (fix.y * 1000.0).round() as i32,
                            orientation: rad_to_bdeg(fix.heading),
                            quality: quality(&fix),
                            reflectors: fix.used as u8,
                        })
                    }
                    None => {
                        self.last_fix = None;
                        Reply::Position(Position {
                            x_mm: 0,
                            y_mm: 0,
                            orientation: 0,
                            quality: 0xFF,
                            reflectors: obs.len() as u8,
                        })
                    }
                }
            }
            Request::ChangeLayer(layer) => {
                self.layer = layer;
                self.last_fix = None;
                Reply::Layer(layer)
            }
            Request::Upload => {
                self.mode = Mode::Upload { next: 0 };
                Reply::Ack {
                    mode: b'U',
                    function: b'A',
                }
            }
            Request::UploadNext(layer) => {
                let Mode::Upload { next } = self.mode else {
                    return Self::error(b'R', error::GROUP_IO, error::SPEC_WRONG_COMMAND);
                };
                let in_layer: Vec<_> = self.reflectors.iter().filter(|r| r.0 == layer).collect();
                self.mode = Mode::Upload { next: next + 1 };
                match in_layer.get(next) {
                    Some(&&(layer, number, x_mm, y_mm)) => Reply::Reflector {
                        layer,
                        number,
                        x_mm,
                        y_mm,
                    },
                    None => Reply::Reflector {
                        layer,
                        number: 0xFF,
                        x_mm: 0,
                        y_mm: 0,
                    },
                }
            }
            Request::Download => {
                self.mode = Mode::Download;
                Reply::Ack {
                    mode: b'D',
                    function: b'A',
                }
            }
            Request::DownloadReflector {
                layer,
                number,
                x_mm,
                y_mm,
            } => {
                if self.mode != Mode::Download {
                    return Self::error(b'R', error::GROUP_IO, error::SPEC_WRONG_COMMAND);
                }
                if number != 0xFF {
                    self.reflectors.retain(|r| !(r.0 == layer && r.1 == number));
                    self.reflectors.push((layer, number, x_mm, y_mm));
                }
                Reply::Stored { layer, number }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ring() -> Vec<(f64, f64)> {
        (0..8)
            .map(|k| {
                let a = f64::from(k) * core::f64::consts::TAU / 8.0;
                (12.0 * a.cos(), 12.0 * a.sin())
            })
            .collect()
    }

    fn ask(d: &mut Device, r: Request) -> Option<Reply> {
        Reply::parse(&d.respond(&r.frame(), (1.0, 2.0, 0.5)))
    }

    #[test]
    fn position_only_in_positioning_mode() {
        let mut d = Device::new(&ring(), 0.0, 1);
        assert!(matches!(
            ask(&mut d, Request::GetPosition),
            Some(Reply::Error { spec: 3, .. })
        ));
        assert_eq!(
            ask(&mut d, Request::PositioningMean(4)),
            Some(Reply::Ack {
                mode: b'P',
                function: b'A'
            })
        );
        let Some(Reply::Position(p)) = ask(&mut d, Request::GetPosition) else {
            panic!("no position");
        };
        assert!(p.is_valid());
        assert_eq!((p.x_mm, p.y_mm), (1000, 2000));
        assert_eq!(p.reflectors, 8);
    }

    #[test]
    fn reflectors_download_and_upload_back() {
        let mut d = Device::new(&[], 0.0, 1);
        assert!(matches!(
            ask(&mut d, Request::Positioning),
            Some(Reply::Error { spec: 9, .. })
        ));
        ask(&mut d, Request::Download);
        for (i, (x, y)) in ring().into_iter().enumerate() {
            let r = Request::DownloadReflector {
                layer: 0,
                number: i as u8,
                x_mm: (x * 1000.0) as i32,
                y_mm: (y * 1000.0) as i32,
            };
            assert_eq!(
                ask(&mut d, r),
                Some(Reply::Stored {
                    layer: 0,
                    number: i as u8
                })
            );
        }
        ask(
            &mut d,
            Request::DownloadReflector {
                layer: 0,
                number: 0xFF,
                x_mm: 0,
                y_mm: 0,
            },
        );
        ask(&mut d, Request::Upload);
        let mut uploaded = 0;
        while let Some(Reply::Reflector { number, .. }) = ask(&mut d, Request::UploadNext(0)) {
            if number == 0xFF {
                break;
            }
            uploaded += 1;
        }
        assert_eq!(uploaded, 8);
        ask(&mut d, Request::Standby);
        assert_eq!(
            ask(&mut d, Request::Positioning),
            Some(Reply::Ack {
                mode: b'P',
                function: b'A'
            })
        );
    }

    #[test]
    fn unknown_commands_get_an_error_in_the_requests_mode() {
        let mut d = Device::new(&ring(), 0.0, 1);
        let reply = d.respond(&Frame::new(b'X', b'Q', vec![]), (0.0, 0.0, 0.0));
        assert_eq!(reply.mode, b'X');
        assert!(matches!(
            Reply::parse(&reply),
            Some(Reply::Error { spec: 1, .. })
        ));
    }
}
