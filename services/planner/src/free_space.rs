//! How far the vehicle, inflated to a disc, can drive straight in each of
//! `bins` headings before it touches a static point: tangent bug's range
//! function in configuration space (docs/algorithms.md#range-function-in-c-space). Working
//! in C-space makes the discontinuities of this function the tangent
//! headings past an obstacle's edges, with the vehicle's width and the
//! margin already in them, and rejects gaps narrower than the vehicle.
//!
//! Headings outside the scanner's field of view are unknown: never free.
use agv_shared::geometry::{dist, wrap_angle as wrap};
use core::f64::consts::{PI, TAU};

/// The free distance per heading around one origin.
#[derive(Debug, Clone)]
pub struct FreeSpace {
    origin: [f64; 2],
    range: f64,
    radius: f64,
    free: Vec<f64>,
    known: Vec<bool>,
}

/// A discontinuity of the free distance: tangent bug's endpoint O_i.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Endpoint {
    /// The heading on the free side of the jump, rad.
    pub heading: f64,
    /// Distance to the endpoint along it (the shorter side's free
    /// distance), m.
    pub distance: f64,
    /// The endpoint, world, m.
    pub at: [f64; 2],
    /// +1: free space is counter-clockwise of the obstacle (the obstacle
    /// is on the vehicle's right when it passes); -1: clockwise.
    pub side: i8,
}

impl FreeSpace {
    /// `bins` headings evenly around the circle.
    pub fn new(bins: usize) -> Self {
        let bins = bins.max(8);
        Self {
            origin: [0.0; 2],
            range: 0.0,
            radius: 0.0,
            free: vec![0.0; bins],
            known: vec![false; bins],
        }
    }

    /// Number of headings.
    pub fn bins(&self) -> usize {
        self.free.len()
    }

    /// The heading of bin `k`, rad.
    pub fn heading(&self, k: usize) -> f64 {
        wrap(-PI + (k as f64 + 0.5) * TAU / self.bins() as f64)
    }

    /// The bin a heading falls in.
    pub fn bin(&self, heading: f64) -> usize {
        let n = self.bins();
        let k = ((wrap(heading) + PI) / TAU * n as f64).floor() as isize;
        k.rem_euclid(n as isize) as usize
    }

    /// Recomputes around `origin` for a disc of `radius`, from `points`,
    /// out to `range`; headings outside `fov` (world, from, to) unknown.
    pub fn compute(
        &mut self,
        origin: [f64; 2],
        points: &[[f64; 2]],
        radius: f64,
        range: f64,
        fov: (f64, f64),
    ) {
        self.compute_shape(origin, points, radius, None, range, fov);
    }

    /// Recomputes for the vehicle driving straight along each heading, turned
    /// to it already: the strip it sweeps is `half_width` to either side, and
    /// its front is `front` ahead of `origin`. Unlike the disc, a point beside
    /// the vehicle's way never blocks it, so a gap as narrow as the strip is
    /// open; turning is not modelled (a door is entered aligned).
    pub fn compute_swept(
        &mut self,
        origin: [f64; 2],
        points: &[[f64; 2]],
        half_width: f64,
        front: f64,
        range: f64,
        fov: (f64, f64),
    ) {
        self.compute_shape(origin, points, half_width, Some(front), range, fov);
    }

