//! Frames: `STX (0x02) | LEN | MODE | FUNCTION | DATA | BCC`. LEN counts the
//! whole frame (data + 5); BCC is the XOR of every byte before it, so the
//! XOR of a whole valid frame is 0 (docs/protocols.md#framing-and-checksum).

/// Start of a frame.
pub const STX: u8 = 0x02;
/// Bytes a frame adds around its data.
pub const OVERHEAD: usize = 5;
/// Most data a frame can carry (LEN is one byte).
pub const MAX_DATA: usize = 255 - OVERHEAD;

/// A telegram: mode and function letters and the data bytes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Frame {
    /// Mode letter (`S`, `P`, `R`, `M`, `U`, `D`).
    pub mode: u8,
    /// Function letter.
    pub function: u8,
    /// Data, little-endian fields.
    pub data: Vec<u8>,
}

/// A frame that cannot be built.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum FrameError {
    /// More data than LEN can describe.
    #[error("{len} data bytes exceed the {MAX_DATA}-byte maximum")]
    TooLong {
        /// The data length.
        len: usize,
    },
}

impl Frame {
    /// A frame.
    pub fn new(mode: u8, function: u8, data: Vec<u8>) -> Self {
        Self {
            mode,
            function,
            data,
        }
    }

    /// The bytes on the wire.
    pub fn encode(&self) -> Result<Vec<u8>, FrameError> {
        if self.data.len() > MAX_DATA {
            return Err(FrameError::TooLong {
                len: self.data.len(),
            });
        }
        let mut out = Vec::with_capacity(self.data.len() + OVERHEAD);
        out.push(STX);
        out.push((self.data.len() + OVERHEAD) as u8);
        out.push(self.mode);
        out.push(self.function);
        out.extend_from_slice(&self.data);
        out.push(bcc(&out));
        Ok(out)
    }
}

/// XOR of `bytes`.
pub fn bcc(bytes: &[u8]) -> u8 {
    bytes.iter().fold(0, |acc, b| acc ^ b)
}

/// What the framer discarded, cumulative.
#[derive(Debug, Default, Clone, Copy, PartialEq, Eq)]
pub struct FramerStats {
    /// Frames delivered.
    pub frames: u64,
    /// Bytes skipped while looking for a frame start.
    pub garbage_bytes: u64,
    /// Candidate frames with a wrong checksum.
    pub bad_checksums: u64,
    /// Candidate frames with an impossible LEN.
    pub bad_lengths: u64,
}

/// Turns a byte stream into frames, resynchronising like the reference
/// driver: a wrong BCC or LEN means "this 0x02 was not a frame start", so
/// the search resumes at the next 0x02. A frame split across reads waits
/// for its remaining bytes.
#[derive(Debug, Default)]
pub struct Framer {
    buffer: Vec<u8>,
    stats: FramerStats,
}

impl Framer {
    /// An empty framer.
    pub fn new() -> Self {
        Self::default()
    }

    /// Feeds `bytes`; calls `on_frame` with each valid frame.
    pub fn push(&mut self, bytes: &[u8], mut on_frame: impl FnMut(Frame)) {
        self.buffer.extend_from_slice(bytes);
        let mut start = 0;
        loop {
            let rest = &self.buffer[start..];
            let Some(stx) = rest.iter().position(|&b| b == STX) else {
                self.stats.garbage_bytes += rest.len() as u64;
                start = self.buffer.len();
                break;
            };
            self.stats.garbage_bytes += stx as u64;
            start += stx;
            let rest = &self.buffer[start..];
            if rest.len() < 2 {
                break;
            }
            let len = rest[1] as usize;
            if len < OVERHEAD {
                self.stats.bad_lengths += 1;
                self.stats.garbage_bytes += 1;
                start += 1;
                continue;
            }
            if rest.len() < len {
                break; // wait for the rest
            }
            let candidate = &rest[..len];
            if bcc(candidate) != 0 {
                self.stats.bad_checksums += 1;
                self.stats.garbage_bytes += 1;
                start += 1;
                continue;
            }
            self.stats.frames += 1;
            on_frame(Frame::new(
                candidate[2],
                candidate[3],
                candidate[4..len - 1].to_vec(),
            ));
            start += len;
        }
        self.buffer.drain(..start);
    }

