//! From a scan to clusters in the world frame. A new cluster starts where
//! consecutive returns are farther apart than the adaptive breakpoint
//! distance (Borges & Aldon), capped so two people a metre apart at 15 m
//! stay two.
//!
//! A cluster separated from its neighbour by little more than the
//! breakpoint is marked `attached`: on a surface seen at a grazing angle
//! the point spacing hovers around the breakpoint, and the surface falls
//! apart into fragments that slide along it as the vehicle moves. Such a
//! fragment must not start a track (it would look like something moving);
//! an object that already has a track may still update it when it walks
//! past a wall.
//!
//! A cluster whose outline is cut is marked `truncated`: it touches the
//! first or last beam of the field of view, or the return just beyond one
//! of its edges is nearer (something in front hides part of it). Its
//! centre is pulled towards the visible part, so a person leaving the
//! field of view behind the vehicle, or passing behind another, would seem
//! to veer and slow down.
use agv_shared::msg::ScanFrame;

/// Segmentation settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SegmentConfig {
    /// Worst acceptable incidence angle lambda, rad.
    pub lambda_rad: f64,
    /// Range noise 1-sigma, m.
    pub range_sigma_m: f64,
    /// Cap on the breakpoint distance, m.
    pub max_gap_m: f64,
    /// Fewest returns a cluster needs.
    pub min_points: usize,
    /// A cluster is attached when a neighbour is nearer than this many
    /// breakpoints.
    pub attach_factor: f64,
    /// A cluster is truncated when the return beyond an edge is nearer
    /// than the edge by more than this, m.
    pub occluded_by_m: f64,
}

impl SegmentConfig {
    /// The settings a parameter file's `[tracker.segment]` gives.
    pub fn from_params(p: &agv_shared::params::SegmentParams) -> Self {
        Self {
            lambda_rad: p.lambda_deg.to_radians(),
            range_sigma_m: p.range_sigma_m,
            max_gap_m: p.max_gap_m,
            min_points: p.min_points as usize,
            attach_factor: p.attach_factor,
            occluded_by_m: p.occluded_by_m,
        }
    }
}

impl Default for SegmentConfig {
    /// The default `[tracker.segment]`.
    fn default() -> Self {
        Self::from_params(&agv_shared::params::SegmentParams::default())
    }
}

/// A cluster and its features, world frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cluster {
    /// Mean of the points, m.
    pub centroid: [f64; 2],
    /// Estimated centre of the object: the centroid moved away from the
    /// scanner by pi/4 of the half extent, where the centroid of the
    /// visible half of a round object lies (people, poles).
    pub center: [f64; 2],
    /// First and last point (the thesis' edge points), m.
    pub edges: [[f64; 2]; 2],
    /// Point nearest the scanner, m.
    pub nearest: [f64; 2],
    /// Distance between the edges, m.
    pub extent_m: f64,
    /// Returns in the cluster.
    pub points: usize,
    /// Separated from a neighbour by less than `attach_factor`
    /// breakpoints: likely a fragment of a larger surface.
    pub attached: bool,
    /// Cut by the field of view's edge or by something in front: the
    /// centre is biased towards the visible part.
    pub truncated: bool,
}

/// Where the scan was taken: vehicle pose (x, y, heading) in the world
/// (the shared pose).
pub use agv_shared::geometry::Pose;

/// Breakpoint distance after a return at `range` with beam spacing `step`.
pub fn breakpoint(config: &SegmentConfig, range: f64, step: f64) -> f64 {
    let abd = range * step.sin() / (config.lambda_rad - step).sin() + 3.0 * config.range_sigma_m;
    abd.min(config.max_gap_m)
}

/// Clusters of `scan` seen from `pose`, written into `out` (cleared first;
/// capacity is the caller's, so a steady state allocates nothing).
pub fn segment(scan: &ScanFrame, pose: Pose, config: &SegmentConfig, out: &mut Vec<Cluster>) {
    out.clear();
    let (s, c) = pose.heading.sin_cos();
    let origin = [
        pose.x + c * f64::from(scan.mount_x_m) - s * f64::from(scan.mount_y_m),
        pose.y + s * f64::from(scan.mount_x_m) + c * f64::from(scan.mount_y_m),
    ];
    let step = f64::from(scan.angle_step_rad).abs();
    let mut acc = Accumulator::default();
    let mut previous: Option<([f64; 2], f64, usize)> = None;
    let last = scan.len().saturating_sub(1);
    for i in 0..scan.len() {
        let Some(range) = scan.valid_range_m(i) else {
            // An invalid return ends nothing by itself, but a gap of
            // several beams will show in the distance to the next point.
            continue;
        };
        let range = f64::from(range);
        let angle = pose.heading + f64::from(scan.angle_rad(i));
        let p = [
            origin[0] + range * angle.cos(),
            origin[1] + range * angle.sin(),
        ];
        if let Some((q, q_range, q_index)) = previous {
            let gap = (p[0] - q[0]).hypot(p[1] - q[1]);
            let limit = breakpoint(config, q_range, step);
            if gap > limit {
                let close = gap < config.attach_factor * limit;
                // Only a return in the very next beam hides an edge: past
                // a few beams with no return there is open space.
                let adjacent = i - q_index <= 2;
                acc.attached |= close;
                acc.truncated |= adjacent && range < q_range - config.occluded_by_m;
                acc.flush(config, origin, out);
                acc.attached = close;
                acc.truncated = adjacent && q_range < range - config.occluded_by_m;
            }
        }
        acc.truncated |= i == 0 || i == last;
        acc.add(p, range);
        previous = Some((p, range, i));
    }
    acc.flush(config, origin, out);
}

