//! Collision prediction (thesis Eqs. 4.13-4.17, generalised): in the
//! vehicle's frame the obstacle moves with the relative velocity
//! V_OA = V_O - V_A (4.13); each of its characteristic points (the edges and
//! the point nearest the vehicle, Fig. 4.3) travels along a line (4.14)
//! that may cross the vehicle's footprint. The first crossing along any of
//! them gives l_min (4.15), the time to collision t_c = l_min / |V_OA|
//! (4.16), and where the vehicle will be then, P_c = V_A t_c (4.17). The
//! footprint is inflated by the track's position uncertainty and a margin;
//! the line-segment intersection handles the parallel case (Appendix A).

/// The vehicle's footprint, centred on the axle midpoint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Footprint {
    /// Half the length, m.
    pub half_length: f64,
    /// Half the width, m.
    pub half_width: f64,
}

/// A predicted collision.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Prediction {
    /// Time to collision, s (0: already touching).
    pub t_c: f64,
    /// Distance the obstacle travels relative to the vehicle before it, m.
    pub l_min: f64,
    /// Where the vehicle's axle midpoint will be, world frame, m.
    pub vehicle_at: [f64; 2],
    /// Which obstacle point meets the footprint first (index into the
    /// points given).
    pub point: usize,
}

/// Where the ray `p + s d` (s >= 0) first meets segment `a b`, as s.
/// Parallel rays meet only a collinear segment, at its nearer end.
pub fn ray_segment(p: [f64; 2], d: [f64; 2], a: [f64; 2], b: [f64; 2]) -> Option<f64> {
    let e = [b[0] - a[0], b[1] - a[1]];
    let denom = d[0] * e[1] - d[1] * e[0];
    let ap = [a[0] - p[0], a[1] - p[1]];
    if denom.abs() < 1e-12 {
        // Parallel: only a collinear segment can be hit.
        let cross = ap[0] * d[1] - ap[1] * d[0];
        if cross.abs() > 1e-9 {
            return None;
        }
        let dd = d[0] * d[0] + d[1] * d[1];
        if dd == 0.0 {
            return None;
        }
        let sa = (ap[0] * d[0] + ap[1] * d[1]) / dd;
        let sb = ((b[0] - p[0]) * d[0] + (b[1] - p[1]) * d[1]) / dd;
        let (lo, hi) = (sa.min(sb), sa.max(sb));
        return (hi >= 0.0).then_some(lo.max(0.0));
    }
    let s = (ap[0] * e[1] - ap[1] * e[0]) / denom;
    let u = (ap[0] * d[1] - ap[1] * d[0]) / denom;
    (s >= 0.0 && (0.0..=1.0).contains(&u)).then_some(s)
}

