//! Tracks: birth from unmatched clusters, gated global-nearest-neighbour
//! association, M-of-N confirmation, coasting through short occlusions,
//! deletion after a timeout, stable ids, and static/moving classification
//! from the estimated speed and its uncertainty.
use crate::assign::assign;
use crate::kalman::{Kalman, KalmanConfig};
use crate::segment::{Cluster, Pose, SegmentConfig, segment};
use agv_shared::msg::{ScanFrame, TRACK_CAPACITY, Track, TrackClass, TrackList, TrackState};

/// Tracker settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackerConfig {
    /// Segmentation.
    pub segment: SegmentConfig,
    /// Filters.
    pub kalman: KalmanConfig,
    /// Association gate, chi-square 2 dof (99 %: 9.21).
    pub gate: f64,
    /// Confirmed after `confirm_hits` hits in the last `confirm_window` scans.
    pub confirm_hits: u32,
    /// Window for confirmation, scans.
    pub confirm_window: u32,
    /// Deleted after this long without a hit, s: long enough to coast
    /// through one person passing behind another.
    pub delete_after_s: f64,
    /// A track that missed the gate re-acquires a cluster this close, m.
    pub reacquire_m: f64,
    /// Clusters wider than this are static geometry (walls, boxes), m.
    pub max_object_extent_m: f64,
    /// Moving when the speed exceeds this and 3 sigma of its uncertainty, m/s.
    pub moving_speed_mps: f64,
    /// Static after this long confirmed and slow, s.
    pub classify_after_s: f64,
    /// Moving only after its measured centre has moved this far, m.
    pub moving_distance_m: f64,
    /// A return nearer than the predicted position plus this hides it, m.
    pub occlusion_margin_m: f64,
    /// Deleted after this many scans saw through its predicted position.
    pub seen_through_scans: u32,
}

impl Default for TrackerConfig {
    /// The default `[tracker]` (and its `segment` and `kalman`).
    fn default() -> Self {
        Self::from_params(&agv_shared::params::TrackerParams::default())
    }
}

impl TrackerConfig {
    /// The configuration a parameter file's `[tracker]` section gives,
    /// `[tracker.segment]` and `[tracker.kalman]` included (the pose
    /// tolerance is the node's).
    pub fn from_params(p: &agv_shared::params::TrackerParams) -> Self {
        Self {
            segment: SegmentConfig::from_params(&p.segment),
            kalman: KalmanConfig::from_params(&p.kalman),
            gate: p.gate,
            confirm_hits: p.confirm_hits,
            confirm_window: p.confirm_window,
            delete_after_s: p.delete_after_s,
            reacquire_m: p.reacquire_m,
            max_object_extent_m: p.max_object_extent_m,
            moving_speed_mps: p.moving_speed_mps,
            classify_after_s: p.classify_after_s,
            moving_distance_m: p.moving_distance_m,
            occlusion_margin_m: p.occlusion_margin_m,
            seen_through_scans: p.seen_through_scans,
        }
    }
}

#[derive(Debug, Clone)]
struct Live {
    id: u32,
    kf: Kalman,
    born_s: f64,
    last_hit_s: f64,
    /// Hit history, newest in bit 0.
    hits: u32,
    confirmed: bool,
    class: TrackClass,
    cluster: Cluster,
    /// Consecutive scans that looked through where the track should be.
    seen_through: u32,
    /// Last time only a cut outline of it was seen, s: known to be there,
    /// not measured.
    glimpsed_s: f64,
    /// Where it was first measured.
    born_at: [f64; 2],
}

/// The tracker.
#[derive(Debug, Clone)]
pub struct Tracker {
    config: TrackerConfig,
    tracks: Vec<Live>,
    clusters: Vec<Cluster>,
    next_id: u32,
    last_s: Option<f64>,
}

impl Tracker {
    /// An empty tracker.
    pub fn new(config: TrackerConfig) -> Self {
        Self {
            config,
            tracks: Vec::with_capacity(TRACK_CAPACITY * 2),
            clusters: Vec::with_capacity(256),
            next_id: 1,
            last_s: None,
        }
    }

