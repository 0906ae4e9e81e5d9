//! Planar geometry shared by the services: one pose type (the planner's
//! `Pose`, the tracker's `segment::Pose` and the wheels' `Pose2` are this
//! one), one angle wrap (the planner's and nav200's), one point distance.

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
}