    /// The disc (`front` None) or the swept strip.
    fn compute_shape(
        &mut self,
        origin: [f64; 2],
        points: &[[f64; 2]],
        radius: f64,
        front: Option<f64>,
        range: f64,
        fov: (f64, f64),
    ) {
        self.origin = origin;
        self.range = range;
        self.radius = radius;
        let n = self.bins();
        let span = fov.1 - fov.0;
        for k in 0..n {
            let h = self.heading(k);
            let known = span >= TAU || wrap(h - fov.0).rem_euclid(TAU) <= span;
            self.known[k] = known;
            self.free[k] = if known { range } else { 0.0 };
        }
        let bin_width = TAU / n as f64;
        let (sin_step, cos_step) = bin_width.sin_cos();
        for p in points {
            let d = [p[0] - origin[0], p[1] - origin[1]];
            // Per point, only cheap arithmetic besides one atan2 and one
            // sin_cos: at 1081 points a cycle, this part was most of a
            // planner cycle.
            let dist = (d[0] * d[0] + d[1] * d[1]).sqrt();
            if dist.is_nan() || dist > range + radius + front.unwrap_or(0.0) {
                continue;
            }
            let angle = d[1].atan2(d[0]);
            // The headings within `half` of the point's bearing meet its
            // disc; inside the disc already, every heading towards it.
            let (cos_half, reach_angle) = if dist <= radius {
                (0.0, PI / 2.0)
            } else {
                let sin_half = radius / dist;
                let cos_half = (1.0 - sin_half * sin_half).sqrt();
                // tan(half) >= half: a bin or two more for near points,
                // never fewer.
                (cos_half, (sin_half / cos_half).min(PI / 2.0))
            };
            let reach = (reach_angle / bin_width).ceil() as isize + 1;
            // atan2 is within [-pi, pi]: no wrapping for the bin, its
            // heading or the offset between them (|offset| <= one bin).
            let centre = (((angle + PI) / bin_width) as usize).min(n - 1);
            let offset = -PI + (centre as f64 + 0.5) * bin_width - angle;
            // Bin j's heading relative to the point: its cosine and sine by
            // rotating one bin at a time, two multiply-adds per bin instead
            // of two transcendental calls.
            let (mut sin_d, mut cos_d) = (offset - reach as f64 * bin_width).sin_cos();
            let mut k = (centre as isize - reach).rem_euclid(n as isize) as usize;
            for _ in -reach..=reach {
                let (sin_here, cos_here) = (sin_d, cos_d);
                (sin_d, cos_d) = (
                    sin_here * cos_step + cos_here * sin_step,
                    cos_here * cos_step - sin_here * sin_step,
                );
                let here = k;
                k = if k + 1 == n { 0 } else { k + 1 };
                // |delta| <= half, for |delta| < pi and half <= pi/2.
                if !self.known[here] || cos_here < cos_half {
                    continue;
                }
                let along = dist * cos_here;
                let hit = match front {
                    // The strip: within it (|perp| <= radius, ahead) the
                    // front meets the point.
                    Some(front) => (along - front).max(0.0),
                    None if dist <= radius => 0.0,
                    None => {
                        let perp = dist * sin_here;
                        (along - (radius * radius - perp * perp).max(0.0).sqrt()).max(0.0)
                    }
                };
                if hit < self.free[here] {
                    self.free[here] = hit;
                }
            }
        }
    }

    /// Whether anything is known about `heading`.
    pub fn known(&self, heading: f64) -> bool {
        self.known[self.bin(heading)]
    }

    /// Free distance along `heading`, m: the smaller of the two bins
    /// nearest it, so a heading between bins is never optimistic.
    pub fn free(&self, heading: f64) -> f64 {
        let n = self.bins() as f64;
        let x = (wrap(heading) + PI) / TAU * n - 0.5;
        if (x - x.round()).abs() < 1e-6 {
            return self.free[x.round().rem_euclid(n) as usize];
        }
        let lo = x.floor().rem_euclid(n) as usize;
        let hi = (lo + 1) % self.bins();
        self.free[lo].min(self.free[hi])
    }

    /// The radius the vehicle was inflated to, m.
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// The planning range, m.
    pub fn range(&self) -> f64 {
        self.range
    }

    /// Whether the straight way to `goal` is free within range.
    pub fn goal_visible(&self, goal: [f64; 2]) -> bool {
        let d = [goal[0] - self.origin[0], goal[1] - self.origin[1]];
        let dist = d[0].hypot(d[1]);
        let heading = d[1].atan2(d[0]);
        self.known(heading) && self.free(heading) >= dist.min(self.range) - 1e-6
    }

    /// Kamon's d_reach: the smallest distance to `goal` of any point the
    /// vehicle can drive to in a straight line from here.
    pub fn reach_distance(&self, goal: [f64; 2]) -> f64 {
        let mut best = dist(self.origin, goal);
        for k in 0..self.bins() {
            if !self.known[k] || self.free[k] <= 0.0 {
                continue;
            }
            let (s, c) = self.heading(k).sin_cos();
            let along = (goal[0] - self.origin[0]) * c + (goal[1] - self.origin[1]) * s;
            let t = along.clamp(0.0, self.free[k]);
            let p = [self.origin[0] + t * c, self.origin[1] + t * s];
            best = best.min(dist(p, goal));
        }
        best
    }

