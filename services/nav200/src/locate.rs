//! How the emulated NAV-200 finds itself: it measures the bearing of every
//! reflector within range (1.2-28.5 m) relative to its heading, with noise,
//! and solves for (x, y, heading) by least squares over all of them
//! (Gauss-Newton, multi-start for the first fix, then from the last fix).
//! Fewer than three reflectors: no position, as the device reports it.
use agv_shared::geometry::wrap_angle as wrap;

/// Closest reflector the device uses, m.
pub const MIN_RANGE_M: f64 = 1.2;
/// Farthest, m.
pub const MAX_RANGE_M: f64 = 28.5;

/// A solved pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fix {
    /// x, m.
    pub x: f64,
    /// y, m.
    pub y: f64,
    /// Heading, rad.
    pub heading: f64,
    /// RMS bearing residual, rad.
    pub residual_rad: f64,
    /// Reflectors used.
    pub used: usize,
}

/// The reflectors visible from `pose` (x, y) and their relative bearings.
pub fn measure(
    reflectors: &[(f64, f64)],
    x: f64,
    y: f64,
    heading: f64,
    mut noise: impl FnMut() -> f64,
) -> Vec<((f64, f64), f64)> {
    reflectors
        .iter()
        .filter_map(|&(rx, ry)| {
            let range = (rx - x).hypot(ry - y);
            (MIN_RANGE_M..=MAX_RANGE_M)
                .contains(&range)
                .then(|| ((rx, ry), wrap((ry - y).atan2(rx - x) - heading + noise())))
        })
        .collect()
}

fn cost(obs: &[((f64, f64), f64)], p: [f64; 3]) -> f64 {
    obs.iter()
        .map(|&((rx, ry), b)| wrap((ry - p[1]).atan2(rx - p[0]) - p[2] - b).powi(2))
        .sum()
}

fn gauss_newton(obs: &[((f64, f64), f64)], mut p: [f64; 3]) -> [f64; 3] {
    for _ in 0..30 {
        // Normal equations J'J dp = -J'r for the 3 parameters.
        let mut jtj = [[0.0f64; 3]; 3];
        let mut jtr = [0.0f64; 3];
        for &((rx, ry), b) in obs {
            let dx = rx - p[0];
            let dy = ry - p[1];
            let q = dx * dx + dy * dy;
            let r = wrap(dy.atan2(dx) - p[2] - b);
            let j = [dy / q, -dx / q, -1.0];
            for a in 0..3 {
                jtr[a] += j[a] * r;
                for c in 0..3 {
                    jtj[a][c] += j[a] * j[c];
                }
            }
        }
        let Some(dp) = solve3(jtj, [-jtr[0], -jtr[1], -jtr[2]]) else {
            break;
        };
        p = [p[0] + dp[0], p[1] + dp[1], wrap(p[2] + dp[2])];
        if dp.iter().map(|d| d.abs()).sum::<f64>() < 1e-10 {
            break;
        }
    }
    p
}

fn solve3(a: [[f64; 3]; 3], b: [f64; 3]) -> Option<[f64; 3]> {
    let det = |m: [[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d = det(a);
    if d.abs() < 1e-18 {
        return None;
    }
    let mut out = [0.0; 3];
    for (i, slot) in out.iter_mut().enumerate() {
        let mut m = a;
        for row in 0..3 {
            m[row][i] = b[row];
        }
        *slot = det(m) / d;
    }
    Some(out)
}

/// Solves for the pose from `obs`; `guess` is the last fix if any.
pub fn solve(obs: &[((f64, f64), f64)], guess: Option<[f64; 3]>) -> Option<Fix> {
    if obs.len() < 3 {
        return None;
    }
    let starts: Vec<[f64; 3]> = match guess {
        Some(g) => vec![g],
        None => {
            let (cx, cy) = obs
                .iter()
                .fold((0.0, 0.0), |(a, b), &((x, y), _)| (a + x, b + y));
            let (cx, cy) = (cx / obs.len() as f64, cy / obs.len() as f64);
            let mut s = Vec::new();
            for dx in [-10.0, -5.0, 0.0, 5.0, 10.0] {
                for dy in [-10.0, -5.0, 0.0, 5.0, 10.0] {
                    for k in 0..8 {
                        s.push([
                            cx + dx,
                            cy + dy,
                            wrap(f64::from(k) * core::f64::consts::FRAC_PI_4),
                        ]);
                    }
                }
            }
            s
        }
    };
    let best = starts
        .into_iter()
        .map(|s| gauss_newton(obs, s))
        .min_by(|a, b| cost(obs, *a).total_cmp(&cost(obs, *b)))?;
    let residual = (cost(obs, best) / obs.len() as f64).sqrt();
    Some(Fix {
        x: best[0],
        y: best[1],
        heading: best[2],
        residual_rad: residual,
        used: obs.len(),
    })
}

/// Device quality 0..=100 from the residual and the reflector count.
pub fn quality(fix: &Fix) -> u8 {
    let geometry = (fix.used as f64 / 6.0).min(1.0);
    let fit = (1.0 - fix.residual_rad / 0.01).clamp(0.0, 1.0);
    (100.0 * (0.5 * geometry + 0.5 * fit)).round() as u8
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ring() -> Vec<(f64, f64)> {
        (0..12)
            .map(|k| {
                let a = f64::from(k) * core::f64::consts::TAU / 12.0;
                (15.0 * a.cos(), 15.0 * a.sin())
            })
            .collect()
    }

    #[test]
    fn noiseless_bearings_give_the_exact_pose_without_a_guess() {
        let truth = (3.0, -2.0, 2.5);
        let obs = measure(&ring(), truth.0, truth.1, truth.2, || 0.0);
        let fix = solve(&obs, None).expect("fix");
        assert!(
            (fix.x - truth.0).abs() < 1e-6 && (fix.y - truth.1).abs() < 1e-6,
            "{fix:?}"
        );
        assert!(wrap(fix.heading - truth.2).abs() < 1e-6);
        assert_eq!(quality(&fix), 100);
    }

    #[test]
    fn noisy_bearings_stay_within_centimetres() {
        let mut n = agv_noise();
        let obs = measure(&ring(), -4.0, 6.0, -1.0, || n.gaussian(0.1f64.to_radians()));
        let fix = solve(&obs, None).expect("fix");
        assert!((fix.x + 4.0).hypot(fix.y - 6.0) < 0.03, "{fix:?}");
        assert!(wrap(fix.heading + 1.0).abs() < 0.5f64.to_radians());
    }

    #[test]
    fn two_reflectors_are_not_enough() {
        let obs = measure(&[(5.0, 0.0), (0.0, 5.0)], 0.0, 0.0, 0.0, || 0.0);
        assert_eq!(solve(&obs, None), None);
        let far = measure(
            &[(100.0, 0.0), (0.0, 100.0), (0.5, 0.0)],
            0.0,
            0.0,
            0.0,
            || 0.0,
        );
        assert!(far.is_empty(), "out of range and too close are not seen");
    }

    // A tiny local generator so the crate does not need agv-shared.
    struct Lcg(u64);
    impl Lcg {
        fn gaussian(&mut self, sigma: f64) -> f64 {
            let mut u = || {
                self.0 = self
                    .0
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                ((self.0 >> 11) as f64 / (1u64 << 53) as f64).max(1e-300)
            };
            let (a, b) = (u(), u());
            (-2.0 * a.ln()).sqrt() * (core::f64::consts::TAU * b).cos() * sigma
        }
    }
    fn agv_noise() -> Lcg {
        Lcg(42)
    }
}