/// Predicts the first contact of an obstacle, given by `points` (world
/// frame) moving at `obstacle_velocity`, with the vehicle at `pose` (x, y,
/// heading) moving at `vehicle_velocity` (world frame), both assumed
/// constant. `inflation` widens the footprint on every side (position
/// uncertainty, safety margin). None when they never meet.
pub fn predict(
    pose: (f64, f64, f64),
    vehicle_velocity: [f64; 2],
    footprint: Footprint,
    points: &[[f64; 2]],
    obstacle_velocity: [f64; 2],
    inflation: f64,
) -> Option<Prediction> {
    let (x, y, heading) = pose;
    let (s, c) = heading.sin_cos();
    let to_vehicle = |p: [f64; 2]| {
        let (dx, dy) = (p[0] - x, p[1] - y);
        [c * dx + s * dy, -s * dx + c * dy]
    };
    let rel_world = [
        obstacle_velocity[0] - vehicle_velocity[0],
        obstacle_velocity[1] - vehicle_velocity[1],
    ];
    let rel = [
        c * rel_world[0] + s * rel_world[1],
        -s * rel_world[0] + c * rel_world[1],
    ];
    let speed = rel[0].hypot(rel[1]);
    let (hl, hw) = (
        footprint.half_length + inflation,
        footprint.half_width + inflation,
    );
    let corners = [[hl, hw], [-hl, hw], [-hl, -hw], [hl, -hw]];
    let mut best: Option<(f64, usize)> = None;
    for (k, p) in points.iter().enumerate() {
        let q = to_vehicle(*p);
        if q[0].abs() <= hl && q[1].abs() <= hw {
            best = Some((0.0, k));
            break;
        }
        if speed < 1e-9 {
            continue;
        }
        let dir = [rel[0] / speed, rel[1] / speed];
        for i in 0..4 {
            if let Some(l) = ray_segment(q, dir, corners[i], corners[(i + 1) % 4])
                && best.is_none_or(|(b, _)| l < b)
            {
                best = Some((l, k));
            }
        }
    }
    let (l_min, point) = best?;
    let t_c = if l_min == 0.0 { 0.0 } else { l_min / speed };
    Some(Prediction {
        t_c,
        l_min,
        vehicle_at: [x + vehicle_velocity[0] * t_c, y + vehicle_velocity[1] * t_c],
        point,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const AGV: Footprint = Footprint {
        half_length: 0.5,
        half_width: 0.3,
    };

    #[test]
    fn head_on_person_meets_the_front() {
        // Vehicle at the origin going +x at 0.25 m/s; a person 10 m ahead
        // walking towards it at 0.3 m/s: closing at 0.55 m/s over 9.5 m.
        let p = predict(
            (0.0, 0.0, 0.0),
            [0.25, 0.0],
            AGV,
            &[[10.0, 0.0]],
            [-0.3, 0.0],
            0.0,
        )
        .expect("collision");
        assert!((p.l_min - 9.5).abs() < 1e-9);
        assert!((p.t_c - 9.5 / 0.55).abs() < 1e-9);
        assert!((p.vehicle_at[0] - 0.25 * p.t_c).abs() < 1e-9);
    }

    #[test]
    fn a_crossing_person_is_hit_or_passes_ahead_depending_on_timing() {
        // Crossing at x = 5 m at 0.3 m/s from y = -3: the vehicle's front
        // reaches x = 5 in 18 s, the person y = 0 in 10 s and is gone by then.
        let ahead = predict(
            (0.0, 0.0, 0.0),
            [0.25, 0.0],
            AGV,
            &[[5.0, -3.0]],
            [0.0, 0.3],
            0.0,
        );
        assert_eq!(ahead, None);
        // Starting at y = -5.6 it reaches the path (17.7 s) as the front
        // does (18 s).
        let hit = predict(
            (0.0, 0.0, 0.0),
            [0.25, 0.0],
            AGV,
            &[[5.0, -5.6]],
            [0.0, 0.3],
            0.0,
        );
        assert!(hit.is_some_and(|p| p.t_c > 15.0 && p.t_c < 20.0), "{hit:?}");
    }

    #[test]
    fn parallel_and_inside_cases() {
        // Same direction, slower, straight ahead: caught up with.
        let p = predict(
            (0.0, 0.0, 0.0),
            [0.25, 0.0],
            AGV,
            &[[3.0, 0.0]],
            [0.1, 0.0],
            0.0,
        )
        .expect("catch up");
        assert!((p.t_c - 2.5 / 0.15).abs() < 1e-9);
        // Moving along a footprint edge's line: collinear hit at the corner.
        assert_eq!(
            ray_segment([2.0, 0.3], [-1.0, 0.0], [0.5, 0.3], [-0.5, 0.3]),
            Some(1.5)
        );
        // Parallel but off the line: no hit.
        assert_eq!(
            ray_segment([2.0, 0.4], [-1.0, 0.0], [0.5, 0.3], [-0.5, 0.3]),
            None
        );
        // Already inside (inflation reaches it): t_c = 0.
        let inside = predict(
            (0.0, 0.0, 0.0),
            [0.0, 0.0],
            AGV,
            &[[0.7, 0.0]],
            [0.0, 0.0],
            0.25,
        )
        .expect("inside");
        assert_eq!(inside.t_c, 0.0);
        // Nothing moves and nothing touches: no collision.
        assert_eq!(
            predict(
                (0.0, 0.0, 0.0),
                [0.0, 0.0],
                AGV,
                &[[3.0, 0.0]],
                [0.0, 0.0],
                0.0
            ),
            None
        );
    }

    #[test]
    fn the_vehicle_frame_follows_its_heading() {
        // Facing +y, a person 5 m "ahead" (at y = 5) standing still.
        let p = predict(
            (0.0, 0.0, core::f64::consts::FRAC_PI_2),
            [0.0, 0.25],
            AGV,
            &[[0.0, 5.0]],
            [0.0, 0.0],
            0.0,
        )
        .expect("collision");
        assert!((p.t_c - 4.5 / 0.25).abs() < 1e-9);
        assert!((p.vehicle_at[1] - 4.5).abs() < 1e-9);
    }
}
