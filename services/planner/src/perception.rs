//! What the planner sees: the tracks it treats as moving obstacles, and the
//! scan as world points with those obstacles masked out, so that tangent
//! bug only ever reasons about static geometry (docs/algorithms.md#masking-moving-obstacles: a
//! walking person must not start boundary following "around a person").
use agv_shared::geometry::{Pose, dist};
use agv_shared::msg::{BeamStatus, ScanFrame, TrackClass, TrackList, TrackState};

/// A moving obstacle for the velocity policy.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MovingObstacle {
    /// Track id.
    pub id: u32,
    /// Estimated centre, world, m.
    pub position: [f64; 2],
    /// Estimated velocity, world, m/s.
    pub velocity: [f64; 2],
    /// Radius: half its extent, at least `min_radius`, m.
    pub radius: f64,
    /// 1-sigma of the position estimate (larger axis), m.
    pub sigma: f64,
    /// 1-sigma of the velocity estimate (larger axis), m/s.
    pub velocity_sigma: f64,
}

/// The confirmed (or coasting) tracks classified moving and faster than
/// `min_speed`: slower ones stay in the scan as static geometry, which is
/// also what a false track on the corner of a box looks like.
pub fn moving_obstacles(
    tracks: &TrackList,
    min_radius: f64,
    min_speed: f64,
    out: &mut Vec<MovingObstacle>,
) {
    out.clear();
    for t in tracks.tracks() {
        if TrackClass::try_from(t.class) != Ok(TrackClass::Moving) {
            continue;
        }
        match obstacle(t, min_radius) {
            Some(m) if m.velocity[0].hypot(m.velocity[1]) >= f64::from(min_speed as f32) => {
                out.push(m);
            }
            _ => {}
        }
    }
}

/// Track `id` of the list as an obstacle, whatever its class and speed,
/// when it is confirmed (or coasting) and finite: a leader that stopped.
pub fn tracked_obstacle(tracks: &TrackList, id: u32, min_radius: f64) -> Option<MovingObstacle> {
    tracks
        .tracks()
        .iter()
        .find(|t| t.id == id)
        .and_then(|t| obstacle(t, min_radius))
}

/// A confirmed (or coasting) track with finite estimates as an obstacle.
fn obstacle(t: &agv_shared::msg::Track, min_radius: f64) -> Option<MovingObstacle> {
    let state = TrackState::try_from(t.state);
    if !matches!(state, Ok(TrackState::Confirmed | TrackState::Coasting)) {
        return None;
    }
    let values = [
        t.position_m[0],
        t.position_m[1],
        t.velocity_mps[0],
        t.velocity_mps[1],
    ];
    if values.iter().any(|v| !v.is_finite()) {
        return None;
    }
    // Covariance over [x, vx, y, vy], row-major.
    let c = |i: usize| f64::from(t.covariance[i * 4 + i]).max(0.0);
    let extent = f64::from(t.extent_m[0].max(t.extent_m[1]));
    Some(MovingObstacle {
        id: t.id,
        position: [f64::from(values[0]), f64::from(values[1])],
        velocity: [f64::from(values[2]), f64::from(values[3])],
        radius: if extent.is_finite() {
            (extent / 2.0).max(min_radius)
        } else {
            min_radius
        },
        sigma: c(0).max(c(2)).sqrt(),
        velocity_sigma: c(1).max(c(3)).sqrt(),
    })
}

/// The scan's valid returns within `range_m`, in the world frame, in beam
/// order, without the ones within `mask_margin_m` of a moving obstacle.
pub fn static_points(
    scan: &ScanFrame,
    pose: Pose,
    range_m: f64,
    movers: &[MovingObstacle],
    mask_margin_m: f64,
    out: &mut Vec<[f64; 2]>,
) {
    out.clear();
    let (s, c) = pose.heading.sin_cos();
    let (mx, my) = (f64::from(scan.mount_x_m), f64::from(scan.mount_y_m));
    for i in 0..scan.len() {
        if scan.beam_status[i] != u8::from(BeamStatus::Valid) {
            continue;
        }
        let r = f64::from(scan.ranges_m[i]);
        if !r.is_finite() || r <= 0.0 || r > range_m {
            continue;
        }
        let a = f64::from(scan.angle_rad(i));
        let (lx, ly) = (mx + r * a.cos(), my + r * a.sin());
        let p = [pose.x + c * lx - s * ly, pose.y + s * lx + c * ly];
        let masked = movers
            .iter()
            .any(|m| dist(p, m.position) < m.radius + 2.0 * m.sigma + mask_margin_m);
        if !masked {
            out.push(p);
        }
    }
}

