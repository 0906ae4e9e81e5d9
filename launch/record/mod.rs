//! `agv record -o FILE.mcap`: every chosen topic of the domain into an MCAP
//! file. The recorder is one more subscriber with its own queues: it never
//! slows a publisher (iceoryx2 overwrites the oldest sample of a full
//! subscriber queue), and what it missed is counted from the samples'
//! sequence numbers and reported, in the log and in the file.
//!
//! Each sample is written twice: exactly, as postcard on the channel named
//! like the topic (`scan/front`, message encoding `postcard`, for `agv
//! replay`), and as a Foxglove view on a `/`-channel ([`foxglove`]). The
//! subscriber thread only copies samples into a bounded crossbeam channel;
//! a writer thread encodes and writes, so a slow disk delays the file, not
//! the draining.
pub mod file;
pub mod foxglove;
#[cfg(feature = "live")]
pub mod live;
mod recording;
pub mod recover;
pub mod rotate;
mod sample;

pub use sample::{Taken, TopicCounts};

use crate::args::{Common, MAX_DURATION_S, duration_in, parse_duration, size_at_least};
use crate::context::Context;
use crate::exit::{self, Outcome};
use agv_shared::clock::Clock;
use agv_shared::heartbeat::HeartbeatSender;
use agv_shared::msg::{Sample, ServiceState};
use agv_shared::topics::{self, Topic, TopicVisitor};
use agv_shared::transport::{Subscriber, TransportError};
use anyhow::Context as _;
use clap::Args;
use core::time::Duration;
use crossbeam_channel::{Sender, TrySendError};
use iceoryx2::prelude::*;
use serde::Serialize;
use std::path::PathBuf;
use std::time::Instant;

/// `agv record`.
#[derive(Debug, Clone, Args)]
#[command(
    group(clap::ArgGroup::new("split").args(["max_size", "max_duration"]).multiple(true)),
    after_help = "Channels: each topic exactly (postcard, for `agv replay`) and as a \
Foxglove view (/scan LaserScan, /tf, /pose/* PoseInFrame, /tracks SceneUpdate, /agv/<topic> \
the sample's fields).\n\n\
A write that fails (a full disk) stops the recording, not the recorder: its heartbeat says \
degraded, and it exits 2 when stopped.\n\n\
Examples:\n  agv record -o run.mcap --duration 30s\n  \
agv record -o /var/log/agv/run.mcap --max-size 500MB --keep-size 20GB --keep-age 7d\n  \
agv record --recover run.mcap            # writes run.recovered.mcap"
)]
pub struct RecordArgs {
    /// The MCAP file to write (replaced if it exists, never through a
    /// link). With --max-size or --max-duration, the name of a series:
    /// NAME-0000.mcap, NAME-0001.mcap, ..., numbered on after the files of
    /// that name already in the directory. With --recover, the recovered
    /// copy [default: FILE.recovered.mcap].
    #[arg(
        short,
        long,
        value_name = "FILE.mcap",
        required_unless_present = "recover"
    )]
    pub output: Option<PathBuf>,
    /// Topics to record, comma-separated [default: scan/front, pose/nav,
    /// pose/fused, pose/true, tracks, drive/command, goal, wheels/state].
    #[arg(long, value_delimiter = ',', value_name = "TOPIC,...")]
    pub topics: Vec<String>,
    /// Stop after this long (wall time, e.g. 30s); default: until SIGINT or
    /// SIGTERM.
    #[arg(long, value_parser = parse_duration)]
    pub duration: Option<Duration>,
    /// How chunks are compressed.
    #[arg(long, value_enum, default_value_t = file::Compression::Zstd)]
    pub compression: file::Compression,
    /// The scenario being run, noted in the file for `agv replay`.
    #[arg(long, value_name = "FILE")]
    pub scenario: Option<PathBuf>,
    /// Start the next file of the series once this one has this many
    /// bytes (e.g. 500MB; at least 100kB). Every file is complete; one may
    /// exceed the size by the chunk being written (about 200 kB).
    #[arg(long, value_name = "SIZE", value_parser = size_at_least(MIN_FILE_BYTES))]
    pub max_size: Option<u64>,
    /// Start the next file of the series once this one spans this long of
    /// the run's clock (e.g. 10m; at least 1 s).
    #[arg(long, value_parser = duration_in(1.0, MAX_DURATION_S))]
    pub max_duration: Option<Duration>,
    /// Delete the series' oldest files while all of them take more than
    /// this (e.g. 20GB). Needs --max-size or --max-duration.
    #[arg(long, value_name = "SIZE", value_parser = size_at_least(1), requires = "split")]
    pub keep_size: Option<u64>,
    /// Delete the series' files last written longer ago than this (e.g.
    /// 7d). Needs --max-size or --max-duration.
    #[arg(long, value_parser = parse_duration, requires = "split")]
    pub keep_age: Option<Duration>,
    /// Copy every complete chunk of a recording cut short (the recorder
    /// killed, the disk full) into a complete file, then exit. Exit 1 if
    /// FILE is no MCAP file or the copy exists.
    #[arg(
        long,
        value_name = "FILE.mcap",
        conflicts_with_all = ["topics", "duration", "scenario", "max_size", "max_duration", "keep_size", "keep_age"]
    )]
    pub recover: Option<PathBuf>,
}

