//! `[tracker]`, `[tracker.segment]` and `[tracker.kalman]`: association,
//! confirmation, deletion and classification of tracks, the segmentation of
//! a scan into clusters, and the noise of each track's filter.
use super::check::Check;
use serde::{Deserialize, Serialize};

/// The tracker.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TrackerParams {
    /// A scan is placed with the fused pose nearest its stamp, at most this
    /// far from it, ms; without one it gives no tracks.
    pub pose_tolerance_ms: u64,
    /// Association gate, chi-square with 2 degrees of freedom (99 %: 9.21).
    pub gate: f64,
    /// Confirmed after this many hits ...
    pub confirm_hits: u32,
    /// ... in this many scans.
    pub confirm_window: u32,
    /// Deleted after this long without a hit, s: long enough to coast
    /// through one person passing behind another.
    pub delete_after_s: f64,
    /// Clusters wider than this are static geometry (walls, boxes), m.
    pub max_object_extent_m: f64,
    /// Moving when faster than this (and 3 sigma of the estimate), m/s.
    pub moving_speed_mps: f64,
    /// A track that missed the gate re-acquires a cluster this close, m.
    pub reacquire_m: f64,
    /// Classified (static or moving) only after this long confirmed, s.
    pub classify_after_s: f64,
    /// Moving only after its measured centre has moved this far, m.
    pub moving_distance_m: f64,
    /// A return nearer than the predicted position plus this hides it, m.
    pub occlusion_margin_m: f64,
    /// Deleted after this many scans saw through its predicted position.
    pub seen_through_scans: u32,
    /// Segmentation of a scan into clusters.
    pub segment: SegmentParams,
    /// Each track's filter.
    pub kalman: KalmanParams,
}

impl Default for TrackerParams {
    fn default() -> Self {
        Self {
            pose_tolerance_ms: 100,
            gate: 9.21,
            confirm_hits: 3,
            confirm_window: 5,
            delete_after_s: 3.0,
            max_object_extent_m: 1.2,
            moving_speed_mps: 0.1,
            reacquire_m: 0.8,
            classify_after_s: 0.5,
            moving_distance_m: 0.4,
            occlusion_margin_m: 0.5,
            seen_through_scans: 2,
            segment: SegmentParams::default(),
            kalman: KalmanParams::default(),
        }
    }
}

/// `[tracker.segment]`: the adaptive breakpoint (Borges & Aldon) and what
/// marks a cluster as a fragment or a cut outline.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SegmentParams {
    /// Worst acceptable incidence angle lambda, deg.
    pub lambda_deg: f64,
    /// Range noise 1-sigma, m.
    pub range_sigma_m: f64,
    /// Cap on the breakpoint distance, m: two people a metre apart at
    /// 15 m stay two.
    pub max_gap_m: f64,
    /// Fewest returns a cluster needs.
    pub min_points: u32,
    /// A cluster is attached (a fragment of a larger surface) when a
    /// neighbour is nearer than this many breakpoints.
    pub attach_factor: f64,
    /// A cluster is truncated when the return beyond an edge is nearer
    /// than the edge by more than this, m.
    pub occluded_by_m: f64,
}

impl Default for SegmentParams {
    fn default() -> Self {
        Self {
            lambda_deg: 10.0,
            range_sigma_m: 0.01,
            max_gap_m: 0.4,
            min_points: 3,
            attach_factor: 2.0,
            occluded_by_m: 0.2,
        }
    }
}

/// `[tracker.kalman]`: the constant-velocity filter of each track.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct KalmanParams {
    /// Acceleration noise 1-sigma, m/s^2 (a walking person: about 0.5-1).
    pub accel_sigma_mps2: f64,
    /// Measurement noise of a cluster centre, 1-sigma m.
    pub measurement_sigma_m: f64,
    /// How far the centre of a truncated cluster may be from the object's,
    /// 1-sigma m: about a person's size. Used to associate it, never fused.
    pub truncated_sigma_m: f64,
    /// Initial velocity uncertainty, 1-sigma m/s.
    pub initial_velocity_sigma_mps: f64,
}

impl Default for KalmanParams {
    fn default() -> Self {
        Self {
            accel_sigma_mps2: 0.5,
            measurement_sigma_m: 0.03,
            truncated_sigma_m: 0.3,
            initial_velocity_sigma_mps: 1.5,
        }
    }
}

impl TrackerParams {
    /// A checked range per key, the nested sections' included.
    pub(super) fn ranges(&self) -> Vec<Check> {
        let (s, k) = (&self.segment, &self.kalman);
        vec![
            (
                "tracker.pose_tolerance_ms",
                self.pose_tolerance_ms as f64,
                1.0,
                1000.0,
            ),
            ("tracker.gate", self.gate, 0.1, 1000.0),
            (
                "tracker.confirm_hits",
                f64::from(self.confirm_hits),
                1.0,
                31.0,
            ),
            // The hit history is the bits of a u32, shifted once a scan.
            (
                "tracker.confirm_window",
                f64::from(self.confirm_window),
                f64::from(self.confirm_hits.max(1)),
                31.0,
            ),
            ("tracker.delete_after_s", self.delete_after_s, 0.01, 60.0),
            (
                "tracker.max_object_extent_m",
                self.max_object_extent_m,
                0.01,
                100.0,
            ),
            ("tracker.moving_speed_mps", self.moving_speed_mps, 0.0, 10.0),
            ("tracker.reacquire_m", self.reacquire_m, 0.0, 10.0),
            ("tracker.classify_after_s", self.classify_after_s, 0.0, 60.0),
            (
                "tracker.moving_distance_m",
                self.moving_distance_m,
                0.0,
                100.0,
            ),
            (
                "tracker.occlusion_margin_m",
                self.occlusion_margin_m,
                0.0,
                10.0,
            ),
            (
                "tracker.seen_through_scans",
                f64::from(self.seen_through_scans),
                1.0,
                1000.0,
            ),
            // The breakpoint divides by sin(lambda - beam step).
            ("tracker.segment.lambda_deg", s.lambda_deg, 1.0, 89.0),
            ("tracker.segment.range_sigma_m", s.range_sigma_m, 0.0, 1.0),
            ("tracker.segment.max_gap_m", s.max_gap_m, 0.01, 10.0),
            (
                "tracker.segment.min_points",
                f64::from(s.min_points),
                1.0,
                1081.0,
            ),
            ("tracker.segment.attach_factor", s.attach_factor, 1.0, 10.0),
            ("tracker.segment.occluded_by_m", s.occluded_by_m, 0.0, 10.0),
            (
                "tracker.kalman.accel_sigma_mps2",
                k.accel_sigma_mps2,
                0.001,
                50.0,
            ),
            (
                "tracker.kalman.measurement_sigma_m",
                k.measurement_sigma_m,
                0.001,
                10.0,
            ),
            (
                "tracker.kalman.truncated_sigma_m",
                k.truncated_sigma_m,
                0.001,
                10.0,
            ),
            (
                "tracker.kalman.initial_velocity_sigma_mps",
                k.initial_velocity_sigma_mps,
                0.001,
                100.0,
            ),
        ]
    }
}
