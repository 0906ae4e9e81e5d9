//! Pose fusion (the thesis' future work): an EKF on (x, y, heading) that
//! predicts with wheel odometry every control period and corrects with
//! NAV-200 fixes when they arrive. Fixes come late (the device measures,
//! then the driver polls and publishes) and can come out of order, so the
//! filter keeps a fixed ring of its recent states: a fix is applied at the
//! state nearest its stamp and the odometry since then is replayed.
//! Fixed capacity, no allocation.
use nalgebra::{Matrix3, Vector3};

/// Odometry steps kept for late fixes (0.5 s at 1 kHz).
pub const HISTORY: usize = 512;

/// Noise settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FusionConfig {
    /// Odometry position noise: 1-sigma after 1 m travelled, m (variance
    /// grows with distance, a random walk).
    pub odo_sigma_m_per_m: f64,
    /// Odometry heading noise: 1-sigma after turning 1 rad, rad.
    pub odo_sigma_rad_per_rad: f64,
    /// Heading noise from travel (wheel radius errors): 1-sigma after 1 m, rad.
    pub odo_sigma_rad_per_m: f64,
    /// NAV position noise, 1-sigma m.
    pub nav_position_sigma_m: f64,
    /// NAV heading noise, 1-sigma rad.
    pub nav_heading_sigma_rad: f64,
    /// Mahalanobis gate (chi-square, 3 dof; 16.27 = 99.9 %).
    pub gate: f64,
    /// This many outliers in a row that agree with each other (within
    /// `relocalise_agree_m`) mean the filter is lost (a restarted loop
    /// that began from a stale pose, a vehicle pushed by hand): start over
    /// from the fixes.
    pub relocalise_after: u32,
    /// How close consecutive outlier fixes must be to count as agreeing, m.
    pub relocalise_agree_m: f64,
    /// Position 1-sigma of a start pose set before the first fix, m.
    pub start_sigma_m: f64,
}

impl FusionConfig {
    /// The noise a parameter file's `[wheels.fusion]` gives.
    pub fn from_params(p: &agv_shared::params::FusionParams) -> Self {
        Self {
            odo_sigma_m_per_m: p.odo_sigma_m_per_m,
            // A ratio: the same in degrees and radians.
            odo_sigma_rad_per_rad: p.odo_sigma_deg_per_deg,
            odo_sigma_rad_per_m: p.odo_sigma_deg_per_m.to_radians(),
            nav_position_sigma_m: p.nav_position_sigma_m,
            nav_heading_sigma_rad: p.nav_heading_sigma_deg.to_radians(),
            gate: p.gate,
            relocalise_after: p.relocalise_after,
            relocalise_agree_m: p.relocalise_agree_m,
            start_sigma_m: p.start_sigma_m,
        }
    }
}

impl Default for FusionConfig {
    /// The default `[wheels.fusion]`.
    fn default() -> Self {
        Self::from_params(&agv_shared::params::FusionParams::default())
    }
}

#[derive(Debug, Clone, Copy, Default)]
struct Entry {
    stamp_ns: u64,
    /// Odometry increment that led to this state: distance, turn.
    ds: f64,
    dtheta: f64,
    state: Vector3<f64>,
    cov: Matrix3<f64>,
}

/// What a NAV fix did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FixOutcome {
    /// Fused.
    Applied,
    /// Older than the history: ignored.
    TooOld,
    /// Outside the gate: ignored as an outlier.
    Outlier,
    /// One outlier too many in agreement: the filter started over from it.
    Relocalised,
    /// Not finite.
    Invalid,
}

/// The filter.
#[derive(Debug, Clone)]
pub struct PoseFusion {
    config: FusionConfig,
    ring: [Entry; HISTORY],
    head: usize,
    len: usize,
    initialised: bool,
    last_fix_ns: u64,
    rejected: u32,
    /// Consecutive agreeing outliers and the last of them.
    outliers: u32,
    last_outlier: [f64; 3],
    relocalised: u32,
}