    /// One scan taken from `pose` at `t_s` (seconds of the run's clock);
    /// fills `out` (farthest dropped, and counted, beyond its capacity).
    pub fn step(&mut self, scan: &ScanFrame, pose: Pose, t_s: f64, out: &mut TrackList) {
        let cfg = self.config;
        let dt = self.last_s.map_or(0.0, |last| (t_s - last).max(0.0));
        self.last_s = Some(t_s);
        segment(scan, pose, &cfg.segment, &mut self.clusters);
        // Wide clusters are walls and boxes: static geometry for the
        // planner's tangent bug, not objects to track.
        self.clusters
            .retain(|c| c.extent_m <= cfg.max_object_extent_m);

        for t in &mut self.tracks {
            t.kf.predict(dt, &cfg.kalman);
            t.hits <<= 1;
        }
        let (rows, cols) = (self.tracks.len(), self.clusters.len());
        let mut cost = Vec::with_capacity(rows * cols);
        for t in &self.tracks {
            for c in &self.clusters {
                cost.push(t.kf.mahalanobis2(c.center, noise(c, &cfg.kalman)));
            }
        }
        let matches = assign(&cost, rows, cols, cfg.gate);
        let mut used = vec![false; cols];
        for (t, m) in self.tracks.iter_mut().zip(&matches) {
            if let Some(j) = *m {
                used[j] = true;
                t.observe(&self.clusters[j], t_s, &cfg.kalman);
            }
        }
        // Second chance for tracks that missed: a track coming out of an
        // occlusion (a person passing behind another) can reappear outside
        // the tight gate; re-acquire it within a plain distance rather than
        // give it a new id.
        let lost: Vec<usize> = (0..rows).filter(|&i| matches[i].is_none()).collect();
        let free: Vec<usize> = (0..cols).filter(|&j| !used[j]).collect();
        if !lost.is_empty() && !free.is_empty() {
            let mut distance = Vec::with_capacity(lost.len() * free.len());
            for &i in &lost {
                let p = self.tracks[i].kf.position();
                for &j in &free {
                    let c = self.clusters[j].center;
                    distance.push((p[0] - c[0]).hypot(p[1] - c[1]));
                }
            }
            let second = assign(&distance, lost.len(), free.len(), cfg.reacquire_m);
            for (k, m) in second.into_iter().enumerate() {
                if let Some(f) = m {
                    let (i, j) = (lost[k], free[f]);
                    used[j] = true;
                    self.tracks[i].observe(&self.clusters[j], t_s, &cfg.kalman);
                }
            }
        }
        for (j, c) in self.clusters.iter().enumerate() {
            // Fragments and cut outlines do not start tracks: their
            // centres move while the object does not.
            if !used[j] && !c.attached && !c.truncated {
                self.tracks.push(Live {
                    id: self.next_id,
                    kf: Kalman::new(c.center, &cfg.kalman),
                    born_s: t_s,
                    last_hit_s: t_s,
                    hits: 1,
                    confirmed: false,
                    class: TrackClass::Unknown,
                    cluster: *c,
                    seen_through: 0,
                    glimpsed_s: f64::NEG_INFINITY,
                    born_at: c.center,
                });
                self.next_id = self.next_id.wrapping_add(1).max(1);
            }
        }
        // Coast only through occlusions: a missed track where the scan
        // sees through its predicted position is not hidden, it is gone
        // (a ghost from a fragment, or a person who turned away).
        for t in &mut self.tracks {
            if t.last_hit_s == t_s || t.glimpsed_s == t_s {
                t.seen_through = 0;
            } else if sees_through(scan, pose, t.kf.position(), cfg.occlusion_margin_m) {
                t.seen_through += 1;
            } else {
                t.seen_through = 0;
            }
        }
        let window = (1u32 << cfg.confirm_window) - 1;
        self.tracks.retain(|t| {
            t_s - t.last_hit_s <= cfg.delete_after_s && t.seen_through < cfg.seen_through_scans
        });
        for t in &mut self.tracks {
            if !t.confirmed && (t.hits & window).count_ones() >= cfg.confirm_hits {
                t.confirmed = true;
            }
            let (speed, sigma) = t.kf.speed_and_sigma();
            if t.confirmed && t_s - t.born_s >= cfg.classify_after_s {
                // Moving also means having gone somewhere: the visible part
                // of a box corner shifts as the vehicle passes and its
                // centre seems to move, but it stays where it was.
                let c = t.cluster.center;
                let travelled = (c[0] - t.born_at[0]).hypot(c[1] - t.born_at[1]);
                t.class = if speed > cfg.moving_speed_mps
                    && speed > 3.0 * sigma
                    && travelled >= cfg.moving_distance_m
                {
                    TrackClass::Moving
                } else if speed < cfg.moving_speed_mps {
                    TrackClass::Static
                } else {
                    t.class
                };
            }
        }
        self.fill(pose, t_s, out);
    }

