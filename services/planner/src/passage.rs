//! Narrow gaps and doors. The planner's disc (`inflation_m` in every
//! direction) closes any gap narrower than twice its radius, though the
//! vehicle, driving straight, only needs its own width plus a clearance on
//! each side. A gap between those two widths is driven through as an AGV
//! drives through a door: to a point on the gap's axis before it, turned
//! along the axis, then straight and centred through, on the footprint's
//! width across the gap (docs/planning.md#narrow-gaps-and-doors).
//!
//! Pure: the scan's static points, the two free spaces and the pose in; the
//! gap, and the heading along it, out.
use crate::free_space::FreeSpace;
use agv_shared::geometry::{Frame, dist, wrap_angle as wrap};

/// How gaps are found and driven through.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PassageConfig {
    /// Half the footprint's width, m.
    pub half_width: f64,
    /// Half the footprint's length (axle to front), m.
    pub half_length: f64,
    /// Kept to each side between the footprint and a jamb, m.
    pub clearance: f64,
    /// The planner's disc: gaps it fits through are not this module's, m.
    pub inflation: f64,
    /// The entry point lies this far before the gap on its axis, m.
    pub approach_m: f64,
    /// Beyond the gap by this the passage is over, m.
    pub exit_m: f64,
    /// The centre line is steered to this far ahead, m.
    pub lookahead_m: f64,
}

impl PassageConfig {
    /// For a footprint, a side clearance and the planner's disc.
    pub fn new(half_width: f64, half_length: f64, clearance: f64, inflation: f64) -> Self {
        Self {
            half_width,
            half_length,
            clearance,
            inflation,
            approach_m: 2.0,
            exit_m: 2.0,
            lookahead_m: 1.0,
        }
    }

    /// The narrowest gap driven through, m.
    pub fn fit_width(&self) -> f64 {
        2.0 * (self.half_width + self.clearance)
    }

    /// The narrowest measured width taken for a fit (measurements scatter
    /// by a few centimetres), m.
    pub fn fit_measured(&self) -> f64 {
        self.fit_width() - MEASURED_WITHIN_M
    }
}

/// A gap between two jambs: its centre, the heading through it (away from
/// where the vehicle first saw it) and its width.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gap {
    /// Midway between the jambs, world, m.
    pub centre: [f64; 2],
    /// The heading through the gap, at right angles to the jambs, rad.
    pub axis: f64,
    /// The jambs' distance, m.
    pub width: f64,
    /// Along the axis from the centre, the last point seen on the jambs'
    /// faces: where the gap ends, as far as the scan has shown, m.
    pub far: f64,
}

/// Where the vehicle is relative to a gap.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    /// Driving to the entry point.
    Approach,
    /// On the axis: straight through.
    Through,
    /// Past the exit: the passage is over.
    Done,
}

impl Gap {
    /// A gap `width` wide round `centre`, through along `axis`, its jambs
    /// seen no deeper than the centre yet.
    pub fn new(centre: [f64; 2], axis: f64, width: f64) -> Self {
        Self {
            centre,
            axis,
            width,
            far: 0.0,
        }
    }

    /// `p` in the gap's frame: along the axis from the centre, and to the
    /// left of it, m.
    pub fn frame(&self, p: [f64; 2]) -> (f64, f64) {
        self.framer().local(p)
    }

    /// The gap's frame, for many points.
    fn framer(&self) -> Frame {
        Frame::new(self.centre, self.axis)
    }

    /// Whether `p` (in the gap's frame) lies on a jamb's face.
    fn on_a_jamb(&self, across: f64) -> bool {
        (across.abs() - self.width / 2.0).abs() <= JAMB_FACE_M
    }

    /// Remembers how deep the jambs go from `points` seen at `pos`: those
    /// on their faces up to just beyond the vehicle's front (not whatever
    /// stands in the way further on). The scanner, at the front, loses
    /// them behind the vehicle: what it saw of them is kept.
    pub fn remember_jambs(&mut self, pos: [f64; 2], points: &[[f64; 2]], cfg: &PassageConfig) {
        let frame = self.framer();
        let reach = frame.local(pos).0 + cfg.half_length + JAMB_FACE_M;
        for p in points {
            let (along, across) = frame.local(*p);
            if along > self.far && along <= reach && self.on_a_jamb(across) {
                self.far = along;
            }
        }
    }

    /// The point `along` the axis from the centre, world.
    pub fn on_axis(&self, along: f64) -> [f64; 2] {
        let (s, c) = self.axis.sin_cos();
        [self.centre[0] + along * c, self.centre[1] + along * s]
    }

