//! Local performance indices (§III, eq 37-41, model.md §7).
//!
//! | symbol | here | meaning |
//! |--------|------|---------|
//! | l_NL | `nominal_length` | nominal length of eq (38), m (default 0.150) |
//! | \[S\] | — | diag(1, 1, 1, l_NL, l_NL, l_NL) (eq 38) |
//! | \[*G_A^u\] = \[S\]\[G_A^u\] | — | scaled forward Jacobian (eq 37) |
//! | σ_i | `isotropy` | σ_min/σ_max of [*G_A^u] (eq 39) |
//! | σ_F | `force_ratio` | σ_max of [*G_A^u] (eq 41): motor torque per unit wrench, m |
//! | —_t, —_r | `*_t`, `*_r` | the same on rows 1-3 (translation, m) and 4-6 (rotation, N·m/N·m) of [G_A^u] |
//!
//! The singular values are the square roots of the extreme eigenvalues of the Gram matrices
//! (\[G_u^A\]\[S\]⁻¹)ᵀ(\[G_u^A\]\[S\]⁻¹) and R Rᵀ (R: 3 rows of \[G_A^u\]), computed by
//! `crate::kernel` (absolute error ≤ ~16 ε σ_max² per eigenvalue, so σ_min has a relative error
//! of ~ε (σ_max/σ_min)²).

use super::eigen::sym_extremes6;
use super::eigen::Extremes;
use super::eigen::MAX_STEPS;
use super::ik::IkSolution;
use crate::error::Result;
use crate::lane::sqrt_pos;
use crate::lane::Lane;
use crate::model::Device;
use crate::model::Pose;
use nalgebra::Matrix6;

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
    /// The names of the six indices (eq 37-41) in [`LocalIndices::to_array`] order.
    pub const NAMES: [&'static str; 6] = [
        "isotropy",
        "isotropy_t",
        "isotropy_r",
        "force_ratio",
        "force_ratio_t",
        "force_ratio_r",
    ];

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
/// Gram matrix MᵀM (`crate::kernel`, no singular vectors, absolute error ≤ ~16 ε σ_max² on
/// each eigenvalue). The price of the Gram matrix is a relative accuracy of ~ε/σ_i² on σ_min,
/// which is ~1e-10 at the default dexterity threshold σ_i = 1e-3 and resolves isotropies down
/// to ~1e-8. A NaN (non-finite input) gives σ = NaN, which fails every admissibility test.
#[inline]
fn sv_extremes6(m: &Matrix6<f64>) -> (f64, f64) {
    let (lo, hi) = sym_extremes6(&m.tr_mul(m));
    (sqrt_pos(lo), sqrt_pos(hi))
}

/// Extreme singular values of a 3×6 matrix from the extreme eigenvalues of M Mᵀ (same method
/// and accuracy).
/// Settings of the singularity classification (model.md §6).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SingularityTolerance {
    /// A chain is serially singular when its reach margin (1 - |cos| of its closing angle)
    /// falls below this (default 1e-9).
    pub serial_margin: f64,
    /// The device is in a parallel singularity when the isotropy of G_u^A (σ_min/σ_max, scaled as
    /// eq 38) falls below this (default 1e-6: the Gram-matrix singular values resolve isotropy down to ~1e-8).
    pub parallel_isotropy: f64,
}

impl Default for SingularityTolerance {
    fn default() -> Self {
        SingularityTolerance {
            serial_margin: 1e-9,
            parallel_isotropy: 1e-6,
        }
    }
}

/// Singularity classification at a pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Singularities {
    /// `[leg][0]` upper chain, `[leg][1]` lower chain at a serial singularity.
    pub serial: [[bool; 2]; 3],
    /// Reach margins behind `serial` (same layout).
    pub margin: [[f64; 2]; 3],
    /// det G_u^A in SI.
    pub det: f64,
    /// det G_u^A = 0 within the tolerance: the plate moves with the motors locked.
    pub parallel: bool,
}

impl Device {
    /// Serial and parallel singularities at a reached pose (model.md §6).
    pub fn singularities(
        &self,
        pose: &Pose,
        ik: &IkSolution,
        tol: &SingularityTolerance,
        nominal_length: f64,
    ) -> Singularities {
        let margin = ik.legs.map(|l| [l.upper_margin, l.lower_margin]);
        let serial = margin.map(|m| m.map(|x| x < tol.serial_margin));
        let (det, parallel) = match self.g_u_a(pose, ik) {
            // det and σ_i by the kernel's route (Householder QR, as the batch lanes).
            Ok(g) => {
                let (ix, det) = indices_and_det(&g, nominal_length);
                (det, ix.isotropy < tol.parallel_isotropy)
            }
            // G_u^A itself is unbounded: a serial singularity, reported in `serial`.
            Err(_) => (f64::NAN, false),
        };
        Singularities {
            serial,
            margin,
            det,
            parallel,
        }
    }
}

