//! The MCAP side: writing what the recorder took, reading a recording back.
//!
//! Layout: a channel per topic (`scan/front`, encoding `postcard`, no schema,
//! metadata `type_name`), the Foxglove views on `/`-channels (encoding
//! `json`, schema encoding `jsonschema`), a metadata record `agv.recording`
//! (domain, clock, scenario) and one `agv.recorder` with what was recorded,
//! lost and dropped per topic.
use super::foxglove;
use super::sample::{Recordable, Taken, TopicCounts};
use agv_shared::msg::Sample;
use anyhow::{Context as _, anyhow};
use crossbeam_channel::Receiver;
use mcap::records::{MessageHeader, Metadata};
use serde::de::DeserializeOwned;
use std::collections::{BTreeMap, HashMap};
use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

/// The metadata record naming the run.
pub const RECORDING_METADATA: &str = "agv.recording";
/// The metadata record with the recorder's counters.
pub const RECORDER_METADATA: &str = "agv.recorder";
/// Message encoding of the exact channels.
pub const RAW_ENCODING: &str = "postcard";

struct Channels {
    ids: HashMap<String, u16>,
    schemas: HashMap<&'static str, u16>,
    sequence: HashMap<u16, u32>,
}

impl Channels {
    fn raw(
        &mut self,
        w: &mut mcap::Writer<BufWriter<File>>,
        topic: &str,
        type_name: &str,
    ) -> mcap::McapResult<u16> {
        if let Some(id) = self.ids.get(topic) {
            return Ok(*id);
        }
        let meta = BTreeMap::from([
            ("type_name".to_owned(), type_name.to_owned()),
            // See `decode`.
            ("trailing_zeros".to_owned(), "trimmed".to_owned()),
        ]);
        let id = w.add_channel(0, topic, RAW_ENCODING, &meta)?;
        self.ids.insert(topic.to_owned(), id);
        Ok(id)
    }

    fn view(
        &mut self,
        w: &mut mcap::Writer<BufWriter<File>>,
        view: &foxglove::View,
        sample: &dyn Recordable,
    ) -> mcap::McapResult<u16> {
        if let Some(id) = self.ids.get(&view.channel) {
            return Ok(*id);
        }
        let schema = match self.schemas.get(view.schema) {
            Some(id) => *id,
            None => {
                let text = sample.schema_text(view.schema);
                let id = w.add_schema(view.schema, "jsonschema", &text)?;
                self.schemas.insert(view.schema, id);
                id
            }
        };
        let id = w.add_channel(schema, &view.channel, "json", &BTreeMap::new())?;
        self.ids.insert(view.channel.clone(), id);
        Ok(id)
    }

    fn next_sequence(&mut self, channel: u16) -> u32 {
        let s = self.sequence.entry(channel).or_default();
        *s = s.wrapping_add(1);
        *s
    }
}

/// How chunks are compressed (`agv record --compression`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum Compression {
    /// zstd: the smallest files (about 8x on a mission), the default.
    #[default]
    Zstd,
    /// lz4: faster, larger.
    Lz4,
    /// Uncompressed chunks.
    None,
}

/// Uncompressed bytes per chunk. A chunk is what a reader decompresses to
/// seek, and what a recorder killed mid-run loses at most: about a second
/// of a mission.
pub const CHUNK_BYTES: u64 = 1 << 20;

fn writer(out: File, compression: Compression) -> mcap::McapResult<mcap::Writer<BufWriter<File>>> {
    let compression = match compression {
        Compression::Zstd => Some(mcap::Compression::Zstd),
        Compression::Lz4 => Some(mcap::Compression::Lz4),
        Compression::None => None,
    };
    mcap::WriteOptions::new()
        .compression(compression)
        .chunk_size(Some(CHUNK_BYTES))
        // One thread: the recorder shares the vehicle's cores with the
        // wheel loop, and zstd keeps up with a mission on one.
        .compression_threads(0)
        .profile("")
        .library(concat!("agv ", env!("CARGO_PKG_VERSION")))
        .create(BufWriter::new(out))
}