/// The scanner's field of view as world headings (from, to), rad: the
/// headings the scan says anything about.
pub fn field_of_view(scan: &ScanFrame, pose: Pose) -> (f64, f64) {
    let first = f64::from(scan.start_angle_rad);
    let last = f64::from(scan.angle_rad(scan.len().saturating_sub(1)));
    (
        pose.heading + first.min(last),
        pose.heading + first.max(last),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use agv_shared::msg::Track;

    fn scan_with(ranges: &[(usize, f32)]) -> ScanFrame {
        let mut scan = ScanFrame {
            start_angle_rad: -135f32.to_radians(),
            angle_step_rad: 0.5f32.to_radians(),
            count: 541,
            ..ScanFrame::default()
        };
        for i in 0..541 {
            scan.beam_status[i] = BeamStatus::NoEcho.into();
        }
        for &(i, r) in ranges {
            scan.ranges_m[i] = r;
            scan.beam_status[i] = BeamStatus::Valid.into();
        }
        scan
    }

    #[test]
    fn points_land_in_the_world_and_movers_are_masked() {
        // Beam 270 looks straight ahead; beam 450 at +90 deg (left).
        let scan = scan_with(&[(270, 5.0), (450, 2.0), (100, f32::NAN)]);
        let pose = Pose {
            x: 1.0,
            y: 2.0,
            heading: core::f64::consts::FRAC_PI_2,
        };
        let mut out = Vec::new();
        static_points(&scan, pose, 20.0, &[], 0.2, &mut out);
        assert_eq!(out.len(), 2);
        assert!((out[0][0] - 1.0).abs() < 1e-5 && (out[0][1] - 7.0).abs() < 1e-5);
        assert!((out[1][0] + 1.0).abs() < 1e-5 && (out[1][1] - 2.0).abs() < 1e-5);
        let person = MovingObstacle {
            id: 1,
            position: [1.0, 7.1],
            velocity: [0.3, 0.0],
            radius: 0.3,
            sigma: 0.02,
            velocity_sigma: 0.05,
        };
        static_points(&scan, pose, 20.0, &[person], 0.2, &mut out);
        assert_eq!(out.len(), 1, "the return on the person is masked");
        static_points(&scan, pose, 3.0, &[], 0.2, &mut out);
        assert_eq!(out.len(), 1, "beyond the planning range is ignored");
    }

    #[test]
    fn only_confirmed_moving_tracks_with_finite_values_are_movers() {
        let mut list = TrackList::default();
        let track = |id, state: TrackState, class: TrackClass, x: f32| Track {
            id,
            state: state.into(),
            class: class.into(),
            position_m: [x, 0.0],
            velocity_mps: [0.3, 0.0],
            extent_m: [0.8, 0.4],
            ..Track::default()
        };
        list.tracks[0] = track(1, TrackState::Confirmed, TrackClass::Moving, 1.0);
        list.tracks[1] = track(2, TrackState::Tentative, TrackClass::Moving, 2.0);
        list.tracks[2] = track(3, TrackState::Confirmed, TrackClass::Static, 3.0);
        list.tracks[3] = track(4, TrackState::Coasting, TrackClass::Moving, f32::NAN);
        list.tracks[4] = track(5, TrackState::Coasting, TrackClass::Moving, 5.0);
        list.tracks[5] = Track {
            velocity_mps: [0.1, 0.0],
            ..track(6, TrackState::Confirmed, TrackClass::Moving, 6.0)
        };
        list.count = 6;
        let mut out = Vec::new();
        moving_obstacles(&list, 0.25, 0.15, &mut out);
        let ids: Vec<u32> = out.iter().map(|m| m.id).collect();
        assert_eq!(ids, [1, 5]);
        assert!((out[0].radius - 0.4).abs() < 1e-6);
    }
}