    /// Whether no static point is inside the strip the footprint sweeps
    /// along the axis, with the clearance to each side, from the entry
    /// point (its rear) to the exit (its front).
    pub fn clear(&self, points: &[[f64; 2]], cfg: &PassageConfig) -> bool {
        let half = cfg.fit_measured() / 2.0;
        let from = -cfg.approach_m - cfg.half_length;
        let to = cfg.exit_m + cfg.half_length;
        let frame = self.framer();
        !points.iter().any(|p| {
            let (s, e) = frame.local(*p);
            (from..=to).contains(&s) && e.abs() < half
        })
    }

    /// The phase at `pos`, given the one before: through ends past the
    /// exit, or sooner once the rear is past the jambs as far as they were
    /// seen (`far`) with nothing static within the planner's disc: the
    /// vehicle may turn again, and steer round someone standing beyond.
    pub fn phase(
        &self,
        pos: [f64; 2],
        was: Phase,
        points: &[[f64; 2]],
        cfg: &PassageConfig,
    ) -> Phase {
        let (s, e) = self.frame(pos);
        let free_to_turn = || {
            s - cfg.half_length > self.far + JAMB_FACE_M
                && points.iter().all(|p| dist(*p, pos) > cfg.inflation)
        };
        match was {
            _ if s > cfg.exit_m => Phase::Done,
            Phase::Through if free_to_turn() => Phase::Done,
            Phase::Through | Phase::Done => Phase::Through,
            Phase::Approach
                if dist(pos, self.on_axis(-cfg.approach_m)) < ENTRY_REACHED_M
                    || (s >= -cfg.approach_m && e.abs() < ON_AXIS_M) =>
            {
                Phase::Through
            }
            Phase::Approach => Phase::Approach,
        }
    }

    /// The heading to drive at `pos` in `phase`: to the entry point, or to
    /// the centre line `lookahead_m` ahead (a pure pursuit of the axis).
    pub fn heading(&self, pos: [f64; 2], phase: Phase, cfg: &PassageConfig) -> f64 {
        match phase {
            Phase::Approach => {
                let entry = self.on_axis(-cfg.approach_m);
                (entry[1] - pos[1]).atan2(entry[0] - pos[0])
            }
            Phase::Through | Phase::Done => {
                let (_, e) = self.frame(pos);
                wrap(self.axis + (-e).atan2(cfg.lookahead_m))
            }
        }
    }
}

/// Jambs are measured within this (the scanner's noise, a beam's spacing
/// on them): the strip through is checked this much narrower, and a gap
/// this much narrower than the fit still fits, m.
const MEASURED_WITHIN_M: f64 = 0.05;
/// A point this close to a jamb's line across is on its face, m.
const JAMB_FACE_M: f64 = 0.1;
/// The entry point counts as reached this close, m.
const ENTRY_REACHED_M: f64 = 0.3;
/// Past the entry's line and this close to the axis, the vehicle is on it, m.
const ON_AXIS_M: f64 = 0.1;
/// A heading sees through a gap when the narrow model's free distance
/// exceeds the disc's by this, m.
const SEES_BEYOND_M: f64 = 1.0;
/// Jambs are looked for this far before and beyond where the disc stops,
/// and this far to either side of the heading through, m.
const JAMB_WINDOW_M: f64 = 1.0;
const JAMB_SIDE_M: f64 = 2.0;
/// A jamb is the points this close to the nearest one on its side, m ...
const JAMB_EXTENT_M: f64 = 1.0;
/// ... at most this many (1 m of wall face at 1 cm spacing).
const JAMB_POINTS: usize = 128;
/// The entry point must lie this much inside the disc's free distance, m.
const ENTRY_ROOM_M: f64 = 0.1;

