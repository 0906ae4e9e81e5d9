//! `agv replay FILE.mcap`: the recorded scans and poses fed back through
//! the tracker and planner nodes (the code the processes run), decision by
//! decision on the recorded clock, and what they compute now compared with
//! what they computed then. Each track list names the pose its scan was placed with,
//! each drive command the scan, pose, track list and goal it was decided
//! on, so the replay gives every step exactly the inputs the live process
//! had; with the same code and configuration every output is bit for bit
//! the recorded one. A regression tool: change the tracker or the planner,
//! replay a run, and see where the vehicle would have done otherwise.
use crate::args::PlannerArgs;
use crate::exit::{self, Failure, Outcome};
use crate::record::file::Recording;
use agv_planner::node::PlannerNode;
use agv_shared::msg::{CommandOrigin, DriveCommand, FusedPose, Goal, ScanFrame, TrackList, inputs};
use anyhow::anyhow;
use clap::Args;
use std::collections::HashMap;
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
    /// ids and ages (counted from that history) are not compared.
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

/// How far a track that began before a mid-run recording may be from its
/// recorded self: its filter state is the sum of scans the file does not
/// have, so it converges on the recorded one but never to the bit.
const HISTORY_TOLERANCE_M: f32 = 0.02;
/// ... and its velocity, m/s.
const HISTORY_TOLERANCE_MPS: f32 = 0.05;

/// Whether `recorded` began before the recording (whose first list is
/// `elapsed_s` before it).
fn older_than_the_recording(recorded: &agv_shared::msg::Track, elapsed_s: f64) -> bool {
    f64::from(recorded.age_s) > elapsed_s + 0.5
}

