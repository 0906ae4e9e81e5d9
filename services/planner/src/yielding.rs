//! Yielding in a passage: when someone comes head-on where the two cannot
//! pass with the policy's margin (a corridor, an aisle), the vehicle moves
//! aside to a lane beside the obstacle's predicted path, turns parallel to
//! the passage and waits there until it has passed. The thesis' steering
//! round an oncoming person is for open floor: in a corridor 4 m wide it
//! turned the vehicle almost across the corridor and stopped it there, its
//! length spanning the person's lane.
//!
//! The geometry is in the passage's frame, fixed when yielding begins: the
//! axis is the vehicle's way then (along), its left normal the lateral
//! coordinate. The obstacle's swept band is its lateral position now and
//! where it meets the vehicle, widened by its radius, 2 sigma and the
//! margin; the vehicle's place is beside the band with its footprint
//! parallel to the axis (its half width across, not a disc), and inside
//! the walls by `wall_clear_m`. The side with more room is taken and kept,
//! and the place only ever moves further from the band, so track noise
//! cannot make the vehicle swing back and forth.
use crate::collision::Footprint;
use crate::following::width_across;
use crate::free_space::FreeSpace;
use crate::perception::MovingObstacle;
use agv_shared::geometry::{Frame, Pose, wrap_angle as wrap};
use core::f64::consts::FRAC_PI_2;

/// An obstacle whose velocity is within this angle's cosine of the
/// reverse of the vehicle's way comes head-on (about 45 deg).
const ONCOMING_COS: f64 = 0.7;
/// Slower than this, an obstacle is not coming: it stands (a stopped
/// leader the planner keeps as a moving obstacle has a noisy velocity of a
/// few cm/s that may point anywhere), m/s.
const WALKING_MPS: f64 = 0.1;
/// On open floor only someone this fast ...
const OPEN_WALKING_MPS: f64 = 0.5;
/// ... and this far (bumper to them) is stood aside for, m.
const OPEN_MIN_GAP_M: f64 = 4.0;
/// The predicted meeting point is taken at most this far ahead, s.
const MEETING_HORIZON_S: f64 = 6.0;
/// Within this of its place across, the vehicle is there, m.
const THERE_M: f64 = 0.05;
/// Gone from the moving obstacles, or no longer coming head-on, this many
/// planner cycles in a row: yielding ends (a second at the 25 Hz of scans
/// alone, half a second in a launched planner that also cycles on its
/// 20 ms tick).
const MISSING_CYCLES: u32 = 25;
/// The place stays this much outside the free space's inflated disc, so
/// the free distance along the passage stays meaningful there, m.
const OUTSIDE_DISC_M: f64 = 0.05;
/// Rooms within this of each other are alike, m.
const ALIKE_M: f64 = 0.05;

/// How the vehicle yields.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct YieldConfig {
    /// Narrower than this across is a passage, m.
    pub passage_width_m: f64,
    /// Gap between the footprint and the obstacle's swept band, m.
    pub margin_m: f64,
    /// Gap kept from the walls, m.
    pub wall_clear_m: f64,
    /// An oncoming obstacle nearer than this (bumper to obstacle) is
    /// yielded to, m ...
    pub trigger_m: f64,
    /// ... or nearer than this at the speed the two close, s: the policy's
    /// horizon, so that a fast walker is yielded to before the thesis'
    /// steering round (which sees as far) would turn the vehicle across.
    pub trigger_s: f64,
    /// Steepest slant towards the place beside the band, rad.
    pub max_slant_rad: f64,
    /// The slant aims this far ahead, m: atan(error across / this).
    pub lookahead_m: f64,
    /// Speed while moving aside, m/s.
    pub speed_mps: f64,
}

/// What yielding commands this cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum YieldStep {
    /// Drive towards the place beside the band.
    Move {
        /// Heading, world, rad.
        heading: f64,
        /// Speed, m/s.
        speed: f64,
    },
    /// At the place (or no further to go): stand, parallel to the axis.
    Stand {
        /// The axis, world, rad.
        heading: f64,
    },
}

/// Yielding to one obstacle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Yielding {
    id: u32,
    origin: [f64; 2],
    axis: f64,
    side: f64,
    place: f64,
    limit: f64,
    missing: u32,
}

/// Where standing aside may begin.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Where {
    /// In a passage (under `passage_width_m` across), for anyone walking.
    Passage,
    /// Anywhere, when nothing else the policy knows is safe and standing
    /// would be in the way: only for someone seen coming from afar at a
    /// walking pace, not for the false tracks that flicker on the corners
    /// of pallets close by (a probe in `clutter` stood for 280 s for one).
    Open,
}

