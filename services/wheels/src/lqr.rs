//! Riccati solvers for the servo design: the discrete one the wheel loop
//! uses (fixed-point iteration; converges in a few hundred steps for the
//! thesis motor), and a continuous one (matrix sign function) only to check
//! the design against the thesis' continuous-time formulation.
use nalgebra::{Matrix3, Matrix6, SMatrix, Vector3};

/// Why a design failed.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum DesignError {
    /// The iteration did not settle.
    #[error("riccati iteration did not converge in {iterations} steps (last change {change:e})")]
    NoConvergence {
        /// Steps taken.
        iterations: usize,
        /// Relative change in the last step.
        change: f64,
    },
    /// A matrix that must be invertible was not.
    #[error("singular matrix in the {stage} step")]
    Singular {
        /// Where.
        stage: &'static str,
    },
    /// The closed loop would not be stable.
    #[error("closed-loop pole magnitude {magnitude} is not inside the unit circle")]
    Unstable {
        /// The largest pole magnitude.
        magnitude: f64,
    },
    /// A weight or period is not a positive finite number.
    #[error("{name} must be positive and finite, got {value}")]
    BadWeight {
        /// Which.
        name: &'static str,
        /// Its value.
        value: f64,
    },
}

/// A discrete LQR solution for a 3-state, 1-input system.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dlqr {
    /// Gain: u = -k z.
    pub k: Vector3<f64>,
    /// Riccati solution.
    pub p: Matrix3<f64>,
    /// Iterations to converge.
    pub iterations: usize,
}

/// Solves P = Q + Phi' P Phi - Phi' P G (R + G' P G)^-1 G' P Phi by
/// iteration from P = Q, to a relative change below 1e-13.
pub fn dlqr(
    phi: &Matrix3<f64>,
    gamma: &Vector3<f64>,
    q: &Matrix3<f64>,
    r: f64,
) -> Result<Dlqr, DesignError> {
    const MAX_ITERATIONS: usize = 200_000;
    let mut p = *q;
    let mut change = f64::INFINITY;
    for iteration in 1..=MAX_ITERATIONS {
        let pg = p * gamma;
        let s = r + gamma.dot(&pg);
        if s.abs() < f64::MIN_POSITIVE {
            return Err(DesignError::Singular { stage: "dlqr" });
        }
        let next =
            q + phi.transpose() * p * phi - (phi.transpose() * pg) * (pg.transpose() * phi) / s;
        change = (next - p).norm() / next.norm().max(f64::MIN_POSITIVE);
        p = next;
        if change < 1e-13 {
            let pg = p * gamma;
            let k = (phi.transpose() * pg) / (r + gamma.dot(&pg));
            return Ok(Dlqr {
                k,
                p,
                iterations: iteration,
            });
        }
    }
    Err(DesignError::NoConvergence {
        iterations: MAX_ITERATIONS,
        change,
    })
}

/// Continuous LQR gain u = -k x for a 3-state, 1-input system, from the
/// stabilising solution of the CARE via the sign of the Hamiltonian.
pub fn clqr(
    a: &Matrix3<f64>,
    b: &Vector3<f64>,
    q: &Matrix3<f64>,
    r: f64,
) -> Result<Vector3<f64>, DesignError> {
    let mut h = Matrix6::zeros();
    h.fixed_view_mut::<3, 3>(0, 0).copy_from(a);
    h.fixed_view_mut::<3, 3>(0, 3)
        .copy_from(&(-(b * b.transpose()) / r));
    h.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-q));
    h.fixed_view_mut::<3, 3>(3, 3).copy_from(&(-a.transpose()));
    // Newton iteration for sign(H) with determinant scaling.
    let mut z = h;
    for _ in 0..200 {
        let inv = z
            .try_inverse()
            .ok_or(DesignError::Singular { stage: "sign" })?;
        let c = z.determinant().abs().powf(-1.0 / 6.0);
        let next = (z * c + inv / c) * 0.5;
        let change = (next - z).norm() / next.norm();
        z = next;
        if change < 1e-14 {
            break;
        }
    }
    // [W12; W22 + I] P = -[W11 + I; W21]
    let mut lhs = SMatrix::<f64, 6, 3>::zeros();
    lhs.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&z.fixed_view::<3, 3>(0, 3));
    lhs.fixed_view_mut::<3, 3>(3, 0)
        .copy_from(&(z.fixed_view::<3, 3>(3, 3) + Matrix3::identity()));
    let mut rhs = SMatrix::<f64, 6, 3>::zeros();
    rhs.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&(-(z.fixed_view::<3, 3>(0, 0) + Matrix3::identity())));
    rhs.fixed_view_mut::<3, 3>(3, 0)
        .copy_from(&(-z.fixed_view::<3, 3>(3, 0)));
    let p = lhs
        .svd(true, true)
        .solve(&rhs, 1e-15)
        .map_err(|_| DesignError::Singular { stage: "care" })?;
    Ok((b.transpose() * p).transpose() / r)
}

/// The largest magnitude among the eigenvalues of a 3x3 matrix.
pub fn spectral_radius(m: &Matrix3<f64>) -> f64 {
    m.complex_eigenvalues()
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max)
}