impl PoseFusion {
    /// A filter with no pose yet.
    pub fn new(config: FusionConfig) -> Self {
        Self {
            config,
            ring: [Entry::default(); HISTORY],
            head: 0,
            len: 0,
            initialised: false,
            last_fix_ns: 0,
            rejected: 0,
            outliers: 0,
            last_outlier: [0.0; 3],
            relocalised: 0,
        }
    }

    /// Starts at a known pose (the first NAV fix does it otherwise).
    pub fn reset(&mut self, stamp_ns: u64, x: f64, y: f64, heading: f64, sigma_m: f64) {
        let cov = Matrix3::from_diagonal(&Vector3::new(sigma_m * sigma_m, sigma_m * sigma_m, 0.01));
        self.len = 1;
        self.head = 0;
        self.ring[0] = Entry {
            stamp_ns,
            ds: 0.0,
            dtheta: 0.0,
            state: Vector3::new(x, y, heading),
            cov,
        };
        self.initialised = true;
    }

    fn newest(&self) -> &Entry {
        &self.ring[self.head]
    }

    /// The current estimate (x, y, heading) and covariance.
    pub fn estimate(&self) -> (Vector3<f64>, Matrix3<f64>) {
        let e = self.newest();
        (e.state, e.cov)
    }

    /// Whether a pose exists (reset or first fix).
    pub fn is_initialised(&self) -> bool {
        self.initialised
    }

    /// Stamp of the last fused fix, ns (0 = none).
    pub fn last_fix_ns(&self) -> u64 {
        self.last_fix_ns
    }

    /// Times the filter started over from agreeing outliers.
    pub fn relocalised(&self) -> u32 {
        self.relocalised
    }

    /// Fixes rejected so far.
    pub fn rejected(&self) -> u32 {
        self.rejected
    }

    fn propagate(&self, from: &Entry, stamp_ns: u64, ds: f64, dtheta: f64) -> Entry {
        let theta_mid = from.state[2] + 0.5 * dtheta;
        let (s, c) = theta_mid.sin_cos();
        let state = from.state + Vector3::new(ds * c, ds * s, dtheta);
        let f = Matrix3::new(1.0, 0.0, -ds * s, 0.0, 1.0, ds * c, 0.0, 0.0, 1.0);
        let cfg = &self.config;
        let q_pos = cfg.odo_sigma_m_per_m.powi(2) * ds.abs();
        let q_head = cfg.odo_sigma_rad_per_rad.powi(2) * dtheta.abs()
            + cfg.odo_sigma_rad_per_m.powi(2) * ds.abs();
        let q = Matrix3::from_diagonal(&Vector3::new(q_pos, q_pos, q_head));
        Entry {
            stamp_ns,
            ds,
            dtheta,
            state,
            cov: f * from.cov * f.transpose() + q,
        }
    }

    /// Odometry over one period: distance `ds` (m) and turn `dtheta` (rad)
    /// ending at `stamp_ns`.
    pub fn predict(&mut self, stamp_ns: u64, ds: f64, dtheta: f64) {
        if !self.initialised {
            return;
        }
        let next = self.propagate(&self.ring[self.head], stamp_ns, ds, dtheta);
        self.head = (self.head + 1) % HISTORY;
        self.ring[self.head] = next;
        self.len = (self.len + 1).min(HISTORY);
    }

