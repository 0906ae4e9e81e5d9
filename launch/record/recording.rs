//! Reading a recording back, whole or cut short.
//!
//! A complete file is read through its summary. A file without one (the
//! recorder killed, the disk full, the power gone) is read from the start,
//! chunk by chunk, up to the first record that is cut off or fails its CRC:
//! every complete chunk's messages are there, the rest is reported lost.
use agv_shared::msg::Sample;
use anyhow::{Context as _, anyhow};
use mcap::sans_io::LinearReaderOptions;
use serde::de::DeserializeOwned;
use std::collections::BTreeMap;
use std::path::Path;

/// The metadata record naming the run.
pub const RECORDING_METADATA: &str = "agv.recording";
/// The metadata record with the recorder's counters.
pub const RECORDER_METADATA: &str = "agv.recorder";

/// The first bytes of every MCAP file.
const MAGIC: &[u8] = b"\x89MCAP0\r\n";

/// The longest record read, compressed or decompressed: a length beyond it
/// is damage, not data (this recorder's chunks are 1 MiB; other writers'
/// a few MiB). Without it a damaged length is an allocation of exabytes.
const RECORD_LIMIT: usize = 256 << 20;

/// A recording read into memory.
pub struct Recording {
    bytes: Vec<u8>,
    complete: bool,
    /// Whether the file had its footer (kept by [`Self::as_cut_short`]).
    footer: bool,
}

/// A channel of a recording.
#[derive(Debug, Clone)]
pub struct ChannelInfo {
    /// Topic.
    pub topic: String,
    /// Message encoding (`postcard` or `json`).
    pub encoding: String,
    /// Schema name (empty without one).
    pub schema: String,
    /// Schema text.
    pub schema_text: Vec<u8>,
}

/// One recorded message.
pub struct Recorded<'a> {
    /// Its channel's topic.
    pub topic: &'a str,
    /// Schema name, if any.
    pub schema: Option<&'a str>,
    /// When the recorder took it (the run's clock), ns.
    pub log_ns: u64,
    /// The sample's own stamp, ns.
    pub publish_ns: u64,
    /// The bytes.
    pub data: &'a [u8],
}

/// What reading a recording found.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Extent {
    /// Messages read.
    pub messages: u64,
    /// The latest log time among them (the run's clock), ns: a file cut
    /// short ends there.
    pub last_log_ns: u64,
    /// Whether the file has its summary and footer.
    pub complete: bool,
}

/// A sample from its recorded bytes: postcard with the trailing zero bytes
/// left out (`Recordable::raw`). Zeros decode as zeros in postcard (a zero
/// varint is one 0 byte, a zero float four), so a sample's zero tail is at
/// most its size in memory: padded with that many zeros, the sample decodes
/// whole; the padding must be all that is left. Files written before the
/// trimming decode the same way.
pub fn decode<T: Sample + DeserializeOwned>(data: &[u8]) -> Result<T, postcard::Error> {
    let mut padded = Vec::with_capacity(data.len() + size_of::<T>());
    padded.extend_from_slice(data);
    padded.resize(data.len() + size_of::<T>(), 0);
    let (sample, rest) = postcard::take_from_bytes::<T>(&padded)?;
    if padded.len() - rest.len() < data.len() {
        // The sample ended before the recorded bytes did.
        return Err(postcard::Error::DeserializeBadEncoding);
    }
    Ok(sample)
}

impl Recording {
    /// Reads `path`: a complete recording, or one cut short (see
    /// [`Self::complete`]).
    pub fn open(path: &Path) -> anyhow::Result<Self> {
        let meta =
            std::fs::metadata(path).with_context(|| format!("reading {}", path.display()))?;
        if !meta.is_file() {
            // A FIFO would block, a device (/dev/zero) never end.
            return Err(anyhow!("{} is not a regular file", path.display()));
        }
        let bytes = std::fs::read(path).with_context(|| format!("reading {}", path.display()))?;
        Self::from_bytes(bytes).with_context(|| format!("{} is no MCAP file", path.display()))
    }

    /// A recording from its bytes.
    pub fn from_bytes(bytes: Vec<u8>) -> anyhow::Result<Self> {
        if !bytes.starts_with(MAGIC) {
            return Err(anyhow!("it does not start with the MCAP magic"));
        }
        let complete = mcap::read::footer(&bytes).is_ok()
            && mcap::read::Summary::read(&bytes).is_ok_and(|s| s.is_some());
        Ok(Self {
            bytes,
            complete,
            footer: complete,
        })
    }

    /// Whether the file has its summary and footer; without them, only
    /// its complete chunks are read.
    pub fn complete(&self) -> bool {
        self.complete
    }

    /// The same file read as if cut short: up to the first damaged or
    /// incomplete chunk, without error (for recovering a damaged file).
    pub fn as_cut_short(self) -> Self {
        Self {
            complete: false,
            ..self
        }
    }

    /// Whether the file had its footer when opened.
    pub fn was_complete(&self) -> bool {
        self.footer
    }

