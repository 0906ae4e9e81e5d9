//! Planar geometry shared by the services: one pose type (the planner's
//! `Pose`, the tracker's `segment::Pose` and the wheels' `Pose2` are this
//! one), one angle wrap (the planner's and nav200's), one point distance,
//! one frame along an axis (the planner's passages and yielding).

/// A planar pose in the world frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Pose {
    /// x, m.
    pub x: f64,
    /// y, m.
    pub y: f64,
    /// Heading from +x, counter-clockwise, rad (wrapped or not, as the
    /// producer says).
    pub heading: f64,
}

/// Wraps an angle to [-pi, pi): `(a + pi) mod 2 pi - pi`, so pi itself
/// maps to -pi. (`agv_wheels::kinematics::wrap_angle` wraps to (-pi, pi]
/// and rounds differently; it is kept separate.)
#[inline]
pub fn wrap_angle(a: f64) -> f64 {
    let w = (a + core::f64::consts::PI).rem_euclid(core::f64::consts::TAU);
    w - core::f64::consts::PI
}

/// Euclidean distance between two points.
#[inline]
pub fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// A frame along `axis` through `origin`, its sine and cosine taken once:
/// points in it as (along the axis, across it to the left).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    origin: [f64; 2],
    cos: f64,
    sin: f64,
}

impl Frame {
    /// The frame along `axis` (rad, world) through `origin`.
    pub fn new(origin: [f64; 2], axis: f64) -> Self {
        let (sin, cos) = axis.sin_cos();
        Self { origin, cos, sin }
    }

    /// `p` (world) in the frame: (along, across).
    #[inline]
    pub fn local(&self, p: [f64; 2]) -> (f64, f64) {
        let d = [p[0] - self.origin[0], p[1] - self.origin[1]];
        (
            d[0] * self.cos + d[1] * self.sin,
            d[1] * self.cos - d[0] * self.sin,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use core::f64::consts::{PI, TAU};

    #[test]
    fn wrap_is_half_open_at_minus_pi() {
        assert_eq!(wrap_angle(PI), -PI);
        assert_eq!(wrap_angle(-PI), -PI);
        assert!((wrap_angle(TAU + 0.2) - 0.2).abs() < 1e-12);
        assert!((wrap_angle(-0.1) + 0.1).abs() < 1e-12);
        assert_eq!(wrap_angle(0.0), 0.0);
    }

    #[test]
    fn dist_is_euclidean() {
        assert_eq!(dist([0.0, 0.0], [3.0, 4.0]), 5.0);
    }

    #[test]
    fn a_frame_gives_along_and_across_to_the_left() {
        let f = Frame::new([1.0, 1.0], PI / 2.0);
        let (along, across) = f.local([1.0, 3.0]);
        assert!((along - 2.0).abs() < 1e-12 && across.abs() < 1e-12);
        let (along, across) = f.local([0.0, 1.0]);
        assert!(
            along.abs() < 1e-12 && (across - 1.0).abs() < 1e-12,
            "x- is left of y+"
        );
    }
}