/// The smallest `--max-size`: a few chunks.
pub const MIN_FILE_BYTES: u64 = 100_000;

/// What `agv record` takes without `--topics`.
pub const DEFAULT_TOPICS: &[&str] = &[
    "scan/front",
    "pose/nav",
    "pose/fused",
    "pose/true",
    "tracks",
    "drive/command",
    "goal",
    "wheels/state",
];

/// Topics faster than anyone looks at them, recorded every 10 ms of the
/// run's clock (their newest sample), not sample by sample.
const DECIMATED: &[&str] = &["pose/true", "motor/command", "motor/feedback", "clock"];
const DECIMATE_NS: u64 = 10_000_000;

trait Tap {
    fn topic(&self) -> &'static str;
    fn take(&mut self, log_ns: u64, out: &Sender<Taken>) -> Result<(), TransportError>;
    fn counts(&self) -> TopicCounts;
}

struct TopicTap<T: Sample> {
    subscriber: Subscriber<T>,
    decimate: bool,
    last_ns: Option<u64>,
    next_due_ns: Option<u64>,
    counts: TopicCounts,
}

fn send<T: Sample + Serialize>(
    topic: &'static str,
    sample: &T,
    log_ns: u64,
    out: &Sender<Taken>,
    counts: &mut TopicCounts,
) {
    let taken = Taken {
        topic,
        log_ns,
        sample: Box::new(*sample),
    };
    match out.try_send(taken) {
        Ok(()) => counts.recorded += 1,
        Err(TrySendError::Full(_) | TrySendError::Disconnected(_)) => counts.dropped += 1,
    }
}

impl<T: Sample + Serialize> Tap for TopicTap<T> {
    fn topic(&self) -> &'static str {
        self.subscriber.topic().name
    }

    fn take(&mut self, log_ns: u64, out: &Sender<Taken>) -> Result<(), TransportError> {
        let topic = self.subscriber.topic().name;
        if self.decimate {
            let due = self.next_due_ns.unwrap_or(log_ns);
            if log_ns < due {
                return Ok(());
            }
            // On a fixed grid, so the rate is 100 Hz whatever the polling
            // granularity; a recorder that fell far behind restarts it.
            self.next_due_ns = Some(if due + DECIMATE_NS > log_ns {
                due + DECIMATE_NS
            } else {
                log_ns + DECIMATE_NS
            });
            let newest = self.subscriber.poll_latest()?;
            if let Some(sample) = newest.filter(|s| Some(s.header().stamp_ns) != self.last_ns) {
                self.last_ns = Some(sample.header().stamp_ns);
                send(topic, &sample, log_ns, out, &mut self.counts);
            }
            return Ok(());
        }
        let counts = &mut self.counts;
        self.subscriber
            .drain(|s| send(topic, s, log_ns, out, counts))?;
        Ok(())
    }

    fn counts(&self) -> TopicCounts {
        TopicCounts {
            lost: if self.decimate {
                0
            } else {
                self.subscriber.stats().lost
            },
            ..self.counts
        }
    }
}