    /// The discontinuities of the free distance larger than `jump`, within
    /// the field of view, into `out`.
    pub fn endpoints(&self, jump: f64, out: &mut Vec<Endpoint>) {
        out.clear();
        let n = self.bins();
        for k in 0..n {
            let next = (k + 1) % n;
            if !self.known[k] || !self.known[next] {
                continue;
            }
            let (a, b) = (self.free[k], self.free[next]);
            if (a - b).abs() <= jump {
                continue;
            }
            // Free side: the longer one. Going from k to k+1 is
            // counter-clockwise: free at k+1 means the obstacle lies
            // clockwise (on the right).
            let (k_free, side, distance) = if b > a { (next, 1, a) } else { (k, -1, b) };
            let heading = self.heading(k_free);
            let (s, c) = heading.sin_cos();
            out.push(Endpoint {
                heading,
                distance,
                at: [self.origin[0] + distance * c, self.origin[1] + distance * s],
                side,
            });
        }
    }
}

/// Free space seen from `at` between two walls along x (x within 15 m) at
/// y = `low` and y = `high`: a corridor or aisle for the policy's tests.
#[cfg(test)]
pub(crate) fn between_walls(at: [f64; 2], low: f64, high: f64) -> FreeSpace {
    let mut points = Vec::new();
    for i in -300..=300 {
        let x = f64::from(i) * 0.05;
        points.push([x, low]);
        points.push([x, high]);
    }
    let mut fs = FreeSpace::new(360);
    fs.compute(at, &points, 0.8, 20.0, (-PI, PI));
    fs
}

#[cfg(test)]
mod tests {
    use super::*;

    fn wall(x: f64, y0: f64, y1: f64) -> Vec<[f64; 2]> {
        let n = ((y1 - y0) / 0.05) as usize;
        (0..=n).map(|i| [x, y0 + i as f64 * 0.05]).collect()
    }

    #[test]
    fn a_wall_ahead_blocks_the_headings_it_covers_in_c_space() {
        let mut fs = FreeSpace::new(360);
        let pts = wall(5.0, -1.0, 1.0);
        fs.compute([0.0, 0.0], &pts, 0.5, 20.0, (-PI, PI));
        assert!((fs.free(0.0) - 4.5).abs() < 0.02, "{}", fs.free(0.0));
        // Past the end of the wall by more than the radius: free.
        let clear = (1.6f64).atan2(5.0);
        assert_eq!(fs.free(clear), 20.0);
        assert_eq!(fs.free(PI), 20.0);
        assert!(!fs.goal_visible([10.0, 0.0]));
        assert!(fs.goal_visible([10.0, 5.0]));
        let mut ends = Vec::new();
        fs.endpoints(1.0, &mut ends);
        assert_eq!(ends.len(), 2);
        let left = ends.iter().find(|e| e.side == 1).expect("left end");
        let right = ends.iter().find(|e| e.side == -1).expect("right end");
        assert!(left.heading > 0.0 && right.heading < 0.0);
        // The endpoint headings clear the wall's ends by about the radius.
        let left_gap = 5.0 * left.heading.tan() - 1.0;
        assert!((0.4..0.75).contains(&left_gap), "{left_gap}");
    }

    #[test]
    fn a_gap_narrower_than_the_vehicle_is_closed() {
        let mut fs = FreeSpace::new(720);
        let mut pts = wall(5.0, -3.0, -0.3);
        pts.extend(wall(5.0, 0.3, 3.0));
        fs.compute([0.0, 0.0], &pts, 0.5, 20.0, (-PI, PI));
        assert!(fs.free(0.0) < 5.0);
        fs.compute([0.0, 0.0], &pts, 0.25, 20.0, (-PI, PI));
        assert_eq!(fs.free(0.0), 20.0, "a smaller vehicle fits through");
    }

    #[test]
    fn outside_the_field_of_view_nothing_is_free_and_reach_is_honest() {
        let mut fs = FreeSpace::new(360);
        let fov = (-135f64.to_radians(), 135f64.to_radians());
        fs.compute([0.0, 0.0], &[], 0.5, 20.0, fov);
        assert_eq!(fs.free(PI), 0.0);
        assert!(!fs.known(PI));
        assert!(!fs.goal_visible([-5.0, 0.0]));
        // A goal ahead within range is reachable; one behind only as
        // close as the edge of the field of view gets: 5 sin(45 deg).
        assert!(fs.reach_distance([5.0, 0.0]) < 0.05);
        let behind = fs.reach_distance([-5.0, 0.0]);
        assert!(
            (behind - 5.0 * 45f64.to_radians().sin()).abs() < 0.1,
            "{behind}"
        );
    }

