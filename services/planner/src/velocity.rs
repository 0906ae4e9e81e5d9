//! The moving-obstacle policy: the thesis' choices (Ch. 4.4: pass ahead
//! when it is safe, otherwise slow down or stop and wait; steer around an
//! oncoming obstacle) made over a short horizon against every moving
//! obstacle at once, with the acceleration limit in the prediction
//! (docs/algorithms.md#velocity-policy: a path-velocity decomposition by sampling).
//!
//! Each candidate (heading, speed) is rolled out: the speed ramps at the
//! acceleration or braking limit, the heading turns at the turn-rate limit,
//! every obstacle moves at its estimated velocity. A candidate is safe when
//! the footprint keeps `margin_m` (plus 2 sigma of the track) from every
//! obstacle over the horizon, and when it can stop within the static free
//! distance. The order of preference is the thesis':
//! 1. the nominal heading at the nominal speed;
//! 2. faster on the nominal heading (pass ahead), only if it stays safe
//!    with the obstacle `pass_ahead_s` further along its way;
//! 3. slower on the nominal heading, down to stopping (wait), only where
//!    the obstacle will be out of the way: one that would still walk into
//!    the vehicle where the slower rollout ends is met later, not avoided;
//! 4. the nominal speed on a heading offset (steer around), the smallest
//!    offset first, on the side chosen last time (left the first time)
//!    unless the other side is safe with an offset `side_margin_rad`
//!    smaller: with a person walking straight at the vehicle both sides are
//!    nearly alike, and noise in the track must not decide the side.
//!
//! Nothing safe: stop.
//!
//! In a passage, behind an obstacle going the same way, the nominal speed
//! is first capped to keep a time headway behind it (following.rs), and
//! the vehicle does not speed up to pass ahead.
use crate::collision::Footprint;
use crate::following::{FollowConfig, following_speed};
use crate::free_space::FreeSpace;
use crate::perception::MovingObstacle;
use crate::yielding::{Where, YieldConfig, YieldStep, Yielding};
use agv_shared::geometry::{Pose, wrap_angle as wrap};

/// The policy's tuning.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PolicyConfig {
    /// Prediction horizon, s.
    pub horizon_s: f64,
    /// Rollout step, s.
    pub step_s: f64,
    /// Gap kept between footprint and obstacle, m.
    pub margin_m: f64,
    /// Passing ahead must stay safe with the obstacle this much further, s.
    pub pass_ahead_s: f64,
    /// Speed candidates are this far apart, m/s.
    pub speed_step_mps: f64,
    /// Heading offsets tried for steering around, rad, smallest first.
    /// Past 90 deg the vehicle turns away from the goal to dodge: a person
    /// walking at a vehicle too close to pass is evaded, not waited for.
    pub offsets_rad: [f64; 8],
    /// How much smaller the other side's offset must be to leave the
    /// preferred side, rad.
    pub side_margin_rad: f64,
    /// Acceleration limit, m/s^2.
    pub accel_mps2: f64,
    /// Braking deceleration, m/s^2.
    pub decel_mps2: f64,
    /// Turn-rate limit, rad/s.
    pub turn_rate_radps: f64,
    /// Highest speed allowed, m/s.
    pub max_speed_mps: f64,
    /// Stopping short of static geometry by this, m.
    pub static_margin_m: f64,
    /// Following in a passage.
    pub follow: FollowConfig,
    /// Standing aside in a passage.
    pub yielding: YieldConfig,
}