    /// Drops buffered bytes (before a new request, as the reference driver
    /// flushes the line).
    pub fn clear(&mut self) {
        self.stats.garbage_bytes += self.buffer.len() as u64;
        self.buffer.clear();
    }

    /// Counters.
    pub fn stats(&self) -> FramerStats {
        self.stats
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn frames(chunks: &[&[u8]]) -> (Vec<Frame>, FramerStats) {
        let mut sut = Framer::new();
        let mut out = Vec::new();
        for c in chunks {
            sut.push(c, |f| out.push(f));
        }
        (out, sut.stats())
    }

    #[test]
    fn brief_examples_encode_byte_for_byte() {
        assert_eq!(
            Frame::new(b'S', b'A', vec![]).encode(),
            Ok(vec![0x02, 0x05, 0x53, 0x41, 0x15])
        );
        assert_eq!(
            Frame::new(b'P', b'A', vec![]).encode(),
            Ok(vec![0x02, 0x05, 0x50, 0x41, 0x16])
        );
        assert_eq!(
            Frame::new(b'P', b'P', vec![]).encode(),
            Ok(vec![0x02, 0x05, 0x50, 0x50, 0x07])
        );
        assert_eq!(
            Frame::new(b'P', b'N', vec![4]).encode(),
            Ok(vec![0x02, 0x06, 0x50, 0x4E, 0x04, 0x1E])
        );
        assert_eq!(
            Frame::new(b'R', b'S', vec![0, 45]).encode(),
            Ok(vec![0x02, 0x07, 0x52, 0x53, 0x00, 0x2D, 0x29])
        );
        assert_eq!(
            Frame::new(b'P', b'O', vec![0xE8, 0x03, 0, 0, 0x30, 0x75, 0, 0]).encode(),
            Ok(vec![
                0x02, 0x0D, 0x50, 0x4F, 0xE8, 0x03, 0x00, 0x00, 0x30, 0x75, 0x00, 0x00, 0xBE
            ])
        );
        assert!(matches!(
            Frame::new(b'P', b'P', vec![0; 251]).encode(),
            Err(FrameError::TooLong { len: 251 })
        ));
    }

    #[test]
    fn garbage_bad_checksums_and_splits_are_survived() {
        let good = Frame::new(b'P', b'P', vec![1, 2, 3])
            .encode()
            .expect("encode");
        let mut corrupt = good.clone();
        corrupt[5] ^= 0xFF;
        let mut wire = b"\xff\x00junk".to_vec();
        wire.extend(&corrupt);
        wire.extend(&good);
        let (a, b) = wire.split_at(wire.len() - 3);
        let (out, stats) = frames(&[a, b]);
        assert_eq!(out, vec![Frame::new(b'P', b'P', vec![1, 2, 3])]);
        assert!(stats.bad_checksums >= 1);
        assert!(stats.garbage_bytes >= 6);
    }

    proptest! {
        #[test]
        fn frames_survive_any_split_and_leading_garbage(
            payloads in prop::collection::vec((any::<u8>(), any::<u8>(), prop::collection::vec(any::<u8>(), 0..40)), 1..6),
            junk in prop::collection::vec(3u8..=255, 0..20),
            cut in 0usize..400,
        ) {
            let mut wire = junk.clone();
            let mut expected = Vec::new();
            for (m, f, d) in payloads {
                let frame = Frame::new(m, f, d);
                wire.extend(frame.encode().expect("fits"));
                expected.push(frame);
            }
            let cut = cut.min(wire.len());
            let (a, b) = wire.split_at(cut);
            let (out, _) = frames(&[a, b]);
            prop_assert_eq!(out, expected);
        }

        #[test]
        fn arbitrary_bytes_never_panic_and_only_valid_frames_come_out(bytes in prop::collection::vec(any::<u8>(), 0..2000)) {
            let (out, stats) = frames(&[&bytes]);
            prop_assert_eq!(out.len() as u64, stats.frames);
            for f in out {
                let encoded = f.encode().expect("re-encodes");
                prop_assert_eq!(bcc(&encoded), 0);
            }
        }
    }
}
