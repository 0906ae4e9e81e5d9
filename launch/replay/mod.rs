//! `agv replay FILE.mcap`: the recorded scans and poses fed back through
//! the tracker and planner nodes (the code the processes run), decision by
//! decision on the recorded clock, and what they compute now compared with
//! what they computed then. Each track list names the pose its scan was placed with,
//! each drive command the scan, pose, track list and goal it was decided
//! on, so the replay gives every step exactly the inputs the live process
//! had; with the same code and configuration every output is bit for bit
//! the recorded one. A regression tool: change the tracker or the planner,
//! replay a run, and see where the vehicle would have done otherwise.
mod tracks;

use crate::args::PlannerArgs;
use crate::exit::{self, Failure, Outcome};
use crate::record::file::Recording;
use agv_planner::node::PlannerNode;
use agv_shared::msg::{CommandOrigin, DriveCommand, FusedPose, Goal, ScanFrame, TrackList, inputs};
use anyhow::anyhow;
use clap::Args;
use std::collections::{HashMap, HashSet};
use std::path::PathBuf;

/// `agv replay`.
#[derive(Debug, Clone, Args)]
#[command(
    after_help = "Exit codes: 0 every output as recorded, 1 bad file or arguments, \
2 outputs differ (the first differences are listed).\n\nExample:\n  \
agv launch --scenario tests/scenarios/launch-short.toml --record run.mcap\n  agv replay run.mcap"
)]
pub struct ReplayArgs {
    /// The recording (`agv record` or `agv launch --record`).
    pub file: PathBuf,
    /// The planner's configuration, as for `agv run planner`; the scenario
    /// defaults to the one the recording names.
    #[command(flatten)]
    pub planner: PlannerArgs,
    /// How many differences to list.
    #[arg(long, default_value_t = 5)]
    pub show: usize,
}

/// What a replay found.
#[derive(Debug, Default, Clone, PartialEq, Eq)]
pub struct Comparison {
    /// Track lists recomputed.
    pub track_lists: usize,
    /// ... of which differ from the recording.
    pub track_lists_differing: usize,
    /// Planner decisions recomputed.
    pub commands: usize,
    /// ... of which differ from the recording.
    pub commands_differing: usize,
    /// Decisions not replayed: an input they were made on precedes the
    /// recording (it started mid-run).
    pub skipped: usize,
    /// Whether the recording started mid-run (its first track list or
    /// drive command is not its service's first): the replayed tracker and
    /// planner then start without the history before it, so outputs in
    /// the first [`WARM_UP_NS`] are replayed but not compared, and track
    /// ids (counted from that history) are not compared.
    pub mid_run: bool,
    /// Tracks of a mid-run recording compared within tolerances, not to
    /// the bit: they began before the recording.
    pub approximate: usize,
    /// ... of which beyond the tolerances (a state change a scan earlier or
    /// later: reported, not counted as a difference).
    pub approximate_off: usize,
    /// The first differences, described.
    pub differences: Vec<String>,
}

/// How long a replay of a recording started mid-run feeds the tracker and
/// planner before comparing: long enough for a tracker's M-of-N
/// confirmation and a planner's smoothing.
pub const WARM_UP_NS: u64 = 3_000_000_000;

fn by_stamp<T: Copy>(samples: Vec<(u64, T)>, stamp: impl Fn(&T) -> u64) -> HashMap<u64, T> {
    samples.into_iter().map(|(_, s)| (stamp(&s), s)).collect()
}

/// The sample stamped `stamp` if the decision `used` one, an error naming
/// it when the recording lacks it.
fn recorded_input<T>(
    used: bool,
    samples: &HashMap<u64, T>,
    stamp: u64,
    missing: impl FnOnce() -> Failure,
) -> Result<Option<&T>, Failure> {
    if !used {
        return Ok(None);
    }
    samples.get(&stamp).map(Some).ok_or_else(missing)
}

/// The first stamp of each topic's samples: an input stamped earlier was
/// sent before the recording started.
fn first_stamp<T>(samples: &HashMap<u64, T>) -> u64 {
    samples.keys().copied().min().unwrap_or(u64::MAX)
}