/// The gap to drive through from `pos` towards `goal`, if one is better
/// than `bug_cost` (tangent bug's own estimate of the way, m): headings
/// where `narrow` (the footprint's own width, no clearance) sees at least
/// a metre further than `wide` (the planner's disc), whose jambs are at
/// least `fit_measured` and less than the disc's diameter apart, with the
/// swept strip through clear, the entry point reachable on `wide`, the
/// exit closer to the goal than the vehicle is, and not `skip`ped (given
/// up on).
#[allow(clippy::too_many_arguments)]
pub fn find(
    pos: [f64; 2],
    goal: [f64; 2],
    bug_cost: f64,
    wide: &FreeSpace,
    narrow: &FreeSpace,
    points: &[[f64; 2]],
    cfg: &PassageConfig,
    skip: impl Fn(&Gap) -> bool,
) -> Option<Gap> {
    let n = narrow.bins();
    let sees = |k: usize| {
        let h = narrow.heading(k);
        narrow.known(h) && narrow.free(h) >= wide.free(h) + SEES_BEYOND_M
    };
    // Start the circular scan of runs at a bin that does not see through.
    let start = (0..n).find(|&k| !sees(k))?;
    let mut best: Option<(f64, Gap)> = None;
    let mut k = 0;
    while k < n {
        let first = (start + k) % n;
        if !sees(first) {
            k += 1;
            continue;
        }
        let mut len = 0;
        while k + len < n && sees((start + k + len) % n) {
            len += 1;
        }
        k += len;
        let through = narrow.heading((first + len / 2) % n);
        let Some(gap) = measure(pos, through, wide, points, cfg)
            .filter(|g| (cfg.fit_measured()..2.0 * cfg.inflation).contains(&g.width))
        else {
            continue;
        };
        let entry = gap.on_axis(-cfg.approach_m);
        let exit = gap.on_axis(cfg.exit_m);
        let to_entry = (entry[1] - pos[1]).atan2(entry[0] - pos[0]);
        let (s, e) = gap.frame(pos);
        let on_axis = s >= -cfg.approach_m && e.abs() < ON_AXIS_M;
        // Reachable with room to spare: the policy stops its static margin
        // short of where the free distance ends.
        let reachable = on_axis || wide.free(to_entry) >= dist(pos, entry) + ENTRY_ROOM_M;
        let cost = dist(pos, entry) + dist(entry, exit) + dist(exit, goal);
        if !reachable
            || skip(&gap)
            || !gap.clear(points, cfg)
            || dist(exit, goal) >= dist(pos, goal)
            || cost >= bug_cost
            || best.is_some_and(|(c, _)| c <= cost)
        {
            continue;
        }
        best = Some((cost, gap));
    }
    best.map(|(_, gap)| gap)
}

/// The gap seen along `through`, whatever its width: the nearest static
/// points to either side of it around where the disc stops, then the
/// closest pair across (of at most `JAMB_POINTS` near each).
pub fn measure(
    pos: [f64; 2],
    through: f64,
    wide: &FreeSpace,
    points: &[[f64; 2]],
    cfg: &PassageConfig,
) -> Option<Gap> {
    let stop = wide.free(through) + cfg.inflation;
    let view = Frame::new(pos, through);
    let local = |p: &[f64; 2]| view.local(*p);
    let near = |p: &&[f64; 2]| {
        let (a, e) = local(p);
        (a - stop).abs() <= JAMB_WINDOW_M && e.abs() <= JAMB_SIDE_M
    };
    let side_seed = |left: bool| {
        points
            .iter()
            .filter(near)
            .filter(|p| (local(p).1 > 0.0) == left)
            .min_by(|a, b| local(a).1.abs().total_cmp(&local(b).1.abs()))
    };
    let (left, right) = (side_seed(true)?, side_seed(false)?);
    // Each jamb's points once, on the stack: the pairs are then cheap.
    let jamb = |seed: &[f64; 2], left: bool| {
        let mut near = [[0.0; 2]; JAMB_POINTS];
        let mut count = 0;
        for p in points
            .iter()
            .filter(|p| dist(**p, *seed) <= JAMB_EXTENT_M && (local(p).1 > 0.0) == left)
        {
            if count == JAMB_POINTS {
                break;
            }
            near[count] = *p;
            count += 1;
        }
        (near, count)
    };
    let ((lefts, n_left), (rights, n_right)) = (jamb(left, true), jamb(right, false));
    let mut closest: Option<(f64, [f64; 2], [f64; 2])> = None;
    for l in &lefts[..n_left] {
        for r in &rights[..n_right] {
            let d = dist(*l, *r);
            if closest.is_none_or(|(best, _, _)| d < best) {
                closest = Some((d, *l, *r));
            }
        }
    }
    let (width, l, r) = closest?;
    let centre = [(l[0] + r[0]) / 2.0, (l[1] + r[1]) / 2.0];
    // At right angles to the jambs, pointing away from the vehicle.
    let across = (l[1] - r[1]).atan2(l[0] - r[0]);
    let mut axis = wrap(across - core::f64::consts::FRAC_PI_2);
    let ahead = (centre[0] - pos[0]) * axis.cos() + (centre[1] - pos[1]) * axis.sin();
    if ahead < 0.0 {
        axis = wrap(axis + core::f64::consts::PI);
    }
    let mut gap = Gap::new(centre, axis, width);
    for p in lefts[..n_left].iter().chain(&rights[..n_right]) {
        let (along, across) = gap.frame(*p);
        if along > gap.far && gap.on_a_jamb(across) {
            gap.far = along;
        }
    }
    Some(gap)
}

#[cfg(test)]
mod tests;