/// The frame along the axis through `origin`: (along, across).
fn frame(origin: [f64; 2], axis: f64, p: [f64; 2]) -> (f64, f64) {
    Frame::new(origin, axis).local(p)
}

impl Yielding {
    /// Starts yielding when an obstacle comes head-on in the vehicle's
    /// lane along `heading` within the trigger distance or time (at the
    /// vehicle's `speed`), and the vehicle is in a passage (`Where::Passage`)
    /// or anywhere (`Where::Open`, for someone fast and far enough); None
    /// otherwise.
    #[allow(clippy::too_many_arguments)]
    pub fn begin(
        place: Where,
        cfg: &YieldConfig,
        pose: Pose,
        speed: f64,
        footprint: Footprint,
        heading: f64,
        free: &FreeSpace,
        movers: &[MovingObstacle],
    ) -> Option<Self> {
        let (min_speed, min_gap) = match place {
            Where::Passage => (WALKING_MPS, 0.0),
            Where::Open => (OPEN_WALKING_MPS, OPEN_MIN_GAP_M),
        };
        if place == Where::Passage
            && !width_across(free, heading).is_some_and(|w| w < cfg.passage_width_m)
        {
            return None;
        }
        let origin = [pose.x, pose.y];
        let oncoming = movers
            .iter()
            .filter(|m| {
                let (along, _) = frame(origin, heading, m.position);
                let (ahead, _) = frame([0.0, 0.0], heading, m.velocity);
                let its_speed = m.velocity[0].hypot(m.velocity[1]);
                let band = Self::band(cfg, footprint, origin, heading, m);
                let gap = along - footprint.half_length - m.radius;
                let closing = -ahead + speed.max(0.0);
                (gap < cfg.trigger_m || gap < closing * cfg.trigger_s)
                    && along > 0.0
                    && its_speed >= min_speed
                    && gap >= min_gap
                    && -ahead >= ONCOMING_COS * its_speed
                    && band.0 < 0.0
                    && band.1 > 0.0
            })
            .min_by(|a, b| {
                let d = |m: &MovingObstacle| frame(origin, heading, m.position).0;
                d(a).total_cmp(&d(b))
            })?;
        let band = Self::band(cfg, footprint, origin, heading, oncoming);
        let limit = |side: f64| Self::wall_limit(cfg, footprint, free, heading, side, 0.0);
        let room = |side: f64, edge: f64| limit(side).map(|l| side * (l - edge));
        let (left, right) = (room(1.0, band.1), room(-1.0, band.0));
        let side = match (left, right) {
            // Keep right when both are alike (the factory's convention).
            (Some(l), Some(r)) if r >= l - ALIKE_M => -1.0,
            (Some(_), _) => 1.0,
            (None, Some(_)) => -1.0,
            (None, None) => return None,
        };
        let limit = limit(side)?;
        let edge = if side > 0.0 { band.1 } else { band.0 };
        Some(Self {
            id: oncoming.id,
            origin,
            axis: heading,
            side,
            place: Self::clamp_to(side, edge, limit),
            limit,
            missing: 0,
        })
    }

    /// The swept band across (low, high) of `m` in the frame, widened so
    /// that a parallel footprint centred outside it keeps the margin.
    fn band(
        cfg: &YieldConfig,
        footprint: Footprint,
        origin: [f64; 2],
        axis: f64,
        m: &MovingObstacle,
    ) -> (f64, f64) {
        let (along, across) = frame(origin, axis, m.position);
        let (ahead, sideways) = frame([0.0, 0.0], axis, m.velocity);
        let meeting_s = if ahead < 0.0 {
            (along / -ahead).clamp(0.0, MEETING_HORIZON_S)
        } else {
            0.0
        };
        let at_meeting = across + sideways * meeting_s;
        let half = m.radius + 2.0 * m.sigma + cfg.margin_m + footprint.half_width;
        (across.min(at_meeting) - half, across.max(at_meeting) + half)
    }

    /// The farthest across the vehicle's centre may go on `side` (+1 left),
    /// in the frame, from the free space at right angles to the axis: the
    /// footprint `wall_clear_m` from the wall, and the centre outside the
    /// free space's inflated disc (inside it every heading towards the
    /// wall, the passage's own included, reads 0 free). None when that side
    /// is not in view.
    fn wall_limit(
        cfg: &YieldConfig,
        footprint: Footprint,
        free: &FreeSpace,
        axis: f64,
        side: f64,
        across_now: f64,
    ) -> Option<f64> {
        let towards = axis + side * FRAC_PI_2;
        free.known(towards).then(|| {
            let free_across = free.free(towards);
            if free_across <= 0.0 {
                // Already inside the disc: no further.
                return across_now;
            }
            let wall = free_across + free.radius();
            let keep =
                (footprint.half_width + cfg.wall_clear_m).max(free.radius() + OUTSIDE_DISC_M);
            across_now + side * (wall - keep)
        })
    }