fn same_command(a: &DriveCommand, b: &DriveCommand) -> bool {
    // Bits, not values: a replay is exact or it is not.
    a.speed_mps.to_bits() == b.speed_mps.to_bits()
        && a.heading_rad.to_bits() == b.heading_rad.to_bits()
        && a.mode == b.mode
        && a.mission == b.mission
        && a.valid_until_ns == b.valid_until_ns
        // ... and decided on the same inputs.
        && a.inputs == b.inputs
        && a.source_stamp_ns == b.source_stamp_ns
        && a.pose_stamp_ns == b.pose_stamp_ns
        && a.tracks_stamp_ns == b.tracks_stamp_ns
        && a.goal_stamp_ns == b.goal_stamp_ns
}

fn describe(c: &DriveCommand) -> String {
    format!(
        "{} {} {:.3} m/s heading {:.1} deg",
        c.mode().as_str(),
        c.mission().as_str(),
        c.speed_mps,
        c.heading_rad.to_degrees()
    )
}

/// What a recording holds for the replay, by stamp, and where each topic
/// begins in it.
struct Recorded {
    scans: HashMap<u64, ScanFrame>,
    poses: HashMap<u64, FusedPose>,
    goals: HashMap<u64, Goal>,
    lists: Vec<(u64, TrackList)>,
    commands: Vec<(u64, DriveCommand)>,
    /// The first stamp of each: an input stamped earlier was sent before
    /// the recording started.
    scans_from: u64,
    poses_from: u64,
    goals_from: u64,
    lists_from: u64,
    /// Outputs stamped before this are replayed, not compared (warm-up).
    compare_from: u64,
}

impl Recorded {
    fn read(recording: &Recording) -> Result<Self, Failure> {
        // What the file holds or lacks is the input's fault: exit 1.
        let runtime = |e: anyhow::Error| exit::config(e);
        let scans = by_stamp(
            recording
                .samples::<ScanFrame>("scan/front")
                .map_err(runtime)?,
            |s| s.header.stamp_ns,
        );
        let poses = by_stamp(
            recording
                .samples::<FusedPose>("pose/fused")
                .map_err(runtime)?,
            |p| p.header.stamp_ns,
        );
        let goals = by_stamp(recording.samples::<Goal>("goal").map_err(runtime)?, |g| {
            g.header.stamp_ns
        });
        let lists = recording.samples::<TrackList>("tracks").map_err(runtime)?;
        let commands = recording
            .samples::<DriveCommand>("drive/command")
            .map_err(runtime)?;
        if lists.is_empty() || commands.is_empty() {
            return Err(exit::config(anyhow!(
                "the recording has no tracks or no drive/command samples: record them (the default topics do)"
            )));
        }
        let lists_from = lists
            .iter()
            .map(|(_, l)| l.header.stamp_ns)
            .min()
            .unwrap_or(u64::MAX);
        Ok(Self {
            scans_from: first_stamp(&scans),
            poses_from: first_stamp(&poses),
            goals_from: first_stamp(&goals),
            lists_from,
            // From the start unless the recording starts mid-run.
            compare_from: 0,
            scans,
            poses,
            goals,
            lists,
            commands,
        })
    }

    /// Whether the recording started mid-run: its first track list or
    /// drive command is not its service's first (sequence numbers start at
    /// 0).
    fn mid_run(&self) -> bool {
        // The planner's own commands: an operator's (`agv drive`) come from
        // another publisher with sequence numbers of its own.
        self.lists.first().is_some_and(|(_, l)| l.header.seq != 0)
            || self
                .commands
                .iter()
                .find(|(_, c)| c.origin() == CommandOrigin::Planner)
                .is_some_and(|(_, c)| c.header.seq != 0)
    }
}

/// Records a difference, the first `show` of them described.
fn note(out: &mut Comparison, show: usize, text: String) {
    if out.differences.len() < show {
        out.differences.push(text);
    }
}

/// What the tracker pass produced for the planner pass.
struct ReplayedLists {
    /// The replayed track lists by stamp.
    lists: HashMap<u64, Box<TrackList>>,
    /// Stamps of the lists skipped: their scan or pose precedes the
    /// recording.
    skipped: HashSet<u64>,
    /// Stamps of the lists the tracker no longer produces (a difference
    /// already counted).
    failed: HashSet<u64>,
}