impl PolicyConfig {
    /// The policy a parameter file gives: `[planner.policy]`, the
    /// vehicle's acceleration, braking and turn-rate limits (`[vehicle]`),
    /// and `planner.max_speed_mps` at most the vehicle's top speed.
    pub fn from_params(params: &agv_shared::params::Params) -> Self {
        let (v, p) = (&params.vehicle, &params.planner.policy);
        Self {
            horizon_s: p.horizon_s,
            step_s: p.step_s,
            margin_m: p.margin_m,
            pass_ahead_s: p.pass_ahead_s,
            speed_step_mps: p.speed_step_mps,
            offsets_rad: p.offsets_deg.map(f64::to_radians),
            side_margin_rad: p.side_margin_deg.to_radians(),
            accel_mps2: v.max_accel_mps2,
            decel_mps2: v.stop_decel_mps2,
            turn_rate_radps: v.max_turn_rate_radps,
            max_speed_mps: params.planner.max_speed_mps.min(v.max_speed_mps),
            static_margin_m: p.static_margin_m,
            follow: FollowConfig {
                headway_s: p.headway_s,
                gap_m: p.follow_gap_m,
                passage_width_m: p.passage_width_m,
                lane_margin_m: p.margin_m,
            },
            yielding: YieldConfig {
                passage_width_m: p.passage_width_m,
                margin_m: p.yield_margin_m,
                wall_clear_m: p.static_margin_m,
                trigger_m: p.yield_distance_m,
                trigger_s: p.horizon_s,
                max_slant_rad: YIELD_SLANT_DEG.to_radians(),
                lookahead_m: YIELD_LOOKAHEAD_M,
                speed_mps: params.planner.cruise_mps.min(v.max_speed_mps),
            },
        }
    }
}

impl Default for PolicyConfig {
    /// The default parameter file's policy (the thesis vehicle's limits).
    fn default() -> Self {
        Self::from_params(&agv_shared::params::Params::default())
    }
}

/// What the policy chose.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Action {
    /// The nominal heading and speed: nothing in the way.
    Nominal,
    /// Faster, to pass ahead of an obstacle.
    PassAhead,
    /// Slower, to let an obstacle pass.
    SlowDown,
    /// At the speed that keeps the headway behind an obstacle going the
    /// same way in a passage.
    Follow,
    /// Stopped until an obstacle has passed.
    Wait,
    /// A heading offset around an obstacle.
    SteerAround,
    /// Moving aside from, or standing (speed 0) beside, the path of an
    /// obstacle coming head-on in a passage.
    Yield,
    /// Nothing is safe: stop.
    NoSafeOption,
}

/// The choice.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Choice {
    /// Heading, world, rad.
    pub heading: f64,
    /// Speed, m/s.
    pub speed: f64,
    /// Which rule chose it.
    pub action: Action,
    /// Time to the first predicted contact on the nominal candidate, s
    /// (None: none within the horizon).
    pub nominal_contact_s: Option<f64>,
    /// The track followed in a passage, if any (its speed capped this
    /// choice's).
    pub leader: Option<u32>,
}

/// The vehicle's state for the rollout.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Vehicle {
    /// Pose now.
    pub pose: Pose,
    /// Forward speed now, m/s.
    pub speed: f64,
    /// Footprint.
    pub footprint: Footprint,
}

/// Steepest slant towards the place beside an oncoming obstacle's path, deg.
const YIELD_SLANT_DEG: f64 = 60.0;
/// The slant aims this far ahead, m.
const YIELD_LOOKAHEAD_M: f64 = 0.5;
/// Moving aside stops (the vehicle stands, turned parallel) when the move
/// would come within the margin of an obstacle sooner than this, s.
const YIELD_CONTACT_S: f64 = 3.0;
/// Slower than this, moving aside is not worth it: stand, parallel, m/s.
const YIELD_CREEP_MPS: f64 = 0.02;

/// The policy, with its memory of the side it steered to and of whom it
/// stands aside for.
#[derive(Debug, Clone, Default)]
pub struct Policy {
    config: PolicyConfig,
    side: f64,
    yielding: Option<Yielding>,
}

impl Policy {
    /// A policy with `config`.
    pub fn new(config: PolicyConfig) -> Self {
        Self {
            config,
            side: 0.0,
            yielding: None,
        }
    }

    /// A new goal: the side steered to is forgotten; standing aside for
    /// someone goes on (a route's next node does not make them pass).
    pub fn new_goal(&mut self) {
        self.side = 0.0;
    }

    /// Whom the vehicle stands aside for (a track id), if anyone.
    pub fn yielding_to(&self) -> Option<u32> {
        self.yielding.as_ref().map(Yielding::obstacle)
    }

    /// The configuration.
    pub fn config(&self) -> &PolicyConfig {
        &self.config
    }

