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
    /// The first differences, described.
    pub differences: Vec<String>,
}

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

fn same_tracks(a: &TrackList, b: &TrackList) -> bool {
    a.count == b.count && a.overflow_dropped == b.overflow_dropped && a.tracks() == b.tracks()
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
    for (_, recorded) in &recorded_lists {
        let stamp = recorded.header.stamp_ns;
        let (Some(scan), Some(pose)) = (scans.get(&stamp), poses.get(&recorded.pose_stamp_ns))
        else {
            return Err(exit::runtime(anyhow!(
                "the recording lacks the scan or pose of the track list at {:.3} s (samples lost while recording?)",
                stamp as f64 * 1e-9
            )));
        };
        tracker.on_pose(pose);
        out.track_lists += 1;
        let list = match tracker.on_scan(scan) {
            Ok(list) => Box::new(*list),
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
        if !same_tracks(&list, recorded) {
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
