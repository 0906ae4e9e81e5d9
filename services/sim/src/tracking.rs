//! Tracking accuracy against the world's truth: position and velocity RMSE
//! over the moving obstacles (after each track's first second), identity
//! switches (the track following an obstacle changes id) and false tracks
//! (confirmed tracks far from every obstacle).
use crate::scenario::{Obstacle, Shape};
use agv_shared::msg::{TrackList, TrackState};
use serde::{Deserialize, Serialize};

/// A track farther than this from an obstacle's centre does not follow it, m.
pub const MATCH_DISTANCE_M: f64 = 1.0;
/// Tracks younger than this are not scored, s.
const SETTLE_S: f32 = 1.0;

/// The report's `"tracking"` object.
#[derive(Debug, Clone, Default, Serialize, Deserialize, PartialEq)]
pub struct TrackingReport {
    /// RMS position error over moving obstacles, m.
    pub position_rmse_m: Option<f64>,
    /// RMS velocity error over moving obstacles, m/s.
    pub velocity_rmse_mps: Option<f64>,
    /// Times the track following an obstacle changed id.
    pub id_switches: u32,
    /// Confirmed tracks farther than 1 m from every obstacle.
    pub false_tracks: u32,
    /// Scored samples.
    pub samples: u64,
}

/// Accumulates the metrics.
#[derive(Debug, Clone, Default)]
pub struct TrackingScore {
    pos_se: f64,
    vel_se: f64,
    n: u64,
    followed_by: Vec<Option<u32>>,
    switches: u32,
    false_ids: Vec<u32>,
}

fn surface_distance(o: &Obstacle, c: [f64; 2], p: [f64; 2]) -> f64 {
    let d = (p[0] - c[0]).hypot(p[1] - c[1]);
    match o.shape {
        Shape::Disc { radius } => (d - radius).max(0.0),
        Shape::Box { size, .. } => (d - size[0].hypot(size[1]) / 2.0).max(0.0),
    }
}

impl TrackingScore {
    /// Scores one track list against the obstacles at `t_s`.
    pub fn observe(&mut self, obstacles: &[Obstacle], tracks: &TrackList, t_s: f64) {
        if self.followed_by.len() != obstacles.len() {
            self.followed_by = vec![None; obstacles.len()];
        }
        let truth: Vec<([f64; 2], [f64; 2])> = obstacles.iter().map(|o| o.state_at(t_s)).collect();
        let confirmed =
            |s: u8| s == u8::from(TrackState::Confirmed) || s == u8::from(TrackState::Coasting);
        for (k, o) in obstacles.iter().enumerate() {
            if !o.is_moving() {
                continue;
            }
            let (p, v) = truth[k];
            let nearest = tracks
                .tracks()
                .iter()
                .filter(|t| confirmed(t.state))
                .map(|t| {
                    let d = (f64::from(t.position_m[0]) - p[0])
                        .hypot(f64::from(t.position_m[1]) - p[1]);
                    (d, t)
                })
                .filter(|(d, _)| *d <= MATCH_DISTANCE_M)
                .min_by(|a, b| a.0.total_cmp(&b.0));
            if let Some((d, t)) = nearest {
                if let Some(previous) = self.followed_by[k]
                    && previous != t.id
                {
                    self.switches += 1;
                }
                self.followed_by[k] = Some(t.id);
                if t.age_s >= SETTLE_S {
                    self.pos_se += d * d;
                    let dv = (f64::from(t.velocity_mps[0]) - v[0])
                        .hypot(f64::from(t.velocity_mps[1]) - v[1]);
                    self.vel_se += dv * dv;
                    self.n += 1;
                }
            }
        }
        for t in tracks.tracks().iter().filter(|t| confirmed(t.state)) {
            let p = [f64::from(t.position_m[0]), f64::from(t.position_m[1])];
            let near_any = obstacles
                .iter()
                .zip(&truth)
                .any(|(o, (c, _))| surface_distance(o, *c, p) <= MATCH_DISTANCE_M);
            if !near_any && !self.false_ids.contains(&t.id) {
                self.false_ids.push(t.id);
            }
        }
    }

    /// The metrics so far.
    pub fn report(&self) -> TrackingReport {
        let rms = |se: f64| (self.n > 0).then(|| (se / self.n as f64).sqrt());
        TrackingReport {
            position_rmse_m: rms(self.pos_se),
            velocity_rmse_mps: rms(self.vel_se),
            id_switches: self.switches,
            false_tracks: self.false_ids.len() as u32,
            samples: self.n,
        }
    }
}