    fn fill(&self, pose: Pose, t_s: f64, out: &mut TrackList) {
        let mut order: Vec<(f64, usize)> = self
            .tracks
            .iter()
            .enumerate()
            .map(|(i, t)| {
                let p = t.kf.position();
                ((p[0] - pose.x).hypot(p[1] - pose.y), i)
            })
            .collect();
        order.sort_by(|a, b| a.0.total_cmp(&b.0));
        let n = order.len().min(TRACK_CAPACITY);
        out.count = n as u32;
        out.overflow_dropped = (order.len() - n) as u32;
        for (slot, &(_, i)) in out.tracks.iter_mut().zip(order.iter().take(n)) {
            let t = &self.tracks[i];
            let p = t.kf.position();
            let v = t.kf.velocity();
            let state = if !t.confirmed {
                TrackState::Tentative
            } else if t.last_hit_s < t_s {
                TrackState::Coasting
            } else {
                TrackState::Confirmed
            };
            let mut covariance = [0f32; 16];
            for (k, c) in covariance.iter_mut().enumerate() {
                *c = t.kf.p[(k / 4, k % 4)] as f32;
            }
            let e = t.cluster.edges;
            *slot = Track {
                id: t.id,
                state: state.into(),
                class: t.class.into(),
                position_m: [p[0] as f32, p[1] as f32],
                velocity_mps: [v[0] as f32, v[1] as f32],
                extent_m: [t.cluster.extent_m as f32, t.cluster.extent_m as f32],
                covariance,
                nearest_m: [t.cluster.nearest[0] as f32, t.cluster.nearest[1] as f32],
                edges_m: [
                    e[0][0] as f32,
                    e[0][1] as f32,
                    e[1][0] as f32,
                    e[1][1] as f32,
                ],
                age_s: (t_s - t.born_s) as f32,
                ..Track::default()
            };
        }
    }
}

/// How far a cluster's centre may be from the object's, 1-sigma m.
fn noise(c: &Cluster, k: &KalmanConfig) -> f64 {
    if c.truncated {
        k.truncated_sigma
    } else {
        k.measurement_sigma
    }
}

impl Live {
    /// The cluster associated with this track in the scan at `t_s`. A
    /// cut outline only says the object is there: its centre is biased
    /// towards the visible part by up to the object's size, the same way
    /// scan after scan, and fusing it would bend the velocity (a person
    /// leaving the field of view behind the vehicle would seem to slow
    /// and veer). The filter predicts through it, as through an
    /// occlusion.
    fn observe(&mut self, c: &Cluster, t_s: f64, config: &KalmanConfig) {
        if c.truncated {
            self.glimpsed_s = t_s;
            return;
        }
        self.kf.update(c.center, config.measurement_sigma);
        self.last_hit_s = t_s;
        self.hits |= 1;
        self.cluster = *c;
    }
}

/// Whether the scan looks past `p` (world): the beams around its bearing
/// return nothing nearer than its distance plus `margin`. False outside
/// the field of view (nothing is known there).
fn sees_through(scan: &ScanFrame, pose: Pose, p: [f64; 2], margin: f64) -> bool {
    let (s, c) = pose.heading.sin_cos();
    let (mx, my) = (f64::from(scan.mount_x_m), f64::from(scan.mount_y_m));
    let origin = [pose.x + c * mx - s * my, pose.y + s * mx + c * my];
    let (dx, dy) = (p[0] - origin[0], p[1] - origin[1]);
    let distance = dx.hypot(dy);
    let step = f64::from(scan.angle_step_rad);
    if scan.is_empty() || step == 0.0 || distance < 0.1 {
        return false;
    }
    let bearing = dy.atan2(dx) - pose.heading;
    let offset = (bearing - f64::from(scan.start_angle_rad)).rem_euclid(core::f64::consts::TAU);
    let index = (offset / step).round();
    if index < 0.0 || index >= scan.len() as f64 {
        return false;
    }
    // The beams an object of ~0.3 m at that distance would cover.
    let spread = ((0.3 / distance).atan() / step.abs()).ceil().max(1.0) as isize;
    let index = index as isize;
    (index - spread..=index + spread)
        .filter(|&i| i >= 0 && (i as usize) < scan.len())
        .all(|i| {
            scan.valid_range_m(i as usize)
                .is_none_or(|r| f64::from(r) > distance + margin)
                && scan.beam_status[i as usize] != agv_shared::msg::BeamStatus::Invalid as u8
        })
}