    /// Chooses heading and speed given the nominal ones (from tangent bug
    /// and the goal approach).
    pub fn choose(
        &mut self,
        vehicle: &Vehicle,
        nominal_heading: f64,
        nominal_speed: f64,
        free: &FreeSpace,
        movers: &[MovingObstacle],
    ) -> Choice {
        let cfg = self.config;
        let following = following_speed(
            &cfg.follow,
            vehicle.pose,
            vehicle.footprint,
            nominal_heading,
            free,
            movers,
        );
        // The leader is the leader whether or not its headway binds yet.
        let leader = following.map(|f| f.leader);
        let following = following.filter(|f| f.speed < nominal_speed);
        let nominal_speed = following.map_or(nominal_speed, |f| f.speed);
        let nominal_contact =
            self.first_contact(vehicle, nominal_heading, nominal_speed, movers, 0.0);
        let choice = |heading, speed, action| Choice {
            heading,
            speed,
            action,
            nominal_contact_s: nominal_contact,
            leader,
        };
        // 0. In a passage, someone head-on: stand aside.
        if let Some((heading, speed)) = self.stand_aside(
            vehicle,
            nominal_heading,
            nominal_speed,
            free,
            movers,
            Where::Passage,
        ) {
            return choice(heading, speed, Action::Yield);
        }
        let nominal_speed = nominal_speed.min(self.stoppable(free, nominal_heading));
        if movers.is_empty() || nominal_contact.is_none() {
            self.side = 0.0;
            let action = match following {
                Some(_) => Action::Follow,
                None => Action::Nominal,
            };
            return choice(nominal_heading, nominal_speed, action);
        }
        // 2. Pass ahead, unless following: never faster towards the leader.
        let top = match following {
            Some(_) => 0.0,
            None => cfg.max_speed_mps.min(self.stoppable(free, nominal_heading)),
        };
        let mut v = nominal_speed + cfg.speed_step_mps;
        while v <= top + 1e-9 {
            if self
                .first_contact(vehicle, nominal_heading, v, movers, cfg.pass_ahead_s)
                .is_none()
            {
                return choice(nominal_heading, v, Action::PassAhead);
            }
            v += cfg.speed_step_mps;
        }
        // 3. Slow down, down to waiting. Only an obstacle that will be out
        // of the way is waited for: one that would still walk into the
        // vehicle where the slower rollout ends (a person coming head-on)
        // is not avoided by slowing, only met later, closer, with less
        // room left to steer.
        let mut v = nominal_speed - cfg.speed_step_mps;
        while v > 1e-9 {
            if self
                .first_contact(vehicle, nominal_heading, v, movers, 0.0)
                .is_none()
                && !self.still_in_the_way(vehicle, nominal_heading, v, movers)
            {
                return choice(nominal_heading, v, Action::SlowDown);
            }
            v -= cfg.speed_step_mps;
        }
        if self
            .first_contact(vehicle, nominal_heading, 0.0, movers, 0.0)
            .is_none()
            && !self.still_in_the_way(vehicle, nominal_heading, 0.0, movers)
        {
            return choice(nominal_heading, 0.0, Action::Wait);
        }
        // 4. Steer around: the smallest safe offset on each side, the
        // preferred side unless the other is clearly better.
        let preferred = if self.side < 0.0 { -1.0 } else { 1.0 };
        let smallest_safe = |side: f64| {
            cfg.offsets_rad.iter().find_map(|offset| {
                let heading = wrap(nominal_heading + side * offset);
                let speed = nominal_speed.max(0.1).min(self.stoppable(free, heading));
                (speed > 0.0
                    && self
                        .first_contact(vehicle, heading, speed, movers, 0.0)
                        .is_none())
                .then_some((*offset, heading, speed))
            })
        };
        let side = match (smallest_safe(preferred), smallest_safe(-preferred)) {
            (Some(p), Some(o)) if o.0 + cfg.side_margin_rad < p.0 => Some((-preferred, o)),
            (Some(p), _) => Some((preferred, p)),
            (None, Some(o)) => Some((-preferred, o)),
            (None, None) => None,
        };
        if let Some((side, (_, heading, speed))) = side {
            self.side = side;
            return choice(heading, speed, Action::SteerAround);
        }
        // 5. Nothing of the thesis' is safe, and stopping here, in the way
        // of someone coming head-on (a person through a door at walking
        // pace: a probe had the vehicle stand turned across their way until
        // they walked into it), is not either. Stand aside as in a
        // passage, on open floor too, where the free space allows.
        if let Some((heading, speed)) = self.stand_aside(
            vehicle,
            nominal_heading,
            nominal_speed,
            free,
            movers,
            Where::Open,
        ) {
            return choice(heading, speed, Action::Yield);
        }
        choice(nominal_heading, 0.0, Action::NoSafeOption)
    }