    /// A NAV fix measured at `stamp_ns`.
    pub fn correct(&mut self, stamp_ns: u64, x: f64, y: f64, heading: f64) -> FixOutcome {
        if !(x.is_finite() && y.is_finite() && heading.is_finite()) {
            self.rejected += 1;
            return FixOutcome::Invalid;
        }
        if !self.initialised {
            let sigma = self.config.nav_position_sigma_m;
            self.reset(stamp_ns, x, y, heading, sigma);
            self.last_fix_ns = stamp_ns;
            return FixOutcome::Applied;
        }
        // The newest stored state at or before the fix's stamp.
        let mut back = None;
        for age in 0..self.len {
            let index = (self.head + HISTORY - age) % HISTORY;
            if self.ring[index].stamp_ns <= stamp_ns {
                back = Some(age);
                break;
            }
        }
        let Some(age) = back else {
            self.rejected += 1;
            return FixOutcome::TooOld;
        };
        let index = (self.head + HISTORY - age) % HISTORY;
        let entry = self.ring[index];
        let cfg = &self.config;
        let r = Matrix3::from_diagonal(&Vector3::new(
            cfg.nav_position_sigma_m.powi(2),
            cfg.nav_position_sigma_m.powi(2),
            cfg.nav_heading_sigma_rad.powi(2),
        ));
        let mut innovation = Vector3::new(x, y, heading) - entry.state;
        innovation[2] = crate::kinematics::wrap_angle(innovation[2]);
        let s = entry.cov + r;
        let Some(s_inv) = s.try_inverse() else {
            self.rejected += 1;
            return FixOutcome::Invalid;
        };
        if innovation.dot(&(s_inv * innovation)) > cfg.gate {
            self.rejected += 1;
            let agrees = self.outliers == 0
                || (x - self.last_outlier[0]).hypot(y - self.last_outlier[1])
                    <= cfg.relocalise_agree_m;
            self.outliers = if agrees { self.outliers + 1 } else { 1 };
            self.last_outlier = [x, y, heading];
            if self.outliers >= cfg.relocalise_after {
                let sigma = cfg.nav_position_sigma_m;
                self.reset(stamp_ns, x, y, heading, sigma);
                self.last_fix_ns = stamp_ns;
                self.outliers = 0;
                self.relocalised += 1;
                return FixOutcome::Relocalised;
            }
            return FixOutcome::Outlier;
        }
        self.outliers = 0;
        let k = entry.cov * s_inv;
        let corrected = Entry {
            state: entry.state + k * innovation,
            cov: (Matrix3::identity() - k) * entry.cov,
            ..entry
        };
        self.ring[index] = corrected;
        // Replay the odometry since the fix.
        for step in (0..age).rev() {
            let prev = (self.head + HISTORY - step - 1) % HISTORY;
            let this = (self.head + HISTORY - step) % HISTORY;
            let e = self.ring[this];
            self.ring[this] = self.propagate(&self.ring[prev], e.stamp_ns, e.ds, e.dtheta);
        }
        self.last_fix_ns = self.last_fix_ns.max(stamp_ns);
        FixOutcome::Applied
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MS: u64 = 1_000_000;

    /// Drive straight along +x at 0.25 m/s with odometry that over-reads
    /// by 2 %, with late NAV fixes of the true pose.
    #[test]
    fn defaults_are_the_figures_tuned_for_the_nav200() {
        let c = FusionConfig::default();
        assert_eq!((c.odo_sigma_m_per_m, c.odo_sigma_rad_per_rad), (0.02, 0.02));
        assert_eq!(c.odo_sigma_rad_per_m, 0.01, "0.01 rad/m through degrees");
        assert_eq!(c.nav_position_sigma_m, 0.01);
        assert_eq!(c.nav_heading_sigma_rad, 0.1f64.to_radians());
        assert_eq!((c.gate, c.relocalise_after), (16.27, 5));
        assert_eq!((c.relocalise_agree_m, c.start_sigma_m), (0.5, 0.05));
    }

    #[test]
    fn late_fixes_pull_drifting_odometry_back_to_the_truth() {
        let mut sut = PoseFusion::new(FusionConfig::default());
        sut.reset(0, 0.0, 0.0, 0.0, 0.01);
        let mut pending = Vec::new();
        for k in 1..=10_000u64 {
            let t = k * MS;
            sut.predict(t, 0.25e-3 * 1.02, 0.0);
            if k % 125 == 0 {
                // Measured now, delivered 60 ms later.
                pending.push((t + 60 * MS, t, 0.25e-3 * k as f64));
            }
            while let Some(&(due, stamp, x)) = pending.first() {
                if due > t {
                    break;
                }
                assert_eq!(sut.correct(stamp, x, 0.0, 0.0), FixOutcome::Applied);
                pending.remove(0);
            }
        }
        let (state, _) = sut.estimate();
        let truth = 2.5;
        // Odometry alone ends 5 cm off; fused, within 5 mm (2 mm seen).
        assert!((state[0] - truth).abs() < 0.005, "{}", state[0]);
    }

    #[test]
    fn out_of_order_fixes_are_used_and_stale_ones_refused() {
        let mut sut = PoseFusion::new(FusionConfig::default());
        sut.reset(0, 0.0, 0.0, 0.0, 0.01);
        for k in 1..=400u64 {
            sut.predict(k * MS, 0.0, 0.0);
        }
        assert_eq!(sut.correct(300 * MS, 0.005, 0.0, 0.0), FixOutcome::Applied);
        assert_eq!(sut.correct(200 * MS, 0.005, 0.0, 0.0), FixOutcome::Applied);
        for k in 401..=1200u64 {
            sut.predict(k * MS, 0.0, 0.0);
        }
        assert_eq!(sut.correct(100 * MS, 0.0, 0.0, 0.0), FixOutcome::TooOld);
        assert_eq!(sut.correct(1100 * MS, 3.0, 0.0, 0.0), FixOutcome::Outlier);
        assert_eq!(
            sut.correct(1100 * MS, f64::NAN, 0.0, 0.0),
            FixOutcome::Invalid
        );
        assert_eq!(sut.rejected(), 3);
        let (state, _) = sut.estimate();
        assert!(state[0] > 0.002 && state[0] < 0.006, "{}", state[0]);
    }

    #[test]
    fn first_fix_initialises() {
        let mut sut = PoseFusion::new(FusionConfig::default());
        sut.predict(MS, 1.0, 0.0);
        assert!(!sut.is_initialised());
        assert_eq!(sut.correct(2 * MS, 5.0, -2.0, 1.0), FixOutcome::Applied);
        assert_eq!(sut.estimate().0, Vector3::new(5.0, -2.0, 1.0));
    }

    #[test]
    fn a_filter_started_from_a_wrong_pose_relocalises_from_agreeing_fixes() {
        let mut f = PoseFusion::new(FusionConfig::default());
        // Started at the scenario's start, but the vehicle is 20 m on.
        f.reset(0, -25.0, 0.0, 0.0, 0.05);
        let mut outcomes = Vec::new();
        for k in 1..=6u64 {
            f.predict(k * 100_000_000, 0.0, 0.0);
            outcomes.push(f.correct(k * 100_000_000, -5.0, 0.01, 0.0));
        }
        assert_eq!(&outcomes[..4], &[FixOutcome::Outlier; 4]);
        assert_eq!(outcomes[4], FixOutcome::Relocalised);
        assert_eq!(outcomes[5], FixOutcome::Applied);
        assert!((f.estimate().0[0] + 5.0).abs() < 0.02);
        assert_eq!(f.relocalised(), 1);
        // Scattered outliers (glints) never agree: no relocalisation.
        let mut g = PoseFusion::new(FusionConfig::default());
        g.reset(0, 0.0, 0.0, 0.0, 0.05);
        for k in 1..=10u64 {
            g.predict(k * 100_000_000, 0.0, 0.0);
            let x = if k % 2 == 0 { 5.0 } else { -5.0 };
            assert_eq!(g.correct(k * 100_000_000, x, 0.0, 0.0), FixOutcome::Outlier);
        }
        assert_eq!(g.relocalised(), 0);
    }
}
