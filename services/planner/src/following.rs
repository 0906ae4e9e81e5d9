//! Following in a passage: behind an obstacle going the same way where
//! there is no room to overtake (an aisle between racks, a corridor), the
//! vehicle keeps a gap that grows with speed (a constant time headway) and
//! so matches the obstacle's speed, instead of steering round it into the
//! racks or leaving the aisle. On open floor the thesis' policy steers
//! round a slow obstacle as before.
//!
//! The law is the constant time-headway one of adaptive cruise control:
//! v = (gap - gap_min) / headway, so at the leader's speed v the gap
//! settles at gap_min + headway * v, and a leader that stops brings the
//! vehicle to rest gap_min behind it.
use crate::collision::Footprint;
use crate::free_space::FreeSpace;
use crate::perception::MovingObstacle;
use agv_shared::geometry::Pose;
use core::f64::consts::FRAC_PI_2;

/// An obstacle whose velocity is within this angle's cosine of the
/// vehicle's way goes the same way (about 45 deg) ...
const SAME_WAY_COS: f64 = 0.7;
/// ... and one slower than this has stopped, which way its estimate points
/// is noise, m/s. Below the planner's mover threshold (0.08 m/s), so only a
/// leader that stopped is such (the planner keeps it a moving obstacle for
/// a while: the vehicle waits behind it), never a slow walker crossing.
const STOPPED_MPS: f64 = 0.07;

/// Following a leader.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Following {
    /// The speed that keeps the headway, m/s.
    pub speed: f64,
    /// The leader's track id.
    pub leader: u32,
}

/// How the vehicle follows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FollowConfig {
    /// Time headway, s (more than 0).
    pub headway_s: f64,
    /// Gap kept at standstill, bumper to obstacle, m.
    pub gap_m: f64,
    /// Narrower than this across is a passage, m.
    pub passage_width_m: f64,
    /// An obstacle this close to the vehicle's lane (beyond both half
    /// widths) is in it, m.
    pub lane_margin_m: f64,
}

/// The width of the free space across `heading` through the vehicle, wall
/// to wall, m; None when a side is outside the scanner's view.
pub fn width_across(free: &FreeSpace, heading: f64) -> Option<f64> {
    let (left, right) = (heading + FRAC_PI_2, heading - FRAC_PI_2);
    (free.known(left) && free.known(right))
        .then(|| free.free(left) + free.free(right) + 2.0 * free.radius())
}

/// The speed that keeps the headway behind the nearest obstacle ahead in
/// the vehicle's lane going the same way, when the vehicle is in a passage
/// along `heading`; None when there is no such obstacle or no passage.
pub fn following_speed(
    cfg: &FollowConfig,
    pose: Pose,
    footprint: Footprint,
    heading: f64,
    free: &FreeSpace,
    movers: &[MovingObstacle],
) -> Option<Following> {
    if !width_across(free, heading).is_some_and(|w| w < cfg.passage_width_m) {
        return None;
    }
    let (s, c) = heading.sin_cos();
    movers
        .iter()
        .filter_map(|m| {
            let d = [m.position[0] - pose.x, m.position[1] - pose.y];
            let along = d[0] * c + d[1] * s;
            let across = (d[1] * c - d[0] * s).abs();
            let speed = m.velocity[0].hypot(m.velocity[1]);
            let onwards = m.velocity[0] * c + m.velocity[1] * s;
            let in_lane = across < footprint.half_width + m.radius + cfg.lane_margin_m;
            let same_way = speed < STOPPED_MPS || onwards >= SAME_WAY_COS * speed;
            (along > 0.0 && in_lane && same_way).then(|| {
                let gap = along - footprint.half_length - m.radius - 2.0 * m.sigma;
                Following {
                    speed: ((gap - cfg.gap_m) / cfg.headway_s).max(0.0),
                    leader: m.id,
                }
            })
        })
        .min_by(|a, b| a.speed.total_cmp(&b.speed))
}

#[cfg(test)]
mod tests {
    use super::*;

    const AGV: Footprint = Footprint {
        half_length: 0.5,
        half_width: 0.3,
    };
    /// Free space between two walls at y = +-`half`.
    fn aisle(half: f64) -> FreeSpace {
        crate::free_space::between_walls([0.0, 0.0], -half, half)
    }

    const CFG: FollowConfig = FollowConfig {
        headway_s: 2.0,
        gap_m: 1.0,
        passage_width_m: 6.0,
        lane_margin_m: 0.5,
    };

    fn cart(x: f64, vx: f64) -> MovingObstacle {
        MovingObstacle {
            id: 7,
            position: [x, 0.0],
            velocity: [vx, 0.0],
            radius: 0.5,
            sigma: 0.0,
            velocity_sigma: 0.02,
        }
    }

    #[test]
    fn the_width_across_an_aisle_is_wall_to_wall() {
        let w = width_across(&aisle(1.5), 0.0).expect("both sides seen");
        assert!((w - 3.0).abs() < 0.05, "{w}");
    }

    #[test]
    fn in_an_aisle_the_gap_settles_at_the_headway_behind_a_slow_cart() {
        // Gap bumper to cart 1.0 + 2 s x 0.2 m/s = 1.4 m: the cart's speed.
        let at_headway = cart(0.5 + 0.5 + 1.4, 0.2);
        let v = following_speed(&CFG, Pose::default(), AGV, 0.0, &aisle(1.5), &[at_headway]);
        assert!((v.expect("following").speed - 0.2).abs() < 1e-9, "{v:?}");
        assert_eq!(v.map(|f| f.leader), Some(7));
        // Closer: slower; at the standstill gap: stopped.
        let close = cart(0.5 + 0.5 + 1.0, 0.2);
        let v = following_speed(&CFG, Pose::default(), AGV, 0.0, &aisle(1.5), &[close]);
        assert_eq!(v.map(|f| f.speed), Some(0.0));
        // A leader that has stopped is still followed: waited behind.
        let stopped = cart(0.5 + 0.5 + 2.0, 0.03);
        let v = following_speed(&CFG, Pose::default(), AGV, 0.0, &aisle(1.5), &[stopped]);
        assert!(v.is_some_and(|f| (f.speed - 0.5).abs() < 1e-9), "{v:?}");
    }

    #[test]
    fn open_floor_oncoming_and_beside_are_not_followed() {
        let ahead = cart(3.0, 0.2);
        let open = aisle(10.0);
        assert_eq!(
            following_speed(&CFG, Pose::default(), AGV, 0.0, &open, &[ahead]),
            None,
            "open floor: the policy steers round"
        );
        let narrow = aisle(1.5);
        let oncoming = cart(3.0, -0.2);
        assert_eq!(
            following_speed(&CFG, Pose::default(), AGV, 0.0, &narrow, &[oncoming]),
            None
        );
        let behind = cart(-3.0, 0.2);
        assert_eq!(
            following_speed(&CFG, Pose::default(), AGV, 0.0, &narrow, &[behind]),
            None
        );
        let beside = MovingObstacle {
            position: [3.0, 1.5],
            ..cart(3.0, 0.2)
        };
        assert_eq!(
            following_speed(&CFG, Pose::default(), AGV, 0.0, &narrow, &[beside]),
            None
        );
    }
}