/// The tracker node, list by list: each recorded list names its scan and
/// pose; its lists feed the planner, so a tracker change reaches the drive
/// commands.
fn replay_tracker(
    rec: &Recorded,
    args: &PlannerArgs,
    show: usize,
    out: &mut Comparison,
) -> Result<ReplayedLists, Failure> {
    let tracker_args = crate::args::TrackerArgs {
        params: args.params.clone(),
        pose_tolerance_ms: None,
    };
    let mut tracker = crate::services::tracker::tracker_node(&tracker_args)?;
    let mut replayed = HashMap::new();
    let mut skipped = HashSet::new();
    let mut failed = HashSet::new();
    for (_, recorded) in &rec.lists {
        let stamp = recorded.header.stamp_ns;
        if stamp < rec.scans_from || recorded.pose_stamp_ns < rec.poses_from {
            out.skipped += 1;
            skipped.insert(stamp);
            continue;
        }
        let (Some(scan), Some(pose)) = (
            rec.scans.get(&stamp),
            rec.poses.get(&recorded.pose_stamp_ns),
        ) else {
            return Err(exit::config(anyhow!(
                "the recording lacks the scan or pose of the track list at {:.3} s (samples lost while recording?)",
                stamp as f64 * 1e-9
            )));
        };
        tracker.on_pose(pose);
        let compared = stamp >= rec.compare_from;
        out.track_lists += usize::from(compared);
        let list = match tracker.on_scan(scan) {
            Ok(list) => Box::new(*list),
            Err(_) if !compared => {
                failed.insert(stamp);
                continue;
            }
            Err(why) => {
                failed.insert(stamp);
                out.track_lists_differing += 1;
                let text = format!(
                    "tracks at {:.3} s: recorded, none now ({why:?})",
                    stamp as f64 * 1e-9
                );
                note(out, show, text);
                continue;
            }
        };
        let mid_run = out.mid_run.then(|| (stamp - rec.lists_from) as f64 * 1e-9);
        let (same, approximate, off) = tracks::same_tracks(&list, recorded, mid_run);
        if compared {
            out.approximate += approximate;
            out.approximate_off += off;
            if !same {
                out.track_lists_differing += 1;
                let text = format!(
                    "tracks at {:.3} s: {} recorded, {} now",
                    stamp as f64 * 1e-9,
                    recorded.count,
                    list.count
                );
                note(out, show, text);
            }
        }
        replayed.insert(stamp, list);
    }
    Ok(ReplayedLists {
        lists: replayed,
        skipped,
        failed,
    })
}

/// The planner node, decision by decision: each recorded command names the
/// scan, pose, track list and goal it was decided on; those are handed to
/// the node before its cycle at the command's time.
fn replay_planner(
    rec: &Recorded,
    args: &PlannerArgs,
    tracked: &ReplayedLists,
    show: usize,
    out: &mut Comparison,
) -> Result<(), Failure> {
    let (config, fallback_goal) = crate::services::planner::configure(args)?;
    let mut planner = PlannerNode::new(config, fallback_goal);
    for (_, recorded) in rec
        .commands
        .iter()
        .filter(|(_, c)| c.origin() == CommandOrigin::Planner)
    {
        let now = recorded.header.stamp_ns;
        let wanted = |bit: u8| recorded.inputs & bit != 0;
        let before_the_recording = (wanted(inputs::GOAL)
            && recorded.goal_stamp_ns < rec.goals_from)
            || (wanted(inputs::SCAN) && recorded.source_stamp_ns < rec.scans_from)
            || (wanted(inputs::POSE) && recorded.pose_stamp_ns < rec.poses_from)
            || (wanted(inputs::TRACKS)
                && (recorded.tracks_stamp_ns < rec.lists_from
                    || tracked.skipped.contains(&recorded.tracks_stamp_ns)));
        if before_the_recording {
            out.skipped += 1;
            continue;
        }
        let missing = |what: &str| {
            exit::config(anyhow!(
                "the recording lacks the {what} of the drive command at {:.3} s (samples lost while recording?)",
                now as f64 * 1e-9
            ))
        };
        let goal = recorded_input(
            wanted(inputs::GOAL),
            &rec.goals,
            recorded.goal_stamp_ns,
            || missing("goal"),
        )?;
        if let Some(goal) = goal {
            planner.on_goal(goal);
        }
        let scan = recorded_input(
            wanted(inputs::SCAN),
            &rec.scans,
            recorded.source_stamp_ns,
            || missing("scan"),
        )?;
        if let Some(scan) = scan {
            planner.on_scan(scan);
        }
        let pose = recorded_input(
            wanted(inputs::POSE),
            &rec.poses,
            recorded.pose_stamp_ns,
            || missing("pose"),
        )?;
        if let Some(pose) = pose {
            planner.on_pose(pose);
        }
        if wanted(inputs::TRACKS) && tracked.failed.contains(&recorded.tracks_stamp_ns) {
            // Decided on a list the tracker no longer makes: a difference
            // (once comparing), not a gap in the file.
            if now >= rec.compare_from {
                out.commands += 1;
                out.commands_differing += 1;
                let text = format!(
                    "drive command at {:.3} s: decided on a track list the tracker no longer makes",
                    now as f64 * 1e-9
                );
                note(out, show, text);
            }
            continue;
        }
        let list = recorded_input(
            wanted(inputs::TRACKS),
            &tracked.lists,
            recorded.tracks_stamp_ns,
            || missing("track list"),
        )?;
        if let Some(list) = list {
            planner.on_tracks(list);
        }
        let replayed = planner.tick(now).command;
        if now < rec.compare_from {
            continue;
        }
        out.commands += 1;
        if !same_command(&replayed, recorded) {
            out.commands_differing += 1;
            let text = format!(
                "drive command at {:.3} s: recorded {}, now {}",
                now as f64 * 1e-9,
                describe(recorded),
                describe(&replayed)
            );
            note(out, show, text);
        }
    }
    Ok(())
}