/// A replayed track against its recorded self, both without id and age
/// (counted from the tracker's start); within the tolerances if it began
/// before the recording.
fn same_track(
    replayed: &agv_shared::msg::Track,
    recorded: &agv_shared::msg::Track,
    history: bool,
) -> bool {
    let strip = |t: &agv_shared::msg::Track| agv_shared::msg::Track {
        id: 0,
        age_s: 0.0,
        ..*t
    };
    if !history {
        return strip(replayed) == strip(recorded);
    }
    let near = |a: [f32; 2], b: [f32; 2], tol: f32| (a[0] - b[0]).hypot(a[1] - b[1]) <= tol;
    replayed.state == recorded.state
        && replayed.class == recorded.class
        && near(
            replayed.position_m,
            recorded.position_m,
            HISTORY_TOLERANCE_M,
        )
        && near(
            replayed.velocity_mps,
            recorded.velocity_mps,
            HISTORY_TOLERANCE_MPS,
        )
        && near(replayed.extent_m, recorded.extent_m, HISTORY_TOLERANCE_M)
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

/// A replayed track list against the recorded one: bit for bit, or for a
/// mid-run recording (`mid_run`: the list `elapsed_s` after its first)
/// without ids and ages, tracks older than the recording within tolerances.
/// Returns whether they are the same, how many tracks were compared within
/// tolerances, and how many of those were not within them.
fn same_tracks(
    replayed: &TrackList,
    recorded: &TrackList,
    mid_run: Option<f64>,
) -> (bool, usize, usize) {
    let Some(elapsed_s) = mid_run else {
        let same = replayed.count == recorded.count
            && replayed.overflow_dropped == recorded.overflow_dropped
            && replayed.tracks() == recorded.tracks();
        return (same, 0, 0);
    };
    let (mut approximate, mut off) = (0, 0);
    let mut same =
        replayed.count == recorded.count && replayed.overflow_dropped == recorded.overflow_dropped;
    for (a, b) in replayed.tracks().iter().zip(recorded.tracks()) {
        let history = older_than_the_recording(b, elapsed_s);
        approximate += usize::from(history);
        let close = same_track(a, b, history);
        if history {
            off += usize::from(!close);
        } else {
            same &= close;
        }
    }
    (same, approximate, off)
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

/// Replays `recording` with `planner` configured by `args`.
pub fn compare(
    recording: &Recording,
    args: &PlannerArgs,
    show: usize,
) -> Result<Comparison, Failure> {
    let runtime = |e: anyhow::Error| exit::runtime(e);
    let scans: HashMap<u64, ScanFrame> = by_stamp(
        recording
            .samples::<ScanFrame>("scan/front")
            .map_err(runtime)?,
        |s| s.header.stamp_ns,
    );
    let poses: HashMap<u64, FusedPose> = by_stamp(
        recording
            .samples::<FusedPose>("pose/fused")
            .map_err(runtime)?,
        |p| p.header.stamp_ns,
    );
    let goals: HashMap<u64, Goal> =
        by_stamp(recording.samples::<Goal>("goal").map_err(runtime)?, |g| {
            g.header.stamp_ns
        });
    let recorded_lists = recording.samples::<TrackList>("tracks").map_err(runtime)?;
    let commands = recording
        .samples::<DriveCommand>("drive/command")
        .map_err(runtime)?;
    if recorded_lists.is_empty() || commands.is_empty() {
        return Err(exit::config(anyhow!(
            "the recording has no tracks or no drive/command samples: record them (the default topics do)"
        )));
    }
    let (config, fallback_goal) = crate::services::planner::configure(args)?;
    let mut out = Comparison::default();
    let note = |out: &mut Comparison, text: String| {
        if out.differences.len() < show {
            out.differences.push(text);
        }
    };

    // The tracker node, list by list: each recorded list names its scan and
    // pose; its lists feed the planner below, so a tracker change reaches
    // the drive commands.
    let tracker_args = crate::args::TrackerArgs {
        params: args.params.clone(),
        pose_tolerance_ms: None,
    };
    let mut tracker = crate::services::tracker::tracker_node(&tracker_args)?;
    let mut replayed_lists: HashMap<u64, Box<TrackList>> = HashMap::new();
    out.mid_run = recorded_lists
        .first()
        .is_some_and(|(_, l)| l.header.seq != 0)
        || commands.first().is_some_and(|(_, c)| c.header.seq != 0);
    let (scans_from, poses_from) = (first_stamp(&scans), first_stamp(&poses));
    let (goals_from, lists_from) = (
        first_stamp(&goals),
        recorded_lists
            .iter()
            .map(|(_, l)| l.header.stamp_ns)
            .min()
            .unwrap_or(u64::MAX),
    );
    let mut skipped_lists = std::collections::HashSet::new();
    let compare_from = lists_from.saturating_add(if out.mid_run { WARM_UP_NS } else { 0 });
    for (_, recorded) in &recorded_lists {
        let stamp = recorded.header.stamp_ns;
        if stamp < scans_from || recorded.pose_stamp_ns < poses_from {
            out.skipped += 1;
            skipped_lists.insert(stamp);
            continue;
        }
        let (Some(scan), Some(pose)) = (scans.get(&stamp), poses.get(&recorded.pose_stamp_ns))
        else {
            return Err(exit::runtime(anyhow!(
                "the recording lacks the scan or pose of the track list at {:.3} s (samples lost while recording?)",
                stamp as f64 * 1e-9
            )));
        };
        tracker.on_pose(pose);
        let compared = stamp >= compare_from;
        out.track_lists += usize::from(compared);
        let list = match tracker.on_scan(scan) {
            Ok(list) => Box::new(*list),
            Err(_) if !compared => continue,
            Err(why) => {
                out.track_lists_differing += 1;
                note(
                    &mut out,
                    format!(
                        "tracks at {:.3} s: recorded, none now ({why:?})",
                        stamp as f64 * 1e-9
                    ),
                );
                continue;
            }
        };
        let mid_run = out.mid_run.then(|| (stamp - lists_from) as f64 * 1e-9);
        let (same, approximate, off) = same_tracks(&list, recorded, mid_run);
        if compared {
            out.approximate += approximate;
            out.approximate_off += off;
        }
        if compared && !same {
            out.track_lists_differing += 1;
            note(
                &mut out,
                format!(
                    "tracks at {:.3} s: {} recorded, {} now",
                    stamp as f64 * 1e-9,
                    recorded.count,
                    list.count
                ),
            );
        }
        replayed_lists.insert(stamp, list);
    }

    // The planner node, decision by decision: each recorded command names
    // the scan, pose, track list and goal it was decided on; those are
    // handed to the node before its cycle at the command's time.
    let mut planner = PlannerNode::new(config, fallback_goal);
    for (_, recorded) in commands
        .iter()
        .filter(|(_, c)| c.origin() == CommandOrigin::Planner)
    {
        let now = recorded.header.stamp_ns;
        let wanted = |bit: u8| recorded.inputs & bit != 0;
        let before_the_recording = (wanted(inputs::GOAL) && recorded.goal_stamp_ns < goals_from)
            || (wanted(inputs::SCAN) && recorded.source_stamp_ns < scans_from)
            || (wanted(inputs::POSE) && recorded.pose_stamp_ns < poses_from)
            || (wanted(inputs::TRACKS)
                && (recorded.tracks_stamp_ns < lists_from
                    || skipped_lists.contains(&recorded.tracks_stamp_ns)));
        if before_the_recording {
            out.skipped += 1;
            continue;
        }
        let missing = |what: &str| {
            exit::runtime(anyhow!(
                "the recording lacks the {what} of the drive command at {:.3} s (samples lost while recording?)",
                now as f64 * 1e-9
            ))
        };
        if let Some(goal) =
            recorded_input(wanted(inputs::GOAL), &goals, recorded.goal_stamp_ns, || {
                missing("goal")
            })?
        {
            planner.on_goal(goal);
        }
        if let Some(scan) = recorded_input(
            wanted(inputs::SCAN),
            &scans,
            recorded.source_stamp_ns,
            || missing("scan"),
        )? {
            planner.on_scan(scan);
        }
        if let Some(pose) =
            recorded_input(wanted(inputs::POSE), &poses, recorded.pose_stamp_ns, || {
                missing("pose")
            })?
        {
            planner.on_pose(pose);
        }
        if let Some(list) = recorded_input(
            wanted(inputs::TRACKS),
            &replayed_lists,
            recorded.tracks_stamp_ns,
            || missing("track list"),
        )? {
            planner.on_tracks(list);
        }
        let replayed = planner.tick(now).command;
        if now < compare_from {
            continue;
        }

        out.commands += 1;
        if !same_command(&replayed, recorded) {
            out.commands_differing += 1;
            note(
                &mut out,
                format!(
                    "drive command at {:.3} s: recorded {}, now {}",
                    now as f64 * 1e-9,
                    describe(recorded),
                    describe(&replayed)
                ),
            );
        }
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
    let c = compare(&recording, &planner, args.show)?;
    if !recording.complete() {
        println!(
            "recording cut short: read up to its last complete chunk (agv record --recover makes a complete copy)"
        );
    }
    if c.mid_run {
        println!(
            "recording starts mid-run: {} decisions made on inputs before it skipped; \
             the first {} s fed but not compared; track ids and ages not compared, and {} \
             tracks older than the recording compared within {} m and {} m/s ({} beyond)",
            c.skipped,
            WARM_UP_NS / 1_000_000_000,
            c.approximate,
            HISTORY_TOLERANCE_M,
            HISTORY_TOLERANCE_MPS,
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
    if c.track_lists_differing + c.commands_differing > 0 {
        return Err(Failure::Runtime(anyhow!(
            "{} track lists and {} drive commands differ from the recording",
            c.track_lists_differing,
            c.commands_differing
        )));
    }
    Ok(())
}
