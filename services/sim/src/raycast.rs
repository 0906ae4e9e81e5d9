//! Ray casting against the world's geometry: discs, oriented boxes and the
//! bounding walls. Returns the distance to the first hit.
use crate::scenario::{Obstacle, Shape};
use agv_shared::msg::{BeamStatus, SCAN_CAPACITY, ScanFrame};
use agv_shared::noise::Noise;

/// Distance along the ray from `origin` in direction `angle` (rad) to a
/// disc at `center`, if it is hit ahead.
fn ray_disc(origin: [f64; 2], dir: [f64; 2], center: [f64; 2], radius: f64) -> Option<f64> {
    let m = [origin[0] - center[0], origin[1] - center[1]];
    let b = m[0] * dir[0] + m[1] * dir[1];
    let c = m[0] * m[0] + m[1] * m[1] - radius * radius;
    if c > 0.0 && b > 0.0 {
        return None;
    }
    let disc = b * b - c;
    if disc < 0.0 {
        return None;
    }
    let t = -b - disc.sqrt();
    Some(t.max(0.0))
}

/// The slab method in the box's own frame.
fn ray_box(
    origin: [f64; 2],
    dir: [f64; 2],
    center: [f64; 2],
    size: [f64; 2],
    heading: f64,
) -> Option<f64> {
    let (s, c) = heading.sin_cos();
    let rel = [origin[0] - center[0], origin[1] - center[1]];
    let o = [c * rel[0] + s * rel[1], -s * rel[0] + c * rel[1]];
    let d = [c * dir[0] + s * dir[1], -s * dir[0] + c * dir[1]];
    let half = [size[0] / 2.0, size[1] / 2.0];
    let (mut t_min, mut t_max) = (f64::NEG_INFINITY, f64::INFINITY);
    for k in 0..2 {
        if d[k].abs() < 1e-12 {
            if o[k].abs() > half[k] {
                return None;
            }
        } else {
            let t1 = (-half[k] - o[k]) / d[k];
            let t2 = (half[k] - o[k]) / d[k];
            t_min = t_min.max(t1.min(t2));
            t_max = t_max.min(t1.max(t2));
        }
    }
    if t_max < t_min.max(0.0) {
        return None;
    }
    Some(t_min.max(0.0))
}

/// Distance from inside the bounds to the wall the ray leaves through.
fn ray_walls(origin: [f64; 2], dir: [f64; 2], bounds: [f64; 4]) -> Option<f64> {
    let mut t = f64::INFINITY;
    for (k, (lo, hi)) in [(bounds[0], bounds[2]), (bounds[1], bounds[3])]
        .into_iter()
        .enumerate()
    {
        if dir[k] > 1e-12 {
            t = t.min((hi - origin[k]) / dir[k]);
        } else if dir[k] < -1e-12 {
            t = t.min((lo - origin[k]) / dir[k]);
        }
    }
    (t.is_finite() && t >= 0.0).then_some(t)
}

/// The world as one ray caster sees it at one instant.
#[derive(Debug, Clone)]
pub struct Geometry {
    /// Obstacles with their positions at this instant.
    pub shapes: Vec<([f64; 2], Shape)>,
    /// Walls, when the scenario has them.
    pub walls: Option<[f64; 4]>,
}

impl Geometry {
    /// The obstacles of a scenario at time `t_s`.
    pub fn at(obstacles: &[Obstacle], walls: Option<[f64; 4]>, t_s: f64) -> Self {
        Self {
            shapes: obstacles
                .iter()
                .map(|o| (o.state_at(t_s).0, o.shape))
                .collect(),
            walls,
        }
    }

    /// First hit along the ray, m.
    pub fn cast(&self, origin: [f64; 2], angle: f64) -> Option<f64> {
        let dir = [angle.cos(), angle.sin()];
        let mut best: Option<f64> = self.walls.and_then(|b| ray_walls(origin, dir, b));
        for (center, shape) in &self.shapes {
            let hit = match *shape {
                Shape::Disc { radius } => ray_disc(origin, dir, *center, radius),
                Shape::Box { size, heading_rad } => {
                    ray_box(origin, dir, *center, size, heading_rad)
                }
            };
            if let Some(t) = hit {
                best = Some(best.map_or(t, |b: f64| b.min(t)));
            }
        }
        best
    }
}

impl Geometry {
    /// A scan taken at the origin facing +x (vehicle and world frame are
    /// the same): `count` beams from -135 deg, `step_deg` apart, returns
    /// nearer than `max_range_m` with 1-sigma `noise_m`, the rest no-echo.
    /// For the tests and benchmarks of scan consumers.
    pub fn scan_from_origin(
        &self,
        count: usize,
        step_deg: f32,
        max_range_m: f64,
        noise_m: f64,
        noise: &mut Noise,
    ) -> ScanFrame {
        let count = count.min(SCAN_CAPACITY);
        let mut s = ScanFrame {
            start_angle_rad: -135f32.to_radians(),
            angle_step_rad: step_deg.to_radians(),
            count: count as u32,
            ..ScanFrame::default()
        };
        for i in 0..count {
            match self
                .cast([0.0, 0.0], f64::from(s.angle_rad(i)))
                .filter(|r| *r < max_range_m)
            {
                Some(r) => {
                    s.ranges_m[i] = (r + noise.gaussian(noise_m)) as f32;
                    s.beam_status[i] = BeamStatus::Valid.into();
                }
                None => s.beam_status[i] = BeamStatus::NoEcho.into(),
            }
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rays_hit_discs_boxes_and_walls_at_the_right_distance() {
        let g = Geometry {
            shapes: vec![
                ([5.0, 0.0], Shape::Disc { radius: 0.5 }),
                (
                    [0.0, 4.0],
                    Shape::Box {
                        size: [2.0, 2.0],
                        heading_rad: 0.0,
                    },
                ),
                (
                    [-6.0, 0.0],
                    Shape::Box {
                        size: [2.0, 2.0],
                        heading_rad: core::f64::consts::FRAC_PI_4,
                    },
                ),
            ],
            walls: Some([-10.0, -10.0, 10.0, 10.0]),
        };
        let close = |a: Option<f64>, b: f64| a.is_some_and(|a| (a - b).abs() < 1e-9);
        assert!(close(g.cast([0.0, 0.0], 0.0), 4.5));
        assert!(close(g.cast([0.0, 0.0], core::f64::consts::FRAC_PI_2), 3.0));
        // The rotated box's corner points at the origin: 6 - sqrt(2).
        assert!(close(
            g.cast([0.0, 0.0], core::f64::consts::PI),
            6.0 - 2f64.sqrt()
        ));
        assert!(close(
            g.cast([0.0, 0.0], -core::f64::consts::FRAC_PI_2),
            10.0
        ));
        let open = Geometry {
            shapes: vec![],
            walls: None,
        };
        assert_eq!(open.cast([0.0, 0.0], 1.0), None);
    }
}