    /// 400 points scattered round `origin` (seeded), and `fs` computed
    /// from them by `compute`, checked bin by bin against `hit`: the free
    /// distance a point leaves along a heading, from its (along, perp,
    /// distance) in the heading's frame, the trigonometry done directly.
    fn assert_against_the_definition(
        seed: u64,
        origin: [f64; 2],
        compute: impl Fn(&mut FreeSpace, &[[f64; 2]], (f64, f64)),
        hit: impl Fn(f64, f64, f64) -> Option<f64>,
    ) {
        let mut noise = agv_shared::noise::Noise::new(seed);
        let points: Vec<[f64; 2]> = (0..400)
            .map(|_| {
                let (r, a) = (0.1 + 21.0 * noise.uniform(), noise.uniform() * TAU);
                [origin[0] + r * a.cos(), origin[1] + r * a.sin()]
            })
            .collect();
        let (fov, range) = ((-2.0, 2.5), 20.0);
        let mut fs = FreeSpace::new(360);
        compute(&mut fs, &points, fov);
        for k in 0..fs.bins() {
            let h = fs.heading(k);
            let known = wrap(h - fov.0).rem_euclid(TAU) <= fov.1 - fov.0;
            let expected = if !known {
                0.0
            } else {
                points
                    .iter()
                    .filter_map(|p| {
                        let (dx, dy) = (p[0] - origin[0], p[1] - origin[1]);
                        let along = dx * h.cos() + dy * h.sin();
                        let perp = -dx * h.sin() + dy * h.cos();
                        hit(along, perp, dx.hypot(dy))
                    })
                    .fold(range, f64::min)
            };
            assert!(
                (fs.free[k] - expected).abs() < 1e-9,
                "bin {k}: {} against {expected}",
                fs.free[k]
            );
        }
    }

    #[test]
    fn every_bin_is_the_distance_to_the_first_disc_it_meets() {
        // Where a ray from the origin first enters a disc round a point.
        let (origin, radius) = ([1.0, -2.0], 0.8);
        assert_against_the_definition(
            21,
            origin,
            |fs, points, fov| fs.compute(origin, points, radius, 20.0, fov),
            |along, perp, dist| {
                if dist <= radius {
                    // Towards it (within 90 deg) is blocked at once.
                    return (along >= 0.0).then_some(0.0);
                }
                (along > 0.0 && perp.abs() <= radius)
                    .then(|| (along - (radius * radius - perp * perp).sqrt()).max(0.0))
            },
        );
    }

    #[test]
    fn every_swept_bin_is_the_distance_to_the_first_point_in_its_strip() {
        // Where the front first meets a point inside the strip.
        let (origin, half_width, front) = ([-3.0, 1.0], 0.45, 0.8);
        assert_against_the_definition(
            22,
            origin,
            |fs, points, fov| fs.compute_swept(origin, points, half_width, front, 20.0, fov),
            |along, perp, _| {
                (along >= 0.0 && perp.abs() <= half_width).then(|| (along - front).max(0.0))
            },
        );
    }

    #[test]
    fn a_gap_just_wider_than_the_strip_is_open_though_the_disc_closes_it() {
        let mut pts = wall(5.0, -3.0, -0.7);
        pts.extend(wall(5.0, 0.7, 3.0));
        let mut fs = FreeSpace::new(720);
        fs.compute([0.0, 0.0], &pts, 0.8, 20.0, (-PI, PI));
        assert!(fs.free(0.0) < 5.0, "the 0.8 m disc does not fit 1.4 m");
        fs.compute_swept([0.0, 0.0], &pts, 0.65, 0.8, 20.0, (-PI, PI));
        assert_eq!(fs.free(0.0), 20.0, "the 1.3 m strip does");
        // Aimed at a jamb, the front stops short of it by its reach.
        let at_jamb = (0.9f64).atan2(5.0);
        assert!((fs.free(at_jamb) - (5.0 / at_jamb.cos() - 0.8)).abs() < 0.1);
    }

    #[test]
    fn inside_the_disc_only_headings_away_are_free() {
        let mut fs = FreeSpace::new(360);
        fs.compute([0.0, 0.0], &[[0.3, 0.0]], 0.5, 20.0, (-PI, PI));
        assert_eq!(fs.free(0.0), 0.0);
        assert_eq!(fs.free(1.0), 0.0);
        assert_eq!(fs.free(PI), 20.0);
    }
}