#[cfg(test)]
fn sv_extremes3(m: &nalgebra::Matrix3x6<f64>) -> (f64, f64) {
    let (lo, hi) = super::eigen::sym_extremes3(&(m * m.transpose()));
    (sqrt_pos(lo), sqrt_pos(hi))
}

/// σ_i computed from [G_u^A] without inverting it: the singular values of [*G_A^u] are the
/// reciprocals of those of \[G_u^A\]\[S\]⁻¹, so the ratio is the same and it is 0 at a parallel
/// singularity instead of a failed inverse.
pub fn inverse_isotropy(g_u_a: &Matrix6<f64>, nominal_length: f64) -> f64 {
    let mut m = *g_u_a;
    for j in 3..6 {
        m.column_mut(j).scale_mut(1.0 / nominal_length);
    }
    let (lo, hi) = sv_extremes6(&m);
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

/// The local indices and det [G_u^A].
pub(crate) fn indices_and_det(g_u_a: &Matrix6<f64>, nominal_length: f64) -> (LocalIndices, f64) {
    indices_of_rows(
        &std::array::from_fn(|i| std::array::from_fn(|j| g_u_a[(i, j)])),
        nominal_length,
    )
}

/// The indices at `f64`: [`grams`] and [`from_extremes`] with the eigenvalue extremes resolved
/// off the common path by QR (`crate::kernel`); a pose at or near a parallel singularity
/// (σ_min ≤ 0 by rounding) gets isotropies 0 and infinite force ratios.
pub(crate) fn indices_of_rows(g: &[[f64; 6]; 6], nominal_length: f64) -> (LocalIndices, f64) {
    let gr = grams(g, nominal_length);
    // Three separate paths at f64: a matrix that leaves the common path takes QR alone.
    let (mut ok6, mut ok_t, mut ok_r) = (true, true, true);
    let mut six = Extremes::new(&gr.six, &mut ok6);
    let mut t3 = Extremes::new(&gr.t3, &mut ok_t);
    let mut r3 = Extremes::new(&gr.r3, &mut ok_r);
    for _ in 0..MAX_STEPS {
        six.step(&mut ok6);
        t3.step(&mut ok_t);
        r3.step(&mut ok_r);
        let done = (six.done() || !ok6) && (t3.done() || !ok_t) && (r3.done() || !ok_r);
        if done {
            break;
        }
    }
    let (ix, ok) = from_extremes(
        six.resolved(&gr.six, ok6),
        t3.resolved(&gr.t3, ok_t),
        r3.resolved(&gr.r3, ok_r),
    );
    if ok && ix.iter().all(|x| x.is_finite()) {
        (LocalIndices::from_array(ix), gr.det)
    } else {
        let singular = LocalIndices {
            isotropy: 0.0,
            isotropy_t: 0.0,
            isotropy_r: 0.0,
            force_ratio: f64::INFINITY,
            force_ratio_t: f64::INFINITY,
            force_ratio_r: f64::INFINITY,
        };
        (singular, gr.det)
    }
}

/// det [G_u^A] and the three Gram matrices whose extreme eigenvalues give the indices.
pub(crate) struct Grams<T> {
    pub det: T,
    /// (R[S]⁻¹)ᵀ(R[S]⁻¹) = ([G_u^A][S]⁻¹)ᵀ([G_u^A][S]⁻¹) (eq 38).
    pub six: [[T; 6]; 6],
    /// Gram matrices of the translational and rotational rows of [G_A^u] = R⁻¹Qᵀ: the 3×3
    /// blocks of R⁻¹R⁻ᵀ.
    pub t3: [[T; 3]; 3],
    pub r3: [[T; 3]; 3],
}

/// [`Grams`] from a Householder QR of [G_u^A] (GVL Algorithm 5.2.1, Q not formed):
/// σ([G_u^A][S]⁻¹) = σ(R[S]⁻¹), and the rows of [G_A^u] = R⁻¹Qᵀ have the Gram matrix R⁻¹R⁻ᵀ.
#[inline(always)]
#[allow(clippy::needless_range_loop)] // the subscripts of GVL's algorithms, kept for reading
pub(crate) fn grams<T: Lane>(g: &[[T; 6]; 6], nominal_length: f64) -> Grams<T> {
    let mut a = *g;
    let mut det = T::ONE;
    for kk in 0..5 {
        let x0 = a[kk][kk];
        let mut sigma = T::ZERO;
        for row in a.iter().skip(kk + 1) {
            sigma += row[kk] * row[kk];
        }
        let mu = (x0 * x0 + sigma).sqrt();
        let alpha = mu.copysign(x0);
        // H = I - β v vᵀ with v = x + α e_kk maps the column x to -α e_kk; det H = -1. v is
        // left unnormalised: vᵀv = 2α(α + x0), so β = 2/vᵀv = 1/(α v0), one division (the
        // divider bounds the kernel).
        det *= alpha;
        let v0 = x0 + alpha;
        let beta = T::ONE / (alpha * v0);
        let mut v = [T::ZERO; 6];
        v[kk] = v0;
        for i in kk + 1..6 {
            v[i] = a[i][kk];
        }
        for j in kk + 1..6 {
            let mut s = v0 * a[kk][j];
            for i in kk + 1..6 {
                s += v[i] * a[i][j];
            }
            let s = s * beta;
            for i in kk..6 {
                a[i][j] -= s * v[i];
            }
        }
        a[kk][kk] = -alpha;
    }
    det *= a[5][5];
    // R⁻¹ (upper triangular), then the Gram matrices of the rows of [G_A^u].
    let mut inv_diag = [T::ZERO; 6];
    for i in 0..6 {
        inv_diag[i] = T::ONE / a[i][i];
    }
    let mut x = [[T::ZERO; 6]; 6];
    for j in 0..6 {
        x[j][j] = inv_diag[j];
        for i in (0..j).rev() {
            let mut s = T::ZERO;
            for m in i + 1..=j {
                s += a[i][m] * x[m][j];
            }
            x[i][j] = -(s * inv_diag[i]);
        }
    }
    // (R[S]⁻¹)ᵀ(R[S]⁻¹), [S] = diag(1, 1, 1, l_NL, l_NL, l_NL) (eq 38).
    let inv_nl = T::splat(1.0 / nominal_length);
    let mut rs = [[T::ZERO; 6]; 6];
    for i in 0..6 {
        for j in i..6 {
            rs[i][j] = if j >= 3 { a[i][j] * inv_nl } else { a[i][j] };
        }
    }
    let mut six = [[T::ZERO; 6]; 6];
    for i in 0..6 {
        for j in 0..=i {
            let mut s = T::ZERO;
            for row in rs.iter().take(j + 1) {
                s += row[i] * row[j];
            }
            six[i][j] = s;
            six[j][i] = s;
        }
    }
    Grams {
        det,
        six,
        t3: gram3(&x, 0),
        r3: gram3(&x, 3),
    }
}

/// The Gram matrix of rows o..o+3 of the upper triangular R⁻¹ `x` (a 3×3 block of R⁻¹R⁻ᵀ).
/// A function, not a closure: an outlined closure is compiled without the caller's AVX2 + FMA.
#[inline(always)]
#[allow(clippy::needless_range_loop)] // the subscripts of the block, as in `grams`
fn gram3<T: Lane>(x: &[[T; 6]; 6], o: usize) -> [[T; 3]; 3] {
    let mut t = [[T::ZERO; 3]; 3];
    for p in 0..3 {
        for q in 0..=p {
            let mut s = T::ZERO;
            for j in o + p..6 {
                s += x[o + p][j] * x[o + q][j];
            }
            t[p][q] = s;
            t[q][p] = s;
        }
    }
    t
}

/// eq (39-41) from the extreme eigenvalues (λ_min, λ_max) of the three [`Grams`], in the order
/// of [`LocalIndices::to_array`], and the lanes where σ_min > 0 and σ_max is finite (else at or
/// near a parallel singularity).
#[inline(always)]
pub(crate) fn from_extremes<T: Lane>(six: (T, T), t: (T, T), r: (T, T)) -> ([T; 6], T::Mask) {
    let (lo, hi) = (sqrt_pos(six.0), sqrt_pos(six.1));
    let ok = lo.cmp_gt(T::ZERO) & hi.is_finite();
    let (t_lo, t_hi, r_lo, r_hi) = (sqrt_pos(t.0), sqrt_pos(t.1), sqrt_pos(r.0), sqrt_pos(r.1));
    (
        [lo / hi, t_lo / t_hi, r_lo / r_hi, T::ONE / lo, t_hi, r_hi],
        ok,
    )
}

/// Everything the analysis needs at one pose, computed once.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseEvaluation {
    pub ik: IkSolution,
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
        pose.check_finite()?;
        let states = self.leg_states::<true>(pose);
        let ik = self.solution(&states)?;
        let (g, _) = self.g_u_a_rows(&pose.p, &states)?;
        let (indices, det) = indices_of_rows(&g, nominal_length);
        Ok(PoseEvaluation {
            ik,
            g_u_a: crate::lane::matrix6(&g),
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
        let m = nalgebra::Matrix3x6::from_fn(|i, j| ((i * 5 + j * 2) % 7) as f64 - 2.9);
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