#[cfg(test)]
mod tests {
    use super::*;
    use agv_sim::raycast::Geometry;
    use agv_sim::scenario::Shape;

    #[test]
    fn defaults_are_the_thesis_figures() {
        let c = TrackerConfig::default();
        assert_eq!((c.gate, c.confirm_hits, c.confirm_window), (9.21, 3, 5));
        assert_eq!((c.delete_after_s, c.reacquire_m), (3.0, 0.8));
        assert_eq!((c.max_object_extent_m, c.moving_speed_mps), (1.2, 0.1));
        assert_eq!((c.classify_after_s, c.moving_distance_m), (0.5, 0.4));
        assert_eq!((c.occlusion_margin_m, c.seen_through_scans), (0.5, 2));
        assert_eq!(c.segment.lambda_rad, 10f64.to_radians());
        assert_eq!(c.kalman.accel_sigma, 0.5);
    }

    /// A 1081-beam scan ray-cast from a vehicle at the origin facing +x.
    fn scan_of(shapes: &[([f64; 2], Shape)], noise: &mut agv_shared::noise::Noise) -> ScanFrame {
        let g = Geometry {
            shapes: shapes.to_vec(),
            walls: None,
        };
        g.scan_from_origin(1081, 0.25, 20.0, 0.01, noise)
    }

    fn person(p: [f64; 2]) -> ([f64; 2], Shape) {
        (p, Shape::Disc { radius: 0.3 })
    }

    #[test]
    fn a_walking_person_is_tracked_within_5_cm_and_5_cm_per_s() {
        let mut noise = agv_shared::noise::Noise::new(3);
        let mut sut = Tracker::new(TrackerConfig::default());
        let mut out = TrackList::default();
        let (mut pos_se, mut vel_se, mut n) = (0.0, 0.0, 0.0);
        for k in 0..250 {
            let t = f64::from(k) * 0.04;
            // Across the path at 8 m, 0.3 m/s.
            let truth = [8.0, -1.5 + 0.3 * t];
            let scan = scan_of(&[person(truth)], &mut noise);
            sut.step(&scan, Pose::default(), t, &mut out);
            if t >= 1.0 {
                assert_eq!(out.count, 1, "one track at t = {t}");
                let tr = out.tracks[0];
                pos_se += (f64::from(tr.position_m[0]) - truth[0]).powi(2)
                    + (f64::from(tr.position_m[1]) - truth[1]).powi(2);
                vel_se += (f64::from(tr.velocity_mps[0])).powi(2)
                    + (f64::from(tr.velocity_mps[1]) - 0.3).powi(2);
                n += 1.0;
                // Moving once it has gone 0.4 m: 1.33 s at 0.3 m/s.
                if t >= 1.5 {
                    assert_eq!(tr.class, u8::from(TrackClass::Moving), "t = {t}");
                }
            }
        }
        let (pos_rmse, vel_rmse) = ((pos_se / n).sqrt(), (vel_se / n).sqrt());
        assert!(pos_rmse < 0.05, "position RMSE {pos_rmse}");
        assert!(vel_rmse < 0.05, "velocity RMSE {vel_rmse}");
    }

    #[test]
    fn a_person_leaving_the_field_of_view_keeps_its_velocity() {
        // The thesis' longitudinal case just after passing: the person
        // walks on beside and then behind the vehicle, out of the 270 deg
        // field of view. The visible part of its outline shrinks towards
        // the edge; fused, it would make the person seem to slow and veer.
        let mut noise = agv_shared::noise::Noise::new(8);
        let mut sut = Tracker::new(TrackerConfig::default());
        let mut out = TrackList::default();
        let mut worst: (f64, f64) = (0.0, 0.0);
        let mut followed_until = 0.0;
        for k in 0..300 {
            let t = f64::from(k) * 0.04;
            let truth = [1.0 - 0.3 * t, -1.6];
            let scan = scan_of(&[person(truth)], &mut noise);
            sut.step(&scan, Pose::default(), t, &mut out);
            if t < 1.5 {
                continue;
            }
            let Some(tr) = out.tracks().iter().find(|tr| tr.id == 1) else {
                break;
            };
            let position = (f64::from(tr.position_m[0]) - truth[0])
                .hypot(f64::from(tr.position_m[1]) - truth[1]);
            let velocity =
                (f64::from(tr.velocity_mps[0]) + 0.3).hypot(f64::from(tr.velocity_mps[1]));
            worst = (worst.0.max(position), worst.1.max(velocity));
            followed_until = t;
        }
        // The outline reaches the edge (bearing -135 deg) near t = 7 s and
        // is gone past it near t = 10.7 s.
        assert!(followed_until > 9.0, "followed until {followed_until} s");
        assert!(worst.0 < 0.08, "position off by {:.3} m", worst.0);
        assert!(worst.1 < 0.06, "velocity off by {:.3} m/s", worst.1);
    }