    /// Goes on standing aside, or begins to for someone head-on in a
    /// passage: the heading and speed, None when not standing aside.
    fn stand_aside(
        &mut self,
        vehicle: &Vehicle,
        nominal_heading: f64,
        nominal_speed: f64,
        free: &FreeSpace,
        movers: &[MovingObstacle],
        place: Where,
    ) -> Option<(f64, f64)> {
        let cfg = self.config.yielding;
        let (pose, footprint) = (vehicle.pose, vehicle.footprint);
        let mut yielding = self.yielding.take().or_else(|| {
            Yielding::begin(
                place,
                &cfg,
                pose,
                vehicle.speed,
                footprint,
                nominal_heading,
                free,
                movers,
            )
        })?;
        let step = yielding.step(&cfg, pose, footprint, free, movers)?;
        let axis = yielding.axis();
        self.yielding = Some(yielding);
        Some(match step {
            YieldStep::Stand { heading } => (heading, 0.0),
            YieldStep::Move { heading, speed } => {
                // Forward, the way along the passage must stop in time; the
                // wall beside is kept off by the place itself (the slant
                // towards it would see the 0.8 m disc touch it first).
                // Capped first (a leader's headway, braking to arrive, an
                // edge's limit), so that too slow to move aside is standing
                // parallel, not turned towards the place at speed 0.
                let speed = speed
                    .min(nominal_speed)
                    .min(self.stoppable(free, axis))
                    .min(self.stoppable(free, heading));
                match self.first_contact(vehicle, heading, speed, movers, 0.0) {
                    // No time or room to get there: stand, parallel (it
                    // cannot back off: no rear protective field).
                    Some(t) if t < YIELD_CONTACT_S => (axis, 0.0),
                    _ if speed < YIELD_CREEP_MPS => (axis, 0.0),
                    _ => (heading, speed),
                }
            }
        })
    }

    /// The highest speed from which the vehicle stops within the free
    /// distance along `heading`.
    fn stoppable(&self, free: &FreeSpace, heading: f64) -> f64 {
        let room = (free.free(heading) - self.config.static_margin_m).max(0.0);
        (2.0 * self.config.decel_mps2 * room).sqrt()
    }

    /// Whether any obstacle, after the rollout of (heading, speed) over
    /// the horizon, would still come within the margin of the vehicle
    /// standing where the rollout ends, ever (constant velocity).
    fn still_in_the_way(
        &self,
        vehicle: &Vehicle,
        heading: f64,
        speed: f64,
        movers: &[MovingObstacle],
    ) -> bool {
        let mut end = vehicle.pose;
        self.rollout(vehicle, heading, speed, |_, pose| {
            end = pose;
            false
        });
        let horizon = self.config.horizon_s;
        movers.iter().any(|m| {
            let speed = m.velocity[0].hypot(m.velocity[1]);
            if speed < 1e-6 {
                return false;
            }
            let from = [
                m.position[0] + m.velocity[0] * horizon,
                m.position[1] + m.velocity[1] * horizon,
            ];
            // Closest approach of the centre to the vehicle's centre ...
            let d = [end.x - from[0], end.y - from[1]];
            let t = ((d[0] * m.velocity[0] + d[1] * m.velocity[1]) / (speed * speed)).max(0.0);
            let p = [from[0] + m.velocity[0] * t, from[1] + m.velocity[1] * t];
            // ... measured against the footprint there.
            gap(end, vehicle.footprint, p) - m.radius - 2.0 * m.sigma < self.config.margin_m
        })
    }

