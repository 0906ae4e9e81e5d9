//! The MCAP side: writing what the recorder took into one file, or a
//! series of complete files ([`rotate`](super::rotate)).
//!
//! Layout: a channel per topic (`scan/front`, encoding `postcard`, no schema,
//! metadata `type_name`), the Foxglove views on `/`-channels (encoding
//! `json`, schema encoding `jsonschema`), a metadata record `agv.recording`
//! (domain, clock, scenario) first, so a file cut short still names its run,
//! and one `agv.recorder` at the end with what was recorded, lost and
//! dropped per topic.
use super::foxglove;
use super::rotate::{Limits, Series};
use super::sample::{Recordable, Taken, TopicCounts};
use anyhow::Context as _;
use crossbeam_channel::Receiver;
use mcap::records::{MessageHeader, Metadata};
use std::collections::{BTreeMap, HashMap};
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant, SystemTime};

pub use super::recording::{
    ChannelInfo, Extent, RECORDER_METADATA, RECORDING_METADATA, Recorded, Recording, decode,
};

/// Message encoding of the exact channels.
pub const RAW_ENCODING: &str = "postcard";

type McapWriter = mcap::Writer<BufWriter<File>>;

#[derive(Default)]
struct Channels {
    ids: HashMap<String, u16>,
    schemas: HashMap<&'static str, u16>,
    sequence: HashMap<u16, u32>,
}