    /// Every message in file order, each handed to `visit`. A file cut
    /// short ends at its last complete chunk; a complete file must read
    /// whole.
    pub fn for_each(&self, mut visit: impl FnMut(&Recorded)) -> anyhow::Result<Extent> {
        self.read_messages(|m| {
            visit(&Recorded {
                topic: &m.channel.topic,
                schema: m.channel.schema.as_ref().map(|s| s.name.as_str()),
                log_ns: m.log_time,
                publish_ns: m.publish_time,
                data: &m.data,
            });
        })
    }

    /// Every message as the `mcap` crate reads it, as [`Self::for_each`].
    /// A chunk's CRC is checked before any of its messages is handed on,
    /// and no record longer than [`RECORD_LIMIT`] is read: a damaged file
    /// is an error (complete) or ends the reading (cut short), never a
    /// crash.
    pub fn read_messages(&self, mut visit: impl FnMut(&mcap::Message)) -> anyhow::Result<Extent> {
        let options = LinearReaderOptions::default()
            .with_skip_end_magic(!self.complete)
            .with_prevalidate_chunk_crcs(true)
            .with_record_length_limit(RECORD_LIMIT);
        let mut extent = Extent {
            complete: self.complete,
            ..Extent::default()
        };
        for message in mcap::io::MessageReader::new_with_options(&self.bytes[..], options) {
            let m = match message {
                Ok(m) => m,
                Err(e) if self.complete => return Err(anyhow!("damaged: {e}")),
                // Cut short: what follows is the part that was lost.
                Err(_) => break,
            };
            visit(&m);
            extent.messages += 1;
            extent.last_log_ns = extent.last_log_ns.max(m.log_time);
        }
        Ok(extent)
    }

    /// The exactly recorded samples of `topic`, in order, with their log
    /// times.
    pub fn samples<T: Sample + DeserializeOwned>(
        &self,
        topic: &str,
    ) -> anyhow::Result<Vec<(u64, T)>> {
        let mut out = Vec::new();
        let mut failure = None;
        self.read_messages(|m| {
            if m.channel.topic != topic || failure.is_some() {
                return;
            }
            // The channel names its sample type: another layout (an older
            // version) would decode as garbage, or as zeros once padded.
            let recorded = m.channel.metadata.get("type_name").map(String::as_str);
            if recorded != Some(T::TYPE_NAME) {
                failure = Some(anyhow!(
                    "{topic}: recorded as {}, not {}",
                    recorded.unwrap_or("an unnamed type"),
                    T::TYPE_NAME
                ));
                return;
            }
            match decode::<T>(&m.data) {
                Ok(sample) => out.push((m.log_time, sample)),
                Err(e) => failure = Some(anyhow!("{topic}: undecodable sample: {e}")),
            }
        })?;
        failure.map_or(Ok(out), Err)
    }

    /// Every metadata record, by name, in file order (a later record of a
    /// name replaces an earlier one). A file cut short has those written
    /// before the cut.
    pub fn all_metadata(&self) -> anyhow::Result<BTreeMap<String, BTreeMap<String, String>>> {
        let mut out = BTreeMap::new();
        let records = if self.complete {
            mcap::read::LinearReader::new(&self.bytes)?
        } else {
            mcap::read::LinearReader::new_with_options(
                &self.bytes,
                mcap::read::Options::IgnoreEndMagic.into(),
            )?
        };
        for record in records {
            match record {
                Ok(mcap::records::Record::Metadata(m)) => {
                    out.insert(m.name, m.metadata);
                }
                Ok(_) => {}
                Err(e) if self.complete => return Err(e.into()),
                Err(_) => break,
            }
        }
        Ok(out)
    }

    /// A metadata record's entries.
    pub fn metadata(&self, name: &str) -> anyhow::Result<BTreeMap<String, String>> {
        self.all_metadata()?
            .remove(name)
            .ok_or_else(|| anyhow!("no metadata record {name:?}"))
    }

    /// What the recording says about its run (domain, clock, scenario).
    pub fn run_notes(&self) -> BTreeMap<String, String> {
        self.metadata(RECORDING_METADATA).unwrap_or_default()
    }

    /// The channels, sorted by topic: from the summary, or for a file cut
    /// short from the channel records read.
    pub fn channels(&self) -> anyhow::Result<Vec<ChannelInfo>> {
        let mut out: Vec<ChannelInfo> = if self.complete {
            let summary = mcap::read::Summary::read(&self.bytes)?
                .ok_or_else(|| anyhow!("no summary section"))?;
            summary.channels.values().map(|c| info(c)).collect()
        } else {
            let mut seen = BTreeMap::new();
            self.read_messages(|m| {
                seen.entry(m.channel.id).or_insert_with(|| info(&m.channel));
            })?;
            seen.into_values().collect()
        };
        out.sort_by(|a, b| a.topic.cmp(&b.topic));
        Ok(out)
    }
}

fn info(c: &mcap::Channel) -> ChannelInfo {
    let (name, data) = c.schema.as_ref().map_or((String::new(), Vec::new()), |s| {
        (s.name.clone(), s.data.to_vec())
    });
    ChannelInfo {
        topic: c.topic.clone(),
        encoding: c.message_encoding.clone(),
        schema: name,
        schema_text: data,
    }
}