    /// The first time the rollout of (heading, speed) comes within the
    /// margin of any obstacle; each obstacle is also checked
    /// `sweep_s` further along its way.
    fn first_contact(
        &self,
        vehicle: &Vehicle,
        heading: f64,
        speed: f64,
        movers: &[MovingObstacle],
        sweep_s: f64,
    ) -> Option<f64> {
        // An obstacle already within the margin must not get closer.
        let limit = |m: &MovingObstacle| {
            let now = gap(vehicle.pose, vehicle.footprint, m.position) - m.radius - 2.0 * m.sigma;
            self.config.margin_m.min(now - 0.05).max(0.0)
        };
        let mut contact = None;
        self.rollout(vehicle, heading, speed, |t, pose| {
            let hit = movers.iter().any(|m| {
                // Uncertainty grows with the prediction time.
                let spread = m.radius + 2.0 * (m.sigma + m.velocity_sigma * t);
                let sweeps: &[f64] = if sweep_s == 0.0 {
                    &[0.0]
                } else {
                    &[0.0, 0.5, 1.0]
                };
                sweeps.iter().any(|sweep| {
                    let tt = t + sweep * sweep_s;
                    let p = [
                        m.position[0] + m.velocity[0] * tt,
                        m.position[1] + m.velocity[1] * tt,
                    ];
                    gap(pose, vehicle.footprint, p) - spread < limit(m)
                })
            });
            if hit {
                contact = Some(t);
            }
            hit
        });
        contact
    }

    /// Rolls (heading, speed) out over the horizon from the vehicle's
    /// state, the speed ramping at its limits and the heading turning at
    /// the turn rate, handing each step's time and pose to `visit` until
    /// it returns true.
    fn rollout(
        &self,
        vehicle: &Vehicle,
        heading: f64,
        speed: f64,
        mut visit: impl FnMut(f64, Pose) -> bool,
    ) {
        let cfg = &self.config;
        let steps = (cfg.horizon_s / cfg.step_s).ceil() as usize;
        let (mut x, mut y, mut th, mut v) = (
            vehicle.pose.x,
            vehicle.pose.y,
            vehicle.pose.heading,
            vehicle.speed,
        );
        let dt = cfg.step_s;
        for k in 0..=steps {
            if visit(k as f64 * dt, Pose { x, y, heading: th }) {
                return;
            }
            let dv = if speed > v {
                cfg.accel_mps2 * dt
            } else {
                cfg.decel_mps2 * dt
            };
            v = if (speed - v).abs() <= dv {
                speed
            } else {
                v + dv * (speed - v).signum()
            };
            let err = wrap(heading - th);
            th = wrap(th + err.clamp(-cfg.turn_rate_radps * dt, cfg.turn_rate_radps * dt));
            x += v * th.cos() * dt;
            y += v * th.sin() * dt;
        }
    }
}

/// Distance from point `p` to the footprint at `pose`, m (0 inside).
pub fn gap(pose: Pose, footprint: Footprint, p: [f64; 2]) -> f64 {
    let (s, c) = pose.heading.sin_cos();
    let (dx, dy) = (p[0] - pose.x, p[1] - pose.y);
    let (lx, ly) = (c * dx + s * dy, -s * dx + c * dy);
    let ex = (lx.abs() - footprint.half_length).max(0.0);
    let ey = (ly.abs() - footprint.half_width).max(0.0);
    ex.hypot(ey)
}

#[cfg(test)]
mod tests {
    use super::*;
    use core::f64::consts::PI;

    const AGV: Footprint = Footprint {
        half_length: 0.5,
        half_width: 0.3,
    };

    fn open() -> FreeSpace {
        let mut fs = FreeSpace::new(360);
        fs.compute([0.0, 0.0], &[], 0.8, 20.0, (-PI, PI));
        fs
    }

    fn vehicle(speed: f64) -> Vehicle {
        Vehicle {
            pose: Pose::default(),
            speed,
            footprint: AGV,
        }
    }

    fn person(position: [f64; 2], velocity: [f64; 2]) -> MovingObstacle {
        MovingObstacle {
            id: 1,
            position,
            velocity,
            radius: 0.3,
            sigma: 0.02,
            velocity_sigma: 0.02,
        }
    }

