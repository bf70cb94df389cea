//! Local performance indices (§III, eq 37-41, model.md §7).
//!
//! | symbol | here | meaning |
//! |--------|------|---------|
//! | l_NL | `nominal_length` | nominal length of eq (38), m (default 0.150) |
//! | [S] | — | diag(1, 1, 1, l_NL, l_NL, l_NL) (eq 38) |
//! | [*G_A^u] = [S][G_A^u] | — | scaled forward Jacobian (eq 37) |
//! | σ_i | `isotropy` | σ_min/σ_max of [*G_A^u] (eq 39) |
//! | σ_F | `force_ratio` | σ_max of [*G_A^u] (eq 41): motor torque per unit wrench, m |
//! | —_t, —_r | `*_t`, `*_r` | the same on rows 1-3 (translation, m) and 4-6 (rotation, N·m/N·m) of [G_A^u] |
//!
//! The singular values are the square roots of the extreme eigenvalues of the Gram matrices
//! ([G_u^A][S]⁻¹)ᵀ([G_u^A][S]⁻¹) and R Rᵀ (R: 3 rows of [G_A^u]), computed by
//! [`crate::eigen`] (absolute error ≤ ~16 ε σ_max² per eigenvalue, so σ_min has a relative error
//! of ~ε (σ_max/σ_min)²).

use crate::design::Device;
use crate::eigen::{sym_extremes3, sym_extremes6};
use crate::error::Result;
use crate::pose::Pose;
use nalgebra::{Matrix3x6, Matrix6};

/// Default nominal length l_NL of eq (38), m.
pub const NOMINAL_LENGTH: f64 = 0.150;

/// The local indices at one pose.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LocalIndices {
    /// σ_i (eq 39), in [0, 1].
    pub isotropy: f64,
    /// Isotropy of the translational rows of [G_A^u].
    pub isotropy_t: f64,
    /// Isotropy of the rotational rows of [G_A^u].
    pub isotropy_r: f64,
    /// σ_F (eq 41), m.
    pub force_ratio: f64,
    /// σ_max of the translational rows: motor torque per newton, m.
    pub force_ratio_t: f64,
    /// σ_max of the rotational rows: motor torque per N·m of plate moment.
    pub force_ratio_r: f64,
}

impl LocalIndices {
    /// The six indices in a fixed order: isotropy, isotropy_t, isotropy_r, force_ratio,
    /// force_ratio_t, force_ratio_r.
    pub fn to_array(&self) -> [f64; 6] {
        [
            self.isotropy,
            self.isotropy_t,
            self.isotropy_r,
            self.force_ratio,
            self.force_ratio_t,
            self.force_ratio_r,
        ]
    }

    /// The inverse of [`LocalIndices::to_array`].
    pub fn from_array(a: [f64; 6]) -> Self {
        LocalIndices {
            isotropy: a[0],
            isotropy_t: a[1],
            isotropy_r: a[2],
            force_ratio: a[3],
            force_ratio_t: a[4],
            force_ratio_r: a[5],
        }
    }
}

/// Extreme singular values (σ_min, σ_max) of a 6×6 matrix, from the extreme eigenvalues of its
/// Gram matrix MᵀM ([`crate::eigen`]: Householder tridiagonalisation and root-free QR, no
/// singular vectors, absolute error ≤ ~16 ε σ_max² on each eigenvalue). The price of the Gram
/// matrix is a relative accuracy of ~ε/σ_i² on σ_min, which is ~1e-10 at the default dexterity
/// threshold σ_i = 1e-3 and resolves isotropies down to ~1e-8. A NaN (non-finite input) gives
/// σ = NaN, which fails every admissibility test below.
#[inline]
fn sv_extremes6(m: &Matrix6<f64>) -> (f64, f64) {
    let (lo, hi) = sym_extremes6(&m.tr_mul(m));
    (clamp_sqrt(lo), clamp_sqrt(hi))
}

/// Extreme singular values of a 3×6 matrix from the extreme eigenvalues of M Mᵀ (same method
/// and accuracy).
#[inline]
fn sv_extremes3(m: &Matrix3x6<f64>) -> (f64, f64) {
    let (lo, hi) = sym_extremes3(&(m * m.transpose()));
    (clamp_sqrt(lo), clamp_sqrt(hi))
}

/// √x with a rounding-negative eigenvalue taken as 0; NaN stays NaN.
#[inline]
fn clamp_sqrt(x: f64) -> f64 {
    if x < 0.0 {
        0.0
    } else {
        x.sqrt()
    }
}

/// [G_u^A][S]⁻¹, whose inverse is [*G_A^u].
#[inline]
fn scaled_inverse_jacobian(g_u_a: &Matrix6<f64>, nominal_length: f64) -> Matrix6<f64> {
    let mut m = *g_u_a;
    for j in 3..6 {
        m.column_mut(j).scale_mut(1.0 / nominal_length);
    }
    m
}