/// Writes everything `samples` brings until it closes, then the metadata;
/// returns the number of messages written.
pub fn write(
    out: File,
    compression: Compression,
    samples: &Receiver<Taken>,
    notes: Vec<(String, String)>,
    counts: &Receiver<Vec<(&'static str, TopicCounts)>>,
) -> anyhow::Result<u64> {
    let mut w = writer(out, compression)?;
    let mut channels = Channels {
        ids: HashMap::new(),
        schemas: HashMap::new(),
        sequence: HashMap::new(),
    };
    let mut written = 0u64;
    let mut failures = 0u64;
    for taken in samples {
        let publish_time = taken.sample.stamp_ns();
        match taken.sample.raw() {
            Ok(bytes) => {
                let channel_id = channels.raw(&mut w, taken.topic, taken.sample.type_name())?;
                let header = MessageHeader {
                    channel_id,
                    sequence: channels.next_sequence(channel_id),
                    log_time: taken.log_ns,
                    publish_time,
                };
                w.write_to_known_channel(&header, &bytes)?;
                written += 1;
            }
            Err(_) => failures += 1,
        }
        for view in taken.sample.views(taken.topic) {
            let channel_id = channels.view(&mut w, &view, &*taken.sample)?;
            let header = MessageHeader {
                channel_id,
                sequence: channels.next_sequence(channel_id),
                log_time: taken.log_ns,
                publish_time,
            };
            w.write_to_known_channel(&header, &view.data)?;
            written += 1;
        }
    }
    w.write_metadata(&Metadata {
        name: RECORDING_METADATA.to_owned(),
        metadata: notes.into_iter().collect(),
    })?;
    let mut recorder = BTreeMap::from([("encode_failures".to_owned(), failures.to_string())]);
    for (topic, c) in counts.try_recv().unwrap_or_default() {
        recorder.insert(format!("{topic}.recorded"), c.recorded.to_string());
        recorder.insert(format!("{topic}.lost"), c.lost.to_string());
        recorder.insert(format!("{topic}.dropped"), c.dropped.to_string());
    }
    w.write_metadata(&Metadata {
        name: RECORDER_METADATA.to_owned(),
        metadata: recorder,
    })?;
    w.finish()?;
    Ok(written)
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

/// A recording read into memory.
pub struct Recording {
    bytes: Vec<u8>,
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

impl Recording {
    /// Reads `path`.
    pub fn open(path: &Path) -> anyhow::Result<Self> {
        let bytes = std::fs::read(path).with_context(|| format!("reading {}", path.display()))?;
        mcap::read::footer(&bytes)
            .with_context(|| format!("{} is no MCAP file", path.display()))?;
        Ok(Self { bytes })
    }

    /// Every message in file order, each handed to `visit`.
    pub fn for_each(&self, mut visit: impl FnMut(&Recorded)) -> anyhow::Result<()> {
        for message in mcap::MessageStream::new(&self.bytes)? {
            let m = message?;
            visit(&Recorded {
                topic: &m.channel.topic,
                schema: m.channel.schema.as_ref().map(|s| s.name.as_str()),
                log_ns: m.log_time,
                publish_ns: m.publish_time,
                data: &m.data,
            });
        }
        Ok(())
    }

    /// The exactly recorded samples of `topic`, in order, with their log
    /// times.
    pub fn samples<T: Sample + DeserializeOwned>(
        &self,
        topic: &str,
    ) -> anyhow::Result<Vec<(u64, T)>> {
        let mut out = Vec::new();
        let mut failure = None;
        self.for_each(|m| {
            if m.topic == topic && failure.is_none() {
                match decode::<T>(m.data) {
                    Ok(sample) => out.push((m.log_ns, sample)),
                    Err(e) => failure = Some(anyhow!("{topic}: undecodable sample: {e}")),
                }
            }
        })?;
        failure.map_or(Ok(out), Err)
    }

    /// A metadata record's entries.
    pub fn metadata(&self, name: &str) -> anyhow::Result<BTreeMap<String, String>> {
        for record in mcap::read::LinearReader::new(&self.bytes)? {
            if let mcap::records::Record::Metadata(m) = record?
                && m.name == name
            {
                return Ok(m.metadata);
            }
        }
        Err(anyhow!("no metadata record {name:?}"))
    }

    /// The channels, sorted by topic.
    pub fn channels(&self) -> anyhow::Result<Vec<ChannelInfo>> {
        let summary =
            mcap::read::Summary::read(&self.bytes)?.ok_or_else(|| anyhow!("no summary section"))?;
        let mut out: Vec<_> = summary
            .channels
            .values()
            .map(|c| {
                let (name, data) = c.schema.as_ref().map_or((String::new(), Vec::new()), |s| {
                    (s.name.clone(), s.data.to_vec())
                });
                ChannelInfo {
                    topic: c.topic.clone(),
                    encoding: c.message_encoding.clone(),
                    schema: name,
                    schema_text: data,
                }
            })
            .collect();
        out.sort_by(|a, b| a.topic.cmp(&b.topic));
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use agv_shared::msg::{ScanFrame, Track, TrackList};

    fn round_trip<T: Sample + serde::Serialize + DeserializeOwned + PartialEq>(sample: T) {
        let raw = Recordable::raw(&sample).unwrap();
        assert!(raw.last() != Some(&0), "the zero tail is trimmed");
        assert_eq!(decode::<T>(&raw).unwrap(), sample);
        // ... and untrimmed bytes (older files) decode the same.
        assert_eq!(
            decode::<T>(&postcard::to_allocvec(&sample).unwrap()).unwrap(),
            sample
        );
    }

    #[test]
    fn trimmed_samples_decode_exactly() {
        let mut list = TrackList {
            count: 2,
            ..TrackList::default()
        };
        list.tracks[0] = Track {
            id: 7,
            position_m: [1.0, -2.0],
            ..Track::default()
        };
        list.tracks[1] = Track {
            id: 9,
            age_s: 0.5,
            ..Track::default()
        };
        list.header.stamp_ns = 123;
        let raw = Recordable::raw(&list).unwrap();
        // About 120 bytes a track, instead of 8 kB for any list.
        assert!(raw.len() < 300, "{} bytes for two tracks", raw.len());
        round_trip(list);
        round_trip(TrackList::default());
        let mut scan = ScanFrame {
            count: 3,
            ..ScanFrame::default()
        };
        scan.ranges_m[..3].copy_from_slice(&[1.0, 0.0, 2.5]);
        round_trip(scan);
    }

    #[test]
    fn bytes_beyond_a_sample_are_refused() {
        let mut raw = Recordable::raw(&TrackList::default()).unwrap();
        raw.resize(size_of::<TrackList>() * 3, 1);
        assert!(decode::<TrackList>(&raw).is_err());
    }
}