    #[test]
    fn nothing_in_the_way_keeps_the_nominal_command() {
        let mut p = Policy::new(PolicyConfig::default());
        let far = person([5.0, 8.0], [0.3, 0.0]);
        let c = p.choose(&vehicle(0.25), 0.0, 0.25, &open(), &[far]);
        assert_eq!(c.action, Action::Nominal);
        assert_eq!((c.heading, c.speed), (0.0, 0.25));
        assert_eq!(c.nominal_contact_s, None);
    }

    #[test]
    fn a_person_crossing_close_ahead_makes_the_vehicle_give_way() {
        // Crossing 2.5 m ahead now: no time to pass ahead, so slow or wait.
        let mut p = Policy::new(PolicyConfig::default());
        let crossing = person([2.5, -2.0], [0.0, 0.3]);
        let c = p.choose(&vehicle(0.25), 0.0, 0.25, &open(), &[crossing]);
        assert!(c.nominal_contact_s.is_some());
        assert!(matches!(c.action, Action::SlowDown | Action::Wait), "{c:?}");
        assert!(c.speed < 0.25);
    }

    #[test]
    fn a_person_crossing_late_is_passed_ahead_when_that_is_safe() {
        // Crossing just ahead of the vehicle's rear in 8 s at cruise; at
        // full speed the vehicle is well past by then.
        let mut p = Policy::new(PolicyConfig::default());
        let crossing = person([1.0, -3.5], [0.0, 0.3]);
        let c = p.choose(&vehicle(0.25), 0.0, 0.25, &open(), &[crossing]);
        assert_eq!(c.action, Action::PassAhead, "{c:?}");
        assert!(c.speed > 0.25);
    }

    #[test]
    fn an_oncoming_person_is_steered_around_not_waited_for() {
        let mut p = Policy::new(PolicyConfig::default());
        let oncoming = person([5.0, 0.0], [-0.3, 0.0]);
        let c = p.choose(&vehicle(0.25), 0.0, 0.25, &open(), &[oncoming]);
        assert_eq!(c.action, Action::SteerAround, "{c:?}");
        assert!(c.heading.abs() > 0.1 && c.speed > 0.0);
        // The same side next time.
        let again = p.choose(&vehicle(0.25), 0.0, 0.25, &open(), &[oncoming]);
        assert_eq!(again.heading.signum(), c.heading.signum());
    }

    #[test]
    fn an_oncoming_person_is_not_slowed_for_until_too_close_to_steer() {
        // 7 m ahead, coming head-on: slowing down would push the contact
        // past the horizon, the person would still walk into the vehicle.
        let mut p = Policy::new(PolicyConfig::default());
        let oncoming = person([7.0, 0.0], [-0.3, 0.0]);
        let c = p.choose(&vehicle(0.25), 0.0, 0.25, &open(), &[oncoming]);
        assert!(c.nominal_contact_s.is_some(), "{c:?}");
        assert_eq!(c.action, Action::SteerAround, "{c:?}");
        assert!((c.speed - 0.25).abs() < 1e-9, "{c:?}");
    }

    #[test]
    fn a_person_walking_at_a_vehicle_too_close_to_pass_is_dodged_by_turning_away() {
        let mut p = Policy::new(PolicyConfig::default());
        let oncoming = person([3.2, 0.0], [-0.3, 0.0]);
        let c = p.choose(&vehicle(0.0), 0.0, 0.25, &open(), &[oncoming]);
        assert_eq!(c.action, Action::SteerAround, "{c:?}");
        assert!(c.heading.abs() > core::f64::consts::FRAC_PI_2, "{c:?}");
    }

    #[test]
    fn two_people_are_reasoned_about_together() {
        // One oncoming from ahead-left, one from ahead-right: steering to
        // either side alone is not enough; the choice must be safe for both.
        let mut p = Policy::new(PolicyConfig::default());
        let a = person([6.0, 1.0], [-0.3, 0.0]);
        let b = person([6.0, -1.0], [-0.3, 0.0]);
        let c = p.choose(&vehicle(0.25), 0.0, 0.25, &open(), &[a, b]);
        let policy = Policy::new(PolicyConfig::default());
        if c.speed > 0.0 {
            assert!(
                policy
                    .first_contact(&vehicle(0.25), c.heading, c.speed, &[a, b], 0.0)
                    .is_none()
            );
        }
        assert_ne!(c.action, Action::Nominal);
    }