/// σ_i computed from [G_u^A] without inverting it: the singular values of [*G_A^u] are the
/// reciprocals of those of [G_u^A][S]⁻¹, so the ratio is the same and it is 0 at a parallel
/// singularity instead of a failed inverse.
pub fn inverse_isotropy(g_u_a: &Matrix6<f64>, nominal_length: f64) -> f64 {
    let (lo, hi) = sv_extremes6(&scaled_inverse_jacobian(g_u_a, nominal_length));
    if hi > 0.0 {
        lo / hi
    } else {
        0.0
    }
}

/// eq (37-41) from [G_u^A]. At a parallel singularity the isotropies are 0 and the force ratios
/// infinite.
pub fn local_indices(g_u_a: &Matrix6<f64>, nominal_length: f64) -> LocalIndices {
    indices_and_det(g_u_a, nominal_length).0
}

/// The local indices and det [G_u^A] from one LU factorisation.
pub(crate) fn indices_and_det(g_u_a: &Matrix6<f64>, nominal_length: f64) -> (LocalIndices, f64) {
    let lu = g_u_a.lu();
    let det = lu.determinant();
    let singular = LocalIndices {
        isotropy: 0.0,
        isotropy_t: 0.0,
        isotropy_r: 0.0,
        force_ratio: f64::INFINITY,
        force_ratio_t: f64::INFINITY,
        force_ratio_r: f64::INFINITY,
    };
    let (lo, hi) = sv_extremes6(&scaled_inverse_jacobian(g_u_a, nominal_length));
    if !(lo > 0.0 && hi.is_finite()) {
        return (singular, det);
    }
    // eq (33): [G_A^u] from the same factorisation.
    let g_a_u = match lu.try_inverse() {
        Some(m) if m.iter().all(|x| x.is_finite()) => m,
        _ => return (singular, det),
    };
    let (t_lo, t_hi) = sv_extremes3(&g_a_u.fixed_rows::<3>(0).into_owned());
    let (r_lo, r_hi) = sv_extremes3(&g_a_u.fixed_rows::<3>(3).into_owned());
    let ix = LocalIndices {
        isotropy: lo / hi,
        isotropy_t: t_lo / t_hi,
        isotropy_r: r_lo / r_hi,
        force_ratio: 1.0 / lo,
        force_ratio_t: t_hi,
        force_ratio_r: r_hi,
    };
    (ix, det)
}

/// Everything the analysis needs at one pose, computed once.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseEvaluation {
    pub ik: crate::ik::IkSolution,
    /// [G_u^A] (eq 32).
    pub g_u_a: Matrix6<f64>,
    pub det: f64,
    pub indices: LocalIndices,
}

/// The actuated-joint part of a [`PoseEvaluation`]: what the batch tables and the workspace keep.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseSummary {
    /// q_A in the paper's order (θ1¹, θ4¹, θ1², θ4², θ1³, θ4³), rad.
    pub q_a: [f64; 6],
    /// [G_u^A] (eq 32).
    pub g_u_a: Matrix6<f64>,
    pub det: f64,
    pub indices: LocalIndices,
    /// Reach margins `[leg][0]` upper, `[leg][1]` lower chain ([`crate::LegIk`]).
    pub margins: [[f64; 2]; 3],
}

impl From<&PoseEvaluation> for PoseSummary {
    fn from(ev: &PoseEvaluation) -> Self {
        PoseSummary {
            q_a: ev.ik.q_a(),
            g_u_a: ev.g_u_a,
            det: ev.det,
            indices: ev.indices,
            margins: ev.ik.legs.map(|l| [l.upper_margin, l.lower_margin]),
        }
    }
}

impl Device {
    /// IK, [G_u^A], its determinant and the local indices at a pose.
    pub fn evaluate(&self, pose: &Pose, nominal_length: f64) -> Result<PoseEvaluation> {
        let ik = self.ik(pose)?;
        let g_u_a = self.g_u_a(pose, &ik)?;
        let (indices, det) = indices_and_det(&g_u_a, nominal_length);
        Ok(PoseEvaluation {
            ik,
            g_u_a,
            det,
            indices,
        })
    }

    /// The local indices at a pose (eq 37-41).
    pub fn indices(&self, pose: &Pose, nominal_length: f64) -> Result<LocalIndices> {
        Ok(self.evaluate(pose, nominal_length)?.indices)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gram_singular_values_of_3x6_match_svd() {
        let m = Matrix3x6::from_fn(|i, j| ((i * 5 + j * 2) % 7) as f64 - 2.9);
        let sv = m.singular_values();
        let (lo, hi) = sv_extremes3(&m);
        assert!(
            (lo - sv.min()).abs() < 1e-12 * sv.max() && (hi - sv.max()).abs() < 1e-12 * sv.max()
        );
    }

    #[test]
    fn gram_singular_values_match_svd() {
        let m = Matrix6::from_fn(|i, j| ((i * 7 + j * 3) % 5) as f64 - 1.7 + (i == j) as u8 as f64);
        let sv = m.singular_values();
        let (lo, hi) = sv_extremes6(&m);
        assert!(
            (lo - sv.min()).abs() < 1e-9 * sv.max() && (hi - sv.max()).abs() < 1e-12 * sv.max()
        );
    }
}