/// Replays `recording` with `planner` configured by `args`.
pub fn compare(
    recording: &Recording,
    args: &PlannerArgs,
    show: usize,
) -> Result<Comparison, Failure> {
    let mut rec = Recorded::read(recording)?;
    let mut out = Comparison {
        mid_run: rec.mid_run(),
        ..Comparison::default()
    };
    if out.mid_run {
        rec.compare_from = rec.lists_from.saturating_add(WARM_UP_NS);
    }
    let lists = replay_tracker(&rec, args, show, &mut out)?;
    replay_planner(&rec, args, &lists, show, &mut out)?;
    if out.track_lists == 0 || out.commands == 0 {
        // A pass with nothing compared would be no pass.
        return Err(exit::config(anyhow!(
            "nothing to compare: {} track lists and {} drive commands ({} decisions made on \
             samples before the recording, e.g. a goal sent before it started; {} s warm-up \
             if it starts mid-run)",
            out.track_lists,
            out.commands,
            out.skipped,
            WARM_UP_NS / 1_000_000_000
        )));
    }
    Ok(out)
}

/// `agv replay`.
pub fn run(args: &ReplayArgs) -> Outcome {
    let recording = Recording::open(&args.file).map_err(exit::config)?;
    let mut planner = args.planner.clone();
    if planner.scenario.is_none() {
        planner.scenario = recording
            .metadata(crate::record::file::RECORDING_METADATA)
            .ok()
            .and_then(|m| m.get("scenario").map(PathBuf::from));
    }
    let c = compare(&recording, &planner, args.show)
        .map_err(|f| f.context(format!("replaying {}", args.file.display())))?;
    if !recording.complete() {
        println!(
            "recording cut short: read up to its last complete chunk (agv record --recover makes a complete copy)"
        );
    }
    if c.mid_run {
        println!(
            "recording starts mid-run: {} decisions made on inputs before it skipped; \
             the first {} s fed but not compared; track ids not compared, and {} tracks \
             older than the recording compared within {} m and {} m/s ({} beyond)",
            c.skipped,
            WARM_UP_NS / 1_000_000_000,
            c.approximate,
            tracks::HISTORY_TOLERANCE_M,
            tracks::HISTORY_TOLERANCE_MPS,
            c.approximate_off
        );
    } else if c.skipped > 0 {
        println!(
            "{} decisions made on inputs before the recording skipped",
            c.skipped
        );
    }
    println!(
        "tracker: {} of {} track lists as recorded",
        c.track_lists - c.track_lists_differing,
        c.track_lists
    );
    println!(
        "planner: {} of {} drive commands as recorded",
        c.commands - c.commands_differing,
        c.commands
    );
    for d in &c.differences {
        println!("  differs: {d}");
    }
    // Old tracks within tolerance but for a state change a scan apart are
    // expected; more than one in a hundred is a difference.
    if c.approximate_off * 100 > c.approximate {
        return Err(Failure::Runtime(anyhow!(
            "{} of {} tracks older than the recording beyond the tolerances",
            c.approximate_off,
            c.approximate
        )));
    }
    if c.track_lists_differing + c.commands_differing > 0 {
        return Err(Failure::Runtime(anyhow!(
            "{} track lists and {} drive commands differ from the recording",
            c.track_lists_differing,
            c.commands_differing
        )));
    }
    Ok(())
}