struct OpenTap<'a> {
    node: &'a Node<ipc::Service>,
}

impl<'a> TopicVisitor for OpenTap<'a> {
    type Output = Result<Box<dyn Tap + 'a>, TransportError>;
    fn visit<T: Sample + Serialize>(self, topic: &'static Topic<T>) -> Self::Output {
        Ok(Box::new(TopicTap {
            subscriber: Subscriber::recording(self.node, topic)?,
            decimate: DECIMATED.contains(&topic.name),
            last_ns: None,
            next_due_ns: None,
            counts: TopicCounts::default(),
        }))
    }
}

/// Open subscriptions, one per topic.
type Taps<'a> = Vec<Box<dyn Tap + 'a>>;

/// The topics `names` names (the defaults when empty), opened for taking.
fn open_taps<'a>(
    node: &'a Node<ipc::Service>,
    names: &[String],
) -> Result<(Vec<String>, Taps<'a>), crate::exit::Failure> {
    let mut names: Vec<String> = if names.is_empty() {
        DEFAULT_TOPICS.iter().map(|s| (*s).to_owned()).collect()
    } else {
        names.to_vec()
    };
    // A topic named twice is recorded once.
    let mut seen = std::collections::HashSet::new();
    names.retain(|n| seen.insert(n.clone()));
    let mut taps = Vec::new();
    for name in &names {
        let tap = topics::visit(name, OpenTap { node })
            .ok_or_else(|| {
                anyhow::anyhow!(
                    "no topic {name:?}; the topics are: {}",
                    topics::ALL.join(", ")
                )
            })
            .map_err(exit::config)?
            .map_err(exit::runtime)?;
        taps.push(tap);
    }
    Ok((names, taps))
}

