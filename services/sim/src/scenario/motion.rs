//! Where an obstacle is, and how fast it goes, at a given time.
use super::types::{Motion, Obstacle};

impl Obstacle {
    /// Whether it ever moves.
    pub fn is_moving(&self) -> bool {
        self.motion != Motion::Static
    }

    /// Position and velocity at time `t` (s).
    pub fn state_at(&self, t: f64) -> ([f64; 2], [f64; 2]) {
        match &self.motion {
            Motion::Static => (self.center, [0.0, 0.0]),
            Motion::Velocity {
                velocity,
                start_s,
                stop_s,
            } => {
                let moving = (t - start_s).clamp(0.0, stop_s - start_s);
                let v = if t > *start_s && t < *stop_s {
                    *velocity
                } else {
                    [0.0, 0.0]
                };
                (
                    [
                        self.center[0] + velocity[0] * moving,
                        self.center[1] + velocity[1] * moving,
                    ],
                    v,
                )
            }
            Motion::Path {
                points,
                speed,
                looped,
                start_s,
                stop_s,
            } => {
                let mut route = vec![self.center];
                route.extend(points.iter().copied());
                let walked = speed * (t - start_s).clamp(0.0, stop_s - start_s);
                let moving = t > *start_s && t < *stop_s;
                walk(&route, walked, *looped, *speed, moving)
            }
        }
    }
}

/// Position and velocity after `distance` along `route`.
fn walk(
    route: &[[f64; 2]],
    distance: f64,
    looped: bool,
    speed: f64,
    moving: bool,
) -> ([f64; 2], [f64; 2]) {
    let legs: Vec<(usize, f64)> = route
        .windows(2)
        .enumerate()
        .map(|(i, w)| (i, (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1])))
        .collect();
    let total: f64 = legs.iter().map(|l| l.1).sum();
    if total <= 0.0 {
        return (route[0], [0.0, 0.0]);
    }
    let (mut d, mut reverse) = (distance, false);
    if looped {
        let period = 2.0 * total;
        d = distance.rem_euclid(period);
        if d > total {
            d = period - d;
            reverse = true;
        }
    } else if d >= total {
        return (route[route.len() - 1], [0.0, 0.0]);
    }
    for (i, len) in legs {
        if d <= len || i == route.len() - 2 {
            let (a, b) = (route[i], route[i + 1]);
            let f = if len > 0.0 { (d / len).min(1.0) } else { 0.0 };
            let dir = if len > 0.0 {
                [(b[0] - a[0]) / len, (b[1] - a[1]) / len]
            } else {
                [0.0, 0.0]
            };
            let sign = if reverse { -1.0 } else { 1.0 };
            let v = if moving {
                [dir[0] * speed * sign, dir[1] * speed * sign]
            } else {
                [0.0, 0.0]
            };
            return ([a[0] + (b[0] - a[0]) * f, a[1] + (b[1] - a[1]) * f], v);
        }
        d -= len;
    }
    (route[route.len() - 1], [0.0, 0.0])
}