    #[test]
    fn in_an_aisle_a_slow_cart_ahead_is_followed_not_steered_round() {
        let mut p = Policy::new(PolicyConfig::default());
        let cart = MovingObstacle {
            radius: 0.5,
            ..person([2.5, 0.0], [0.18, 0.0])
        };
        let c = p.choose(
            &vehicle(0.25),
            0.0,
            0.25,
            &crate::free_space::between_walls([0.0, 0.0], -1.5, 1.5),
            &[cart],
        );
        assert_eq!(c.action, Action::Follow, "{c:?}");
        assert_eq!(c.heading, 0.0);
        assert!(c.speed < 0.25, "{c:?}");
        // The same cart on open floor: the thesis' policy.
        let c = p.choose(&vehicle(0.25), 0.0, 0.25, &open(), &[cart]);
        assert_ne!(c.action, Action::Follow, "{c:?}");
    }

    #[test]
    fn in_a_corridor_a_person_head_on_is_stood_aside_for_not_steered_round() {
        let mut p = Policy::new(PolicyConfig::default());
        let oncoming = person([6.0, 0.0], [-0.4, 0.0]);
        let c = p.choose(
            &vehicle(0.25),
            0.0,
            0.25,
            &crate::free_space::between_walls([0.0, 0.0], -2.0, 2.0),
            &[oncoming],
        );
        assert_eq!(c.action, Action::Yield, "{c:?}");
        assert!(c.heading < -0.3, "towards the right: {c:?}");
        assert_eq!(p.yielding_to(), Some(1));
        // Open floor: steered round, as the thesis does.
        let mut p = Policy::new(PolicyConfig::default());
        let c = p.choose(&vehicle(0.25), 0.0, 0.25, &open(), &[oncoming]);
        assert_eq!(c.action, Action::SteerAround, "{c:?}");
        assert_eq!(p.yielding_to(), None);
    }

    #[test]
    fn on_open_floor_someone_fast_head_on_is_stood_aside_for_when_nothing_else_is_safe() {
        // At 1.2 m/s from 8 m (a person through a door): nothing of the
        // thesis' policy is safe any more, and stopping here is in their way.
        let mut p = Policy::new(PolicyConfig::default());
        let fast = person([8.0, 0.1], [-1.2, 0.0]);
        let c = p.choose(&vehicle(0.25), 0.0, 0.25, &open(), &[fast]);
        assert_eq!(c.action, Action::Yield, "{c:?}");
        assert!(c.heading < -0.3 && c.speed > 0.0, "to the right: {c:?}");
        assert_eq!(p.yielding_to(), Some(1));
        // Not for the false tracks that flicker on a pallet's corner close
        // by, nor for someone slow: the thesis' policy as before.
        for near_or_slow in [
            person([4.0, 0.1], [-1.2, 0.0]),
            person([8.0, 0.1], [-0.4, 0.0]),
        ] {
            let mut p = Policy::new(PolicyConfig::default());
            let c = p.choose(&vehicle(0.25), 0.0, 0.25, &open(), &[near_or_slow]);
            assert_ne!(c.action, Action::Yield, "{near_or_slow:?}: {c:?}");
            assert_eq!(p.yielding_to(), None);
        }
    }

    #[test]
    fn static_geometry_caps_the_speed() {
        let mut p = Policy::new(PolicyConfig::default());
        let mut fs = FreeSpace::new(360);
        fs.compute([0.0, 0.0], &[[1.0, 0.0]], 0.8, 20.0, (-PI, PI));
        let c = p.choose(&vehicle(0.0), 0.0, 0.25, &fs, &[]);
        assert!(c.speed < 0.05, "{c:?}");
    }

    #[test]
    fn gap_is_zero_inside_and_euclidean_outside() {
        assert_eq!(gap(Pose::default(), AGV, [0.2, 0.1]), 0.0);
        assert!((gap(Pose::default(), AGV, [1.5, 0.0]) - 1.0).abs() < 1e-12);
        assert!((gap(Pose::default(), AGV, [1.5, 1.3]) - 2f64.sqrt()).abs() < 1e-12);
    }
}