/// Drains `taps` into `out` every millisecond, beating as `name` (degraded
/// while `degraded` says so), until SIGINT/SIGTERM or `until`; then what is
/// still queued. Returns each topic's counters.
fn pump(
    ctx: &Context,
    name: &str,
    taps: &mut [Box<dyn Tap + '_>],
    out: &Sender<Taken>,
    until: Option<Instant>,
    degraded: &dyn Fn() -> bool,
) -> Result<Vec<(&'static str, TopicCounts)>, crate::exit::Failure> {
    let mut heartbeat = HeartbeatSender::new(&ctx.node, name).map_err(exit::runtime)?;
    let mut errors = 0u64;
    let mut cycles = 0u64;
    while ctx.keep_running(Duration::from_millis(1)) && until.is_none_or(|t| Instant::now() < t) {
        let now = ctx.clock.now();
        for tap in taps.iter_mut() {
            if tap.take(now.ns(), out).is_err() {
                errors += 1;
            }
        }
        cycles += 1;
        let state = if degraded() {
            ServiceState::Degraded
        } else {
            ServiceState::Running
        };
        let _ = heartbeat.beat(now, state, cycles, errors);
    }
    // What is still queued arrived before the stop: take it too.
    let now = ctx.clock.now().ns();
    for tap in taps.iter_mut() {
        let _ = tap.take(now, out);
    }
    Ok(taps.iter().map(|t| (t.topic(), t.counts())).collect())
}

/// `common` with the clock the domain runs on: simulated time if someone
/// publishes its clock, unless `--clock` (or `AGV_CLOCK`) chose one. A
/// recorder or viewer started by hand against a simulation then stamps on
/// the simulation's time, as the samples are.
pub(crate) fn the_runs_clock(common: &Common) -> Result<Common, crate::exit::Failure> {
    let mut common = common.clone();
    if !crate::args::clock_given() {
        let probe = Context::open(&common, "clock-probe")?;
        let simulated = agv_shared::transport::presence(&probe.node, &agv_shared::topics::CLOCK)
            .ok()
            .flatten()
            .is_some_and(|p| p.publishers > 0);
        if simulated {
            common.clock = crate::args::ClockKind::Sim;
        }
    }
    Ok(common)
}

/// Records until SIGINT/SIGTERM or `--duration`; or recovers a file.
pub fn run(common: &Common, args: &RecordArgs) -> Outcome {
    if let Some(input) = &args.recover {
        return recover::run(input, args.output.as_deref(), args.compression);
    }
    let Some(path) = args.output.clone() else {
        return Err(exit::config(anyhow::anyhow!("--output is needed")));
    };
    let common = &the_runs_clock(common)?;
    let ctx = Context::open(common, "recorder")?;
    let (names, mut taps) = open_taps(&ctx.node, &args.topics)?;
    let mut notes = vec![
        ("domain".to_owned(), ctx.domain.name().to_owned()),
        (
            "clock".to_owned(),
            format!("{:?}", common.clock).to_lowercase(),
        ),
        (
            "agv_version".to_owned(),
            env!("CARGO_PKG_VERSION").to_owned(),
        ),
    ];
    if let Some(s) = &args.scenario {
        notes.push(("scenario".to_owned(), s.display().to_string()));
    }
    let output = file::Output {
        path,
        compression: args.compression,
        limits: rotate::Limits {
            max_bytes: args.max_size,
            max_duration: args.max_duration,
            keep_bytes: args.keep_size,
            keep_age: args.keep_age,
        },
        notes,
    };
    // A file larger than a size limit is a write error (EFBIG), not the
    // signal that would kill the recorder.
    // SAFETY: setting a signal's disposition to "ignore" runs no code of
    // ours in a handler.
    unsafe {
        libc::signal(libc::SIGXFSZ, libc::SIG_IGN);
    }
    // An output that cannot be created is a bad argument: nothing recorded.
    let writer = file::Writer::create(output).map_err(exit::config)?;
    let first = writer.path().to_path_buf();
    let status = std::sync::Arc::new(file::WriterStatus::default());
    let (tx, rx) = crossbeam_channel::bounded::<Taken>(8192);
    let (counts_tx, counts_rx) = crossbeam_channel::bounded(1);
    let writer_status = status.clone();
    let writer = std::thread::Builder::new()
        .name("mcap-writer".into())
        .spawn(move || writer.run(&rx, &counts_rx, &writer_status))
        .context("starting the writer thread")
        .map_err(exit::runtime)?;
    tracing::info!(file = %first.display(), topics = ?names, "recording");
    let until = args.duration.map(|d| Instant::now() + d);
    let counts = pump(&ctx, "recorder", &mut taps, &tx, until, &|| status.failed())?;
    let _ = counts_tx.send(counts.clone());
    drop(tx);
    let written = writer
        .join()
        .map_err(|_| exit::runtime(anyhow::anyhow!("the writer thread panicked")))?;
    for (topic, c) in &counts {
        if c.lost + c.dropped > 0 {
            tracing::warn!(
                topic,
                lost = c.lost,
                dropped = c.dropped,
                "recording is missing samples"
            );
        }
    }
    // Those the budget has not deleted since.
    let files: Vec<String> = written
        .files
        .iter()
        .filter(|f| f.exists())
        .map(|f| f.display().to_string())
        .collect();
    tracing::info!(
        files = ?files,
        messages = written.messages,
        recorded = ?counts.iter().map(|(t, c)| format!("{t}: {}", c.recorded)).collect::<Vec<_>>(),
        "recording written"
    );
    match written.failure {
        None => Ok(()),
        Some(why) => Err(exit::runtime(anyhow::anyhow!(
            "the recording stopped early ({} samples not written): {why}",
            written.not_written
        ))),
    }
}
