//! CoLa-A framing: `STX (0x02)` payload `ETX (0x03)`, no length, no
//! checksum. The framer takes bytes as they come off TCP (split frames,
//! several frames per read, junk in between) and yields whole payloads. It
//! never grows without bound: a frame longer than [`MAX_FRAME`] is dropped
//! and counted, and so are bytes outside frames and frames cut short by a
//! new STX.
/// Start of a frame.
pub const STX: u8 = 0x02;
/// End of a frame.
pub const ETX: u8 = 0x03;
/// Longest payload accepted: 1081 points x 4 channels x 5 characters is
/// about 22 KB; the reference drivers use 30-50 KB buffers.
pub const MAX_FRAME: usize = 64 * 1024;

/// What the framer threw away, cumulative.
#[derive(Debug, Default, Clone, Copy, PartialEq, Eq)]
pub struct FramingStats {
    /// Whole frames delivered.
    pub frames: u64,
    /// Bytes outside any frame (before an STX).
    pub garbage_bytes: u64,
    /// Frames cut short by a new STX before their ETX.
    pub truncated: u64,
    /// Frames longer than [`MAX_FRAME`].
    pub oversized: u64,
}

/// Incremental STX/ETX framer.
#[derive(Debug, Default)]
pub struct Framer {
    buffer: Vec<u8>,
    in_frame: bool,
    overflowed: bool,
    stats: FramingStats,
}

impl Framer {
    /// A framer waiting for its first STX.
    pub fn new() -> Self {
        Self::default()
    }

    /// Feeds `bytes`; calls `on_frame` with each complete payload.
    pub fn push(&mut self, bytes: &[u8], mut on_frame: impl FnMut(&[u8])) {
        for &b in bytes {
            match (self.in_frame, b) {
                (false, STX) => {
                    self.in_frame = true;
                    self.overflowed = false;
                    self.buffer.clear();
                }
                (false, _) => self.stats.garbage_bytes += 1,
                (true, STX) => {
                    // A new frame starts inside the old one: the old one
                    // lost its end.
                    self.stats.truncated += 1;
                    self.overflowed = false;
                    self.buffer.clear();
                }
                (true, ETX) => {
                    self.in_frame = false;
                    if self.overflowed {
                        self.stats.oversized += 1;
                    } else {
                        self.stats.frames += 1;
                        on_frame(&self.buffer);
                    }
                    self.buffer.clear();
                }
                (true, _) => {
                    if self.buffer.len() < MAX_FRAME {
                        self.buffer.push(b);
                    } else {
                        self.overflowed = true;
                    }
                }
            }
        }
    }

    /// Forgets a partial frame (after a reconnect).
    pub fn reset(&mut self) {
        self.buffer.clear();
        self.in_frame = false;
        self.overflowed = false;
    }

    /// Counters.
    pub fn stats(&self) -> FramingStats {
        self.stats
    }
}

/// Wraps `payload` in STX/ETX.
pub fn frame(payload: &str) -> Vec<u8> {
    let mut out = Vec::with_capacity(payload.len() + 2);
    out.push(STX);
    out.extend_from_slice(payload.as_bytes());
    out.push(ETX);
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn frames_of(chunks: &[&[u8]]) -> (Vec<Vec<u8>>, FramingStats) {
        let mut sut = Framer::new();
        let mut out = Vec::new();
        for chunk in chunks {
            sut.push(chunk, |f| out.push(f.to_vec()));
        }
        (out, sut.stats())
    }

    #[test]
    fn split_and_joined_frames_come_out_whole() {
        let (out, stats) = frames_of(&[
            b"junk\x02sRA Lo",
            b"ng 1\x03\x02sAN Run 1\x03\x02sSN",
            b" x\x03",
        ]);
        assert_eq!(
            out,
            vec![
                b"sRA Long 1".to_vec(),
                b"sAN Run 1".to_vec(),
                b"sSN x".to_vec()
            ]
        );
        assert_eq!(stats.garbage_bytes, 4);
        assert_eq!(stats.frames, 3);
    }

    #[test]
    fn a_frame_without_its_end_is_counted_and_dropped() {
        let (out, stats) = frames_of(&[b"\x02sSN LMDsc\x02sAN Run 1\x03"]);
        assert_eq!(out, vec![b"sAN Run 1".to_vec()]);
        assert_eq!(stats.truncated, 1);
    }

    #[test]
    fn an_endless_frame_is_bounded() {
        let mut big = vec![STX];
        big.extend(std::iter::repeat_n(b'A', MAX_FRAME + 10));
        big.push(ETX);
        big.extend_from_slice(b"\x02ok\x03");
        let (out, stats) = frames_of(&[&big]);
        assert_eq!(out, vec![b"ok".to_vec()]);
        assert_eq!(stats.oversized, 1);
    }

    proptest! {
        #[test]
        fn any_bytes_in_any_chunks_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..4096), cut in 0usize..4096) {
            let cut = cut.min(bytes.len());
            let (a, b) = bytes.split_at(cut);
            let (out, stats) = frames_of(&[a, b]);
            prop_assert_eq!(out.len() as u64, stats.frames);
            for f in out {
                prop_assert!(!f.contains(&STX) && !f.contains(&ETX));
            }
        }

        #[test]
        fn framed_payloads_survive_any_split(payloads in proptest::collection::vec("[ -~]{0,60}", 1..8), cut in 0usize..600) {
            let mut wire = Vec::new();
            for p in &payloads {
                wire.extend(frame(p));
            }
            let cut = cut.min(wire.len());
            let (a, b) = wire.split_at(cut);
            let (out, _) = frames_of(&[a, b]);
            let expected: Vec<Vec<u8>> = payloads.iter().map(|p| p.as_bytes().to_vec()).collect();
            prop_assert_eq!(out, expected);
        }
    }
}