impl Channels {
    fn raw(&mut self, w: &mut McapWriter, topic: &str, type_name: &str) -> mcap::McapResult<u16> {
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
        w: &mut McapWriter,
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

/// A chunk open this long (of wall time) is closed and the file synced,
/// so a quiet recording loses at most this much at a power cut.
const SYNC_EVERY: Duration = Duration::from_secs(5);

/// An MCAP writer on `out` with the recorder's chunking and compression.
pub(super) fn writer(out: File, compression: Compression) -> mcap::McapResult<McapWriter> {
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

/// Where and how to write.
#[derive(Debug, Clone)]
pub struct Output {
    /// The file, or the name of the series (`run.mcap`: `run-0000.mcap`, ...).
    pub path: PathBuf,
    /// Chunk compression.
    pub compression: Compression,
    /// When to split, what to keep.
    pub limits: Limits,
    /// Notes on the run, written first into every file.
    pub notes: Vec<(String, String)>,
}

/// What the writer thread shares with the recorder's heartbeat.
#[derive(Debug, Default)]
pub struct WriterStatus {
    failed: AtomicBool,
}

impl WriterStatus {
    /// Whether writing failed (the disk full, the file gone): nothing is
    /// recorded any more.
    pub fn failed(&self) -> bool {
        self.failed.load(Ordering::Relaxed)
    }
}

/// What the writer did.
#[derive(Debug, Default)]
pub struct Written {
    /// Messages written.
    pub messages: u64,
    /// The files, in order.
    pub files: Vec<PathBuf>,
    /// Why writing stopped early, if it did.
    pub failure: Option<String>,
    /// Samples taken after writing failed, not written.
    pub not_written: u64,
}

/// One open file of the recording.
struct Segment {
    w: McapWriter,
    /// The same file, for its size and for syncing.
    file: File,
    path: PathBuf,
    channels: Channels,
    first_log_ns: Option<u64>,
    synced: Instant,
    failures: u64,
}

impl Segment {
    /// Opens `path`: a new file for a series' `index` (never one that
    /// exists: `ErrorKind::AlreadyExists`), the one output replaced
    /// otherwise.
    fn open(path: &Path, index: Option<u64>) -> std::io::Result<File> {
        use std::os::unix::fs::OpenOptionsExt as _;
        let mut options = std::fs::OpenOptions::new();
        options
            .write(true)
            // Not through a link: a recorder running as a service must not
            // be made to overwrite what a link points at. Not blocking: a
            // FIFO without a reader is refused, not waited on.
            .custom_flags(libc::O_NOFOLLOW | libc::O_NONBLOCK);
        if index.is_some() {
            options.create_new(true);
        } else {
            options.create(true).truncate(true);
        }
        let file = options.open(path).map_err(|e| {
            if e.raw_os_error() == Some(libc::ELOOP) {
                std::io::Error::other("it is a symbolic link: refused")
            } else {
                e
            }
        })?;
        if !file.metadata()?.is_file() {
            return Err(std::io::Error::other("not a regular file"));
        }
        Ok(file)
    }

    fn create(
        file: File,
        path: &Path,
        output: &Output,
        index: Option<u64>,
    ) -> anyhow::Result<Self> {
        let handle = file.try_clone()?;
        let mut w = writer(file, output.compression)?;
        let mut notes: BTreeMap<String, String> = output.notes.iter().cloned().collect();
        if let Some(i) = index {
            notes.insert("segment".to_owned(), i.to_string());
        }
        w.write_metadata(&Metadata {
            name: RECORDING_METADATA.to_owned(),
            metadata: notes,
        })?;
        Ok(Self {
            w,
            file: handle,
            path: path.to_path_buf(),
            channels: Channels::default(),
            first_log_ns: None,
            synced: Instant::now(),
            failures: 0,
        })
    }

    fn write(&mut self, taken: &Taken) -> mcap::McapResult<u64> {
        self.first_log_ns.get_or_insert(taken.log_ns);
        let publish_time = taken.sample.stamp_ns();
        let mut written = 0;
        match taken.sample.raw() {
            Ok(bytes) => {
                let channel_id =
                    self.channels
                        .raw(&mut self.w, taken.topic, taken.sample.type_name())?;
                let header = MessageHeader {
                    channel_id,
                    sequence: self.channels.next_sequence(channel_id),
                    log_time: taken.log_ns,
                    publish_time,
                };
                self.w.write_to_known_channel(&header, &bytes)?;
                written += 1;
            }
            Err(_) => self.failures += 1,
        }
        for view in taken.sample.views(taken.topic) {
            let channel_id = self.channels.view(&mut self.w, &view, &*taken.sample)?;
            let header = MessageHeader {
                channel_id,
                sequence: self.channels.next_sequence(channel_id),
                log_time: taken.log_ns,
                publish_time,
            };
            self.w.write_to_known_channel(&header, &view.data)?;
            written += 1;
        }
        if self.synced.elapsed() >= SYNC_EVERY {
            self.w.flush()?;
            self.file.sync_data()?;
            self.synced = Instant::now();
        }
        Ok(written)
    }

    fn full(&self, limits: &Limits, log_ns: u64) -> bool {
        let bytes = self.file.metadata().map_or(0, |m| m.len());
        let span = Duration::from_nanos(log_ns.saturating_sub(self.first_log_ns.unwrap_or(log_ns)));
        limits.full(bytes, span)
    }

    /// The counters, the summary and the footer: a complete file.
    fn finish(mut self, counts: &[(&'static str, TopicCounts)]) -> anyhow::Result<PathBuf> {
        let mut recorder =
            BTreeMap::from([("encode_failures".to_owned(), self.failures.to_string())]);
        for (topic, c) in counts {
            recorder.insert(format!("{topic}.recorded"), c.recorded.to_string());
            recorder.insert(format!("{topic}.lost"), c.lost.to_string());
            recorder.insert(format!("{topic}.dropped"), c.dropped.to_string());
        }
        self.w.write_metadata(&Metadata {
            name: RECORDER_METADATA.to_owned(),
            metadata: recorder,
        })?;
        self.w.finish()?;
        // The footer is in the buffer until the buffer is flushed; a
        // failure there is a failure of the file.
        self.w
            .into_inner()
            .into_inner()
            .map_err(std::io::IntoInnerError::into_error)?
            .sync_data()?;
        Ok(self.path)
    }
}

/// Deletes the series' files beyond the budget, never `current`, and says
/// which.
fn prune(series: &Series, limits: &Limits, current: &Path) {
    for gone in series.prune(limits, current, SystemTime::now()) {
        tracing::info!(file = %gone.display(), "deleted: beyond the recording budget");
    }
}

/// `e` with its causes (the OS error behind an MCAP write error: "No space
/// left on device").
fn with_causes(e: &dyn std::error::Error) -> String {
    let mut out = e.to_string();
    let mut cause = e.source();
    while let Some(c) = cause {
        out.push_str(": ");
        out.push_str(&c.to_string());
        cause = c.source();
    }
    out
}

/// The recording being written: the file open, or the series' current
/// file.
pub struct Writer {
    output: Output,
    series: Option<Series>,
    index: u64,
    segment: Segment,
}

impl Writer {
    /// Creates the (first) file: a path that cannot be written is an error
    /// before anything is recorded.
    pub fn create(output: Output) -> anyhow::Result<Self> {
        if output.path.is_dir() || output.path.as_os_str().to_string_lossy().ends_with('/') {
            return Err(anyhow::anyhow!(
                "{} is a directory: name a file (run.mcap)",
                output.path.display()
            ));
        }
        let series = output.limits.splits().then(|| Series::new(&output.path));
        let (segment, index) = match &series {
            Some(s) => {
                let first = Self::next_in_series(s, s.next_index(), &output)?;
                // A recorder that never fills a file (a vehicle switched
                // off every evening) still keeps the budget: at each start.
                prune(s, &output.limits, &first.0.path);
                first
            }
            None => {
                let file = Segment::open(&output.path, None)
                    .with_context(|| format!("creating {}", output.path.display()))?;
                (Segment::create(file, &output.path, &output, None)?, 0)
            }
        };
        Ok(Self {
            output,
            series,
            index,
            segment,
        })
    }

    /// The series' first free file from `index` on: a name taken since
    /// (another recorder on the same series, a link planted) is skipped,
    /// never overwritten.
    fn next_in_series(
        series: &Series,
        mut index: u64,
        output: &Output,
    ) -> anyhow::Result<(Segment, u64)> {
        for _ in 0..1000 {
            let path = series.path(index);
            match Segment::open(&path, Some(index)) {
                Ok(file) => return Ok((Segment::create(file, &path, output, Some(index))?, index)),
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                    index = index.checked_add(1).ok_or_else(|| {
                        anyhow::anyhow!("{}: no file number left", path.display())
                    })?;
                }
                Err(e) => return Err(anyhow::anyhow!("creating {}: {e}", path.display())),
            }
        }
        Err(anyhow::anyhow!(
            "{}: 1000 file names of the series taken",
            series.path(index).display()
        ))
    }

    /// The file being written.
    pub fn path(&self) -> &Path {
        &self.segment.path
    }

    /// Finishes the current file and opens the next of the series, then
    /// keeps the directory within its budget.
    fn rotate(&mut self, series: &Series, out: &mut Written) -> anyhow::Result<()> {
        let from = self
            .index
            .checked_add(1)
            .ok_or_else(|| anyhow::anyhow!("no file number left"))?;
        // Room first: on a disk the budget keeps from filling, the next
        // file must fit.
        prune(series, &self.output.limits, &self.segment.path);
        let (next, index) = Self::next_in_series(series, from, &self.output)?;
        self.index = index;
        let done = std::mem::replace(&mut self.segment, next);
        let path = done.finish(&[])?;
        tracing::info!(file = %path.display(), "recording file complete");
        out.files.push(path);
        prune(series, &self.output.limits, &self.segment.path);
        Ok(())
    }

    /// Writes everything `samples` brings until it closes, splitting and
    /// pruning as the limits say. A write that fails (a full disk) ends
    /// the writing, not the recorder: `status` says so, and what follows is
    /// counted as not written. The last file gets the recorder's counters
    /// (`counts`, sent when the recorder stops).
    pub fn run(
        mut self,
        samples: &Receiver<Taken>,
        counts: &Receiver<Vec<(&'static str, TopicCounts)>>,
        status: &WriterStatus,
    ) -> Written {
        let mut out = Written::default();
        let fail = |out: &mut Written, why: String| {
            tracing::error!("recording stopped: {why}");
            status.failed.store(true, Ordering::Relaxed);
            out.failure = Some(why);
        };
        let series = self.series.clone();
        for taken in samples {
            if out.failure.is_some() {
                out.not_written += 1;
                continue;
            }
            if let Some(series) = &series
                && self.segment.full(&self.output.limits, taken.log_ns)
                && let Err(e) = self.rotate(series, &mut out)
            {
                fail(&mut out, format!("starting the next file: {e:#}"));
                out.not_written += 1;
                continue;
            }
            match self.segment.write(&taken) {
                Ok(n) => out.messages += n,
                Err(e) => {
                    // Dropping the writer tries to finish the file; on a
                    // full disk that fails too, and the complete chunks
                    // stay readable (`agv record --recover`).
                    let why = with_causes(&e);
                    fail(
                        &mut out,
                        format!("writing {}: {why}", self.segment.path.display()),
                    );
                    out.not_written += 1;
                }
            }
        }
        let path = self.segment.path.clone();
        if out.failure.is_none() {
            let counts = counts.try_recv().unwrap_or_default();
            if let Err(e) = self.segment.finish(&counts) {
                fail(&mut out, format!("finishing {}: {e:#}", path.display()));
            }
        }
        out.files.push(path);
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use agv_shared::msg::{Sample, ScanFrame, Track, TrackList};
    use serde::de::DeserializeOwned;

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

#[cfg(test)]
mod series_tests {
    use super::*;

    fn output(path: PathBuf) -> Output {
        Output {
            path,
            compression: Compression::Zstd,
            limits: Limits {
                max_bytes: Some(1 << 20),
                ..Limits::default()
            },
            notes: Vec::new(),
        }
    }

    #[test]
    fn a_series_never_overwrites_a_file_or_writes_through_a_link() {
        let dir = std::env::temp_dir().join(format!("agv-series-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("run-0000.mcap"), b"an earlier run").unwrap();
        let target = dir.join("precious");
        std::fs::write(&target, b"precious").unwrap();
        std::os::unix::fs::symlink(&target, dir.join("run-0001.mcap")).unwrap();
        // A name near the end of the numbers: ignored, not wrapped to 0.
        std::fs::write(dir.join("run-18446744073709551615.mcap"), b"").unwrap();
        let first = Writer::create(output(dir.join("run.mcap"))).unwrap();
        assert_eq!(first.path(), dir.join("run-0002.mcap"));
        // A second recorder on the same series takes the next free name.
        let second = Writer::create(output(dir.join("run.mcap"))).unwrap();
        assert_eq!(second.path(), dir.join("run-0003.mcap"));
        drop((first, second));
        assert_eq!(
            std::fs::read(dir.join("run-0000.mcap")).unwrap(),
            b"an earlier run"
        );
        assert_eq!(std::fs::read(&target).unwrap(), b"precious");
        // A directory is no output.
        assert!(Writer::create(output(dir.clone())).is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