#[derive(Default)]
struct Accumulator {
    sum: [f64; 2],
    n: usize,
    first: [f64; 2],
    last: [f64; 2],
    nearest: ([f64; 2], f64),
    attached: bool,
    truncated: bool,
}

impl Accumulator {
    fn add(&mut self, p: [f64; 2], range: f64) {
        if self.n == 0 {
            self.first = p;
            self.nearest = (p, range);
        }
        self.sum[0] += p[0];
        self.sum[1] += p[1];
        self.last = p;
        if range < self.nearest.1 {
            self.nearest = (p, range);
        }
        self.n += 1;
    }

    fn flush(&mut self, config: &SegmentConfig, origin: [f64; 2], out: &mut Vec<Cluster>) {
        if self.n >= config.min_points {
            let centroid = [self.sum[0] / self.n as f64, self.sum[1] / self.n as f64];
            let extent = (self.last[0] - self.first[0]).hypot(self.last[1] - self.first[1]);
            let (dx, dy) = (centroid[0] - origin[0], centroid[1] - origin[1]);
            let d = dx.hypot(dy).max(1e-9);
            let push = core::f64::consts::FRAC_PI_4 * extent / 2.0;
            out.push(Cluster {
                centroid,
                center: [centroid[0] + dx / d * push, centroid[1] + dy / d * push],
                edges: [self.first, self.last],
                nearest: self.nearest.0,
                extent_m: extent,
                points: self.n,
                attached: self.attached,
                truncated: self.truncated,
            });
        }
        *self = Self::default();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_wall_at_a_grazing_angle_falls_into_attached_fragments_a_person_does_not() {
        use agv_shared::noise::Noise;
        use agv_sim::raycast::Geometry;
        use agv_sim::scenario::Shape;
        // A long wall 0.4 m beside the scanner's line of sight (the
        // vehicle passing a box closely) and a person well clear of it.
        let geometry = Geometry {
            shapes: vec![
                (
                    [6.0, 0.45],
                    Shape::Box {
                        size: [8.0, 0.1],
                        heading_rad: 0.0,
                    },
                ),
                ([4.0, -3.0], Shape::Disc { radius: 0.3 }),
            ],
            walls: None,
        };
        let scan = geometry.scan_from_origin(1081, 0.25, 20.0, 0.01, &mut Noise::new(5));
        let mut out = Vec::new();
        segment(&scan, Pose::default(), &SegmentConfig::default(), &mut out);
        let person = out
            .iter()
            .find(|c| (c.center[0] - 4.0).hypot(c.center[1] + 3.0) < 0.3)
            .expect("the person is a cluster");
        assert!(!person.attached);
        let fragments: Vec<_> = out
            .iter()
            .filter(|c| c.centroid[1] > 0.3 && c.extent_m < 1.2)
            .collect();
        assert!(!fragments.is_empty(), "the wall breaks up: {out:?}");
        assert!(
            fragments.iter().all(|c| c.attached),
            "every small piece of the wall is attached: {fragments:?}"
        );
    }

    #[test]
    fn a_cut_outline_is_truncated_a_whole_one_is_not() {
        use agv_shared::noise::Noise;
        use agv_sim::raycast::Geometry;
        use agv_sim::scenario::Shape;
        let disc = Shape::Disc { radius: 0.3 };
        let at_bearing =
            |deg: f64, r: f64| [r * deg.to_radians().cos(), r * deg.to_radians().sin()];
        let clusters = |shapes: Vec<([f64; 2], Shape)>| {
            let g = Geometry {
                shapes,
                walls: None,
            };
            let scan = g.scan_from_origin(1081, 0.25, 20.0, 0.01, &mut Noise::new(9));
            let mut out = Vec::new();
            segment(&scan, Pose::default(), &SegmentConfig::default(), &mut out);
            out
        };
        let near = |out: &[Cluster], p: [f64; 2]| {
            *out.iter()
                .find(|c| (c.centroid[0] - p[0]).hypot(c.centroid[1] - p[1]) < 0.5)
                .expect("a cluster there")
        };
        // In the open, and right beside the field of view's edge.
        let open = at_bearing(-120.0, 2.0);
        assert!(!near(&clusters(vec![(open, disc)]), open).truncated);
        let leaving = at_bearing(-134.0, 2.0);
        assert!(near(&clusters(vec![(leaving, disc)]), leaving).truncated);
        // Half behind a nearer person: the far one is cut, the near one
        // (with open space behind it on both sides) is whole.
        let (front, back) = (at_bearing(10.0, 3.0), at_bearing(15.0, 6.0));
        let out = clusters(vec![(front, disc), (back, disc)]);
        assert!(!near(&out, front).truncated);
        assert!(near(&out, back).truncated);
    }

    #[test]
    fn defaults_are_the_thesis_figures() {
        let c = SegmentConfig::default();
        assert_eq!(c.lambda_rad, 10f64.to_radians());
        assert_eq!((c.range_sigma_m, c.max_gap_m), (0.01, 0.4));
        assert_eq!(
            (c.min_points, c.attach_factor, c.occluded_by_m),
            (3, 2.0, 0.2)
        );
    }

    #[test]
    fn breakpoints_grow_with_range_up_to_the_cap() {
        let c = SegmentConfig::default();
        let step = 0.25f64.to_radians();
        // docs/algorithms.md#breakpoint-distance: 0.056 m at 1 m, 0.288 m at 10 m; capped at 0.4.
        assert!((breakpoint(&c, 1.0, step) - 0.056).abs() < 0.002);
        assert!((breakpoint(&c, 10.0, step) - 0.288).abs() < 0.003);
        assert_eq!(breakpoint(&c, 20.0, step), 0.4);
    }
}