    /// `edge` on `side`, but no farther than `limit`.
    fn clamp_to(side: f64, edge: f64, limit: f64) -> f64 {
        side * (side * edge).min(side * limit)
    }

    /// The obstacle yielded to.
    pub fn obstacle(&self) -> u32 {
        self.id
    }

    /// The passage's axis, world, rad.
    pub fn axis(&self) -> f64 {
        self.axis
    }

    /// The side taken, +1 left of the axis, -1 right.
    pub fn side(&self) -> f64 {
        self.side
    }

    /// This cycle's command, or None when the obstacle has passed the
    /// vehicle or has been gone for a second.
    pub fn step(
        &mut self,
        cfg: &YieldConfig,
        pose: Pose,
        footprint: Footprint,
        free: &FreeSpace,
        movers: &[MovingObstacle],
    ) -> Option<YieldStep> {
        let (along_now, across_now) = frame(self.origin, self.axis, [pose.x, pose.y]);
        let oncoming = |m: &&MovingObstacle| {
            let (ahead, _) = frame([0.0, 0.0], self.axis, m.velocity);
            m.id == self.id && -ahead >= ONCOMING_COS * m.velocity[0].hypot(m.velocity[1])
        };
        match movers.iter().find(oncoming) {
            Some(m) => {
                self.missing = 0;
                let (along, _) = frame(self.origin, self.axis, m.position);
                if along - along_now < -(footprint.half_length + m.radius) {
                    return None;
                }
                // Further from the band when it has moved towards the
                // vehicle's side, never back: noise must not swing it.
                let origin = [pose.x, pose.y];
                let band = Self::band(cfg, footprint, origin, self.axis, m);
                let edge = across_now + if self.side > 0.0 { band.1 } else { band.0 };
                if self.side * edge > self.side * self.place {
                    self.place = edge;
                }
            }
            None => {
                self.missing += 1;
                if self.missing > MISSING_CYCLES {
                    return None;
                }
            }
        }
        // The limit only tightens: a wall seen nearer stays nearer.
        if let Some(limit) =
            Self::wall_limit(cfg, footprint, free, self.axis, self.side, across_now)
        {
            self.limit = Self::clamp_to(self.side, self.limit, limit);
        }
        self.place = Self::clamp_to(self.side, self.place, self.limit);
        let error = self.place - across_now;
        if self.side * error <= THERE_M {
            return Some(YieldStep::Stand { heading: self.axis });
        }
        let slant = error
            .atan2(cfg.lookahead_m)
            .clamp(-cfg.max_slant_rad, cfg.max_slant_rad);
        Some(YieldStep::Move {
            heading: wrap(self.axis + slant),
            speed: cfg.speed_mps,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Yielding begun in a passage by the vehicle at the origin, heading
    /// along x at 0.25 m/s.
    fn begin_here(free: &FreeSpace, movers: &[MovingObstacle]) -> Option<Yielding> {
        Yielding::begin(
            Where::Passage,
            &CFG,
            Pose::default(),
            0.25,
            AGV,
            0.0,
            free,
            movers,
        )
    }

    const AGV: Footprint = Footprint {
        half_length: 0.5,
        half_width: 0.3,
    };
    const CFG: YieldConfig = YieldConfig {
        passage_width_m: 6.0,
        margin_m: 0.3,
        wall_clear_m: 0.15,
        trigger_m: 8.0,
        trigger_s: 10.0,
        max_slant_rad: 1.05,
        lookahead_m: 0.5,
        speed_mps: 0.2,
    };

    use crate::free_space::between_walls as corridor;

    fn person(at: [f64; 2], velocity: [f64; 2]) -> MovingObstacle {
        MovingObstacle {
            id: 3,
            position: at,
            velocity,
            radius: 0.3,
            sigma: 0.02,
            velocity_sigma: 0.02,
        }
    }

    #[test]
    fn a_person_head_on_off_centre_is_yielded_to_on_the_roomier_side() {
        // A 4 m corridor, the person 0.3 m left of the centre line.
        let free = corridor([0.0, 0.0], -2.0, 2.0);
        let p = person([6.0, 0.3], [-0.4, 0.0]);
        let y = begin_here(&free, &[p]).expect("yields");
        assert_eq!(y.side(), -1.0, "the right has more room");
        // The place: beside the band (0.3 - 0.3 - 0.04 - 0.3 - 0.3 = -0.64)
        // and outside the 0.8 m disc at the wall (-2 + 0.85 = -1.15). On
        // the left the band reaches 1.24, past the wall's 1.15.
        assert!((y.place - -0.64).abs() < 1e-9, "{}", y.place);
    }

    #[test]
    fn it_moves_aside_then_stands_parallel_then_goes_once_passed() {
        let free = corridor([0.0, 0.0], -2.0, 2.0);
        let p = person([6.0, 0.0], [-0.4, 0.0]);
        let mut y = begin_here(&free, &[p]).expect("yields");
        match y.step(&CFG, Pose::default(), AGV, &free, &[p]) {
            Some(YieldStep::Move { heading, speed }) => {
                assert!(
                    heading * y.side() > 0.5,
                    "slanted towards its side: {heading}"
                );
                assert_eq!(speed, 0.2);
            }
            other => panic!("{other:?}"),
        }
        // There, turned a little: stands, parallel to the corridor.
        let there = Pose {
            x: 0.5,
            y: y.place,
            heading: 0.4 * y.side(),
        };
        let free_there = corridor([there.x, there.y], -2.0, 2.0);
        let p2 = person([3.0, 0.0], [-0.4, 0.0]);
        assert_eq!(
            y.step(&CFG, there, AGV, &free_there, &[p2]),
            Some(YieldStep::Stand { heading: 0.0 })
        );
        // Its place stands clear of the swept band, footprint as oriented.
        let band_edge = 0.3 + 2.0 * 0.02 + CFG.margin_m;
        assert!(y.place.abs() - AGV.half_width >= band_edge - 1e-9);
        // Passed: done.
        let passed = person([-1.0, 0.0], [-0.4, 0.0]);
        assert_eq!(y.step(&CFG, there, AGV, &free_there, &[passed]), None);
    }

    #[test]
    fn in_the_open_only_someone_fast_and_far_is_stood_aside_for() {
        let mut open = FreeSpace::new(360);
        open.compute(
            [0.0, 0.0],
            &[],
            0.8,
            20.0,
            (-core::f64::consts::PI, core::f64::consts::PI),
        );
        let begin = |place, m: MovingObstacle| {
            Yielding::begin(place, &CFG, Pose::default(), 0.25, AGV, 0.0, &open, &[m])
        };
        let fast_far = person([8.0, 0.1], [-1.2, 0.0]);
        assert!(begin(Where::Open, fast_far).is_some());
        assert!(begin(Where::Passage, fast_far).is_none(), "not a passage");
        // A walker at 0.4 m/s, and a false track 3 m off on a pallet's
        // corner "moving" fast, are the thesis' policy's.
        assert!(begin(Where::Open, person([8.0, 0.1], [-0.4, 0.0])).is_none());
        assert!(begin(Where::Open, person([3.5, 0.1], [-1.2, 0.0])).is_none());
    }

    #[test]
    fn noise_in_the_track_never_swings_the_place_back() {
        let free = corridor([0.0, 0.0], -2.0, 2.0);
        let p = person([6.0, 0.0], [-0.4, 0.0]);
        let mut y = begin_here(&free, &[p]).expect("yields");
        assert_eq!(y.side(), -1.0, "both sides alike: keep right");
        let first = y.place;
        for k in 0..20 {
            let wobble = if k % 2 == 0 { 0.05 } else { -0.05 };
            let noisy = person([6.0 - 0.016 * f64::from(k), wobble], [-0.4, wobble]);
            y.step(&CFG, Pose::default(), AGV, &free, &[noisy]);
            assert!(y.place * y.side() >= first * y.side() - 1e-9);
        }
        assert_eq!(y.side(), -1.0);
    }

    #[test]
    fn open_floor_far_away_or_same_way_is_not_yielded_to() {
        let open = corridor([0.0, 0.0], -12.0, 12.0);
        let head_on = person([6.0, 0.0], [-0.4, 0.0]);
        assert_eq!(begin_here(&open, &[head_on]), None);
        let free = corridor([0.0, 0.0], -2.0, 2.0);
        for m in [
            person([12.0, 0.0], [-0.4, 0.0]),
            person([6.0, 0.0], [0.4, 0.0]),
            person([6.0, 1.6], [-0.4, 0.0]),
            person([-3.0, 0.0], [-0.4, 0.0]),
        ] {
            assert_eq!(begin_here(&free, &[m]), None, "{m:?}");
        }
    }

    #[test]
    fn too_narrow_to_stand_aside_clear_goes_as_far_as_the_wall_allows() {
        // 2.4 m across: beside a person on the centre line is 0.94 m out,
        // the wall allows 1.2 - 0.85 = 0.35 m.
        let free = corridor([0.0, 0.0], -1.2, 1.2);
        let p = person([5.0, 0.0], [-0.4, 0.0]);
        let y = begin_here(&free, &[p]).expect("yields");
        assert!((y.place.abs() - 0.35).abs() < 0.03, "{}", y.place);
    }
}