    #[test]
    fn two_people_crossing_keep_their_ids() {
        let mut noise = agv_shared::noise::Noise::new(5);
        let mut sut = Tracker::new(TrackerConfig::default());
        let mut out = TrackList::default();
        let mut ids: Option<(u32, u32)> = None;
        for k in 0..300 {
            let t = f64::from(k) * 0.04;
            // One walks +y, one walks -y, passing 1.2 m apart in x at t = 6 s.
            let a = [6.0, -1.8 + 0.3 * t];
            let b = [7.2, 1.8 - 0.3 * t];
            let scan = scan_of(&[person(a), person(b)], &mut noise);
            sut.step(&scan, Pose::default(), t, &mut out);
            if t < 1.0 {
                continue;
            }
            let tracks = out.tracks();
            let near = |p: [f64; 2]| {
                tracks
                    .iter()
                    .min_by(|x, y| {
                        let dx = f64::from(x.position_m[0]) - p[0];
                        let dy = f64::from(x.position_m[1]) - p[1];
                        let ex = f64::from(y.position_m[0]) - p[0];
                        let ey = f64::from(y.position_m[1]) - p[1];
                        dx.hypot(dy).total_cmp(&ex.hypot(ey))
                    })
                    .map(|x| x.id)
            };
            let now = (near(a).expect("a"), near(b).expect("b"));
            match ids {
                None => ids = Some(now),
                Some(first) => assert_eq!(now, first, "identity switch at t = {t}"),
            }
        }
    }

    #[test]
    fn a_small_static_box_is_static_and_nothing_is_tracked_where_there_is_nothing() {
        let mut noise = agv_shared::noise::Noise::new(9);
        let mut sut = Tracker::new(TrackerConfig::default());
        let mut out = TrackList::default();
        for k in 0..40 {
            let scan = scan_of(
                &[(
                    [5.0, 2.0],
                    Shape::Box {
                        size: [0.5, 0.5],
                        heading_rad: 0.3,
                    },
                )],
                &mut noise,
            );
            sut.step(&scan, Pose::default(), f64::from(k) * 0.04, &mut out);
        }
        assert_eq!(out.count, 1);
        assert_eq!(out.tracks[0].class, u8::from(TrackClass::Static));
        let mut empty = Tracker::new(TrackerConfig::default());
        for k in 0..40 {
            let scan = scan_of(&[], &mut noise);
            empty.step(&scan, Pose::default(), f64::from(k) * 0.04, &mut out);
        }
        assert_eq!(out.count, 0);
    }

    #[test]
    fn a_track_coasts_behind_an_occluder_but_not_in_plain_view() {
        let mut noise = agv_shared::noise::Noise::new(4);
        let wall = (
            [4.0, 3.0],
            Shape::Box {
                size: [0.2, 1.0],
                heading_rad: 0.0,
            },
        );
        let run = |hidden_by_wall: bool, noise: &mut agv_shared::noise::Noise| {
            let mut sut = Tracker::new(TrackerConfig::default());
            let mut out = TrackList::default();
            for k in 0..50 {
                let t = f64::from(k) * 0.04;
                let scan = scan_of(&[person([8.0, -1.0 + 0.3 * t]), wall], noise);
                sut.step(&scan, Pose::default(), t, &mut out);
            }
            // The person vanishes from the scan: walked behind the wall
            // (the wall is kept) or simply gone (the wall is in view, not
            // in the way).
            for k in 50..60 {
                let t = f64::from(k) * 0.04;
                let shapes = if hidden_by_wall {
                    vec![
                        wall,
                        (
                            [4.0, -0.2],
                            Shape::Box {
                                size: [0.2, 2.0],
                                heading_rad: 0.0,
                            },
                        ),
                    ]
                } else {
                    vec![wall]
                };
                let scan = scan_of(&shapes, noise);
                sut.step(&scan, Pose::default(), t, &mut out);
            }
            out.tracks()
                .iter()
                .any(|t| (f64::from(t.position_m[0]) - 8.0).abs() < 0.5)
        };
        assert!(run(true, &mut noise), "kept while occluded");
        assert!(!run(false, &mut noise), "deleted when seen through");
    }
}
