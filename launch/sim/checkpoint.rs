//! A simulated process's state on record in the domain's run directory, so
//! that its restarted successor goes on from there instead of from the
//! start: the plant's motors, pose and simulated time (written every step),
//! the world's verdict so far.
//!
//! The plant writes a fixed-size record every millisecond of simulated
//! time, so the file has two slots written in turn, each with a sequence
//! number and a checksum: a process killed in the middle of a write leaves
//! the other slot intact, and the reader takes the newest valid one.
use std::fs::File;
use std::os::unix::fs::FileExt as _;
use std::path::Path;

/// Payload bytes of a slot.
pub const PAYLOAD: usize = 64;
const SLOT: usize = 8 + PAYLOAD + 8;

/// FNV-1a, 64 bit: enough to tell a torn or foreign record.
fn checksum(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(*b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// The writer of a two-slot record file.
#[derive(Debug)]
pub struct SlotWriter {
    file: File,
    seq: u64,
}

impl SlotWriter {
    /// Opens (creating, owner-only) `path`, continuing after `seq`.
    pub fn create(path: &Path, seq: u64) -> std::io::Result<Self> {
        use std::os::unix::fs::OpenOptionsExt as _;
        let file = std::fs::OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .mode(0o600)
            .open(path)?;
        Ok(Self { file, seq })
    }

    /// Writes `payload` into the older slot (one `pwrite`, no allocation).
    pub fn write(&mut self, payload: &[u8; PAYLOAD]) -> std::io::Result<()> {
        self.seq += 1;
        let mut slot = [0u8; SLOT];
        slot[..8].copy_from_slice(&self.seq.to_le_bytes());
        slot[8..8 + PAYLOAD].copy_from_slice(payload);
        let sum = checksum(&slot[..8 + PAYLOAD]);
        slot[8 + PAYLOAD..].copy_from_slice(&sum.to_le_bytes());
        let offset = (self.seq % 2) * SLOT as u64;
        self.file.write_all_at(&slot, offset)
    }
}

/// The newest valid record in `path`: (its sequence number, payload).
pub fn read_newest(path: &Path) -> Option<(u64, [u8; PAYLOAD])> {
    let bytes = std::fs::read(path).ok()?;
    bytes
        .chunks_exact(SLOT)
        .take(2)
        .filter_map(|slot| {
            let sum = u64::from_le_bytes(slot[8 + PAYLOAD..].try_into().ok()?);
            (sum == checksum(&slot[..8 + PAYLOAD])).then_some(())?;
            let seq = u64::from_le_bytes(slot[..8].try_into().ok()?);
            let payload: [u8; PAYLOAD] = slot[8..8 + PAYLOAD].try_into().ok()?;
            Some((seq, payload))
        })
        .max_by_key(|(seq, _)| *seq)
}

/// Packs f64s (at most 8) and a u64 into a payload.
pub fn pack(first: u64, values: &[f64]) -> [u8; PAYLOAD] {
    let mut out = [0u8; PAYLOAD];
    out[..8].copy_from_slice(&first.to_le_bytes());
    for (i, v) in values.iter().take(7).enumerate() {
        out[8 + 8 * i..16 + 8 * i].copy_from_slice(&v.to_le_bytes());
    }
    out
}

/// The inverse of [`pack`] for `N` values.
pub fn unpack<const N: usize>(payload: &[u8; PAYLOAD]) -> (u64, [f64; N]) {
    let mut first = [0u8; 8];
    first.copy_from_slice(&payload[..8]);
    let mut values = [0.0; N];
    for (i, v) in values.iter_mut().enumerate().take(7) {
        let mut b = [0u8; 8];
        b.copy_from_slice(&payload[8 + 8 * i..16 + 8 * i]);
        *v = f64::from_le_bytes(b);
    }
    (u64::from_le_bytes(first), values)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_newest_intact_slot_wins_and_a_torn_one_is_skipped() {
        let path = std::env::temp_dir().join(format!("agv-slots-{}", std::process::id()));
        let _ = std::fs::remove_file(&path);
        assert!(read_newest(&path).is_none());
        let mut w = SlotWriter::create(&path, 0).unwrap();
        w.write(&pack(10, &[1.0, 2.0])).unwrap();
        w.write(&pack(11, &[3.0, 4.0])).unwrap();
        let (seq, payload) = read_newest(&path).unwrap();
        assert_eq!(seq, 2);
        assert_eq!(unpack::<2>(&payload), (11, [3.0, 4.0]));
        // Tear the newest slot (seq 2 lives in slot 0): the older one is read.
        let f = std::fs::OpenOptions::new().write(true).open(&path).unwrap();
        f.write_all_at(&[0xff; 4], 20).unwrap();
        let (seq, payload) = read_newest(&path).unwrap();
        assert_eq!(seq, 1);
        assert_eq!(unpack::<2>(&payload), (10, [1.0, 2.0]));
        std::fs::remove_file(&path).unwrap();
    }
}
