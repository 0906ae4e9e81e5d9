//! A replayed track list against the recorded one.
use agv_shared::msg::{Track, TrackList};

/// How far a track that began before a mid-run recording may be from its
/// recorded self: its filter state is the sum of scans the file does not
/// have, so it converges on the recorded one but never to the bit.
pub const HISTORY_TOLERANCE_M: f32 = 0.02;
/// ... and its velocity, m/s.
pub const HISTORY_TOLERANCE_MPS: f32 = 0.05;

/// Whether `recorded` began before the recording (whose first list is
/// `elapsed_s` before it).
fn older_than_the_recording(recorded: &Track, elapsed_s: f64) -> bool {
    f64::from(recorded.age_s) > elapsed_s + 0.5
}

/// A replayed track against its recorded self without its id (counted
/// from the tracker's start): bit for bit, or within the tolerances (state,
/// class, position, velocity, extent) if it began before the recording.
fn same_track(replayed: &Track, recorded: &Track, history: bool) -> bool {
    // Ids count from the tracker's start; a track born inside the file
    // has the same birth, and so the same age, in both.
    let strip = |t: &Track| Track { id: 0, ..*t };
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

/// A replayed track list against the recorded one: bit for bit, or for a
/// mid-run recording (`mid_run`: the list `elapsed_s` after its first)
/// without ids, tracks older than the recording within tolerances.
/// Returns whether they are the same, how many tracks were compared within
/// tolerances, and how many of those were not within them.
pub fn same_tracks(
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
