//! Extreme eigenvalues (λ_min, λ_max) of small symmetric positive semi-definite matrices,
//! eigenvalues only, for the singular values of the local indices ([`crate::kernel`]).
//!
//! Method (both sizes): the matrix is scaled by an exact power of two so that its largest entry
//! lies in [1/2, 2), reduced to tridiagonal form by Householder reflections (Golub & Van Loan,
//! *Matrix Computations*, 4th ed., Algorithm 8.3.1), and the tridiagonal matrix is diagonalised
//! by symmetric QR steps with the Wilkinson shift (GVL Algorithm 8.3.2) in the square-root-free
//! form of Pal, Walker and Kahan (Parlett, *The Symmetric Eigenvalue Problem*, §8.15) on its
//! diagonal and squared sub-diagonal only, with deflation of negligible sub-diagonal entries
//! (GVL §8.3.5) and the last 2×2 blocks solved in closed form. No eigenvectors are formed.
//! The QR iteration is the off-path route (`f64` only): the common path, written once over the
//! lane type ([`crate::lane`]) and run at `f64` and in four lanes, finds only the two extremes,
//! by Laguerre's method on det(T - λI) from outside the spectrum ([`Extremes`], typically 3-4
//! steps per end); QR runs only where that path gives up (multiple extreme eigenvalues, e.g. at
//! the device's axially symmetric poses, a start inside the spectrum, no convergence). Costs:
//! see `benches/results.md`.
//!
//! Accuracy: every step is an orthogonal similarity, so the computed eigenvalues are the exact
//! ones of A + E with ‖E‖₂ = O(ε‖A‖₂), and by Weyl's theorem each is within c·ε·λ_max of the
//! true one (absolute error). Measured against 40-digit eigenvalues on 10 000 random matrices
//! (condition numbers up to 1e12, exact double and triple eigenvalues, singular, scales 1e±150):
//! c ≤ 5.5 for 3×3 and ≤ 5.9 for 6×6 (nalgebra's `symmetric_eigenvalues`: 8.6 and 10.1). The unit
//! tests assert c ≤ 8 against exact references and ≤ 16 against rounded ones. Small
//! eigenvalues are thus resolved down to ~1e-15·λ_max, unlike the trigonometric solution of the
//! characteristic cubic. Non-finite input gives (NaN, NaN); the QR iteration is bounded
//! (30 steps per eigenvalue) and returns (NaN, NaN) if it ever fails to converge.

use crate::lane::sqrt_pos;
use crate::lane::Lane;
use crate::lane::Mask;
#[cfg(test)]
use nalgebra::Matrix3;
use nalgebra::Matrix6;

/// Largest number of QR steps per eigenvalue before giving up (never reached in the tests:
/// with the Wilkinson shift the iteration converges globally, typically in 2-3 steps).
const MAX_STEPS_PER_EIGENVALUE: usize = 30;

/// Sub-diagonal entries below this (the matrix being scaled to a largest entry of ~1) are
/// treated as zero: a perturbation of 1e-50·max|a_ij|, which keeps every square in the shift
/// and the 2×2 solution clear of underflow.
pub(crate) const ABS_FLOOR: f64 = 1e-50;

/// Products of the QR iteration above this are far from underflow.
const SAFE_PRODUCT: f64 = 1e-280;

/// (λ_min, λ_max) of a symmetric positive semi-definite 3×3 matrix (only its lower triangle is
/// read), absolute error ≤ c·ε·λ_max (module doc).
#[cfg(test)]
pub(crate) fn sym_extremes3(a: &Matrix3<f64>) -> (f64, f64) {
    extremes::<3>(a.data.0)
}

/// (λ_min, λ_max) of a symmetric positive semi-definite 6×6 matrix (only its lower triangle is
/// read), absolute error ≤ c·ε·λ_max (module doc).
#[inline]
pub(crate) fn sym_extremes6(a: &Matrix6<f64>) -> (f64, f64) {
    extremes::<6>(a.data.0)
}

/// 2^k as an f64 for |k| ≤ 1022 (a normal number, built from its exponent bits).
#[inline]
pub(crate) fn pow2(k: i32) -> f64 {
    f64::from_bits(((1023 + k) as u64) << 52)
}

/// The binary exponent k of `amax` (clamped so that 2^-k and 2^k are normal): amax·2^-k lies
/// in [1/2, 2) for a normal amax. A NaN or infinity gives the clamp's top.
#[inline]
pub(crate) fn scale_exponent(amax: f64) -> i32 {
    ((((amax.to_bits() >> 52) & 0x7ff) as i32) - 1023).clamp(-1021, 1021)
}

/// The f64 edge of [`Extremes`] on an N×N array whose lower triangle (column-major: `m[j][i]`,
/// i ≥ j) holds the matrix: the Laguerre iteration, and the QR iteration where it leaves the
/// common path.
#[inline]
fn extremes<const N: usize>(m: [[f64; N]; N]) -> (f64, f64) {
    let rows: [[f64; N]; N] = std::array::from_fn(|i| std::array::from_fn(|j| m[j][i]));
    let mut ok = true;
    let mut x = Extremes::<f64, N>::new(&rows, &mut ok);
    for _ in 0..MAX_STEPS {
        x.step(&mut ok);
        if x.done() || !ok {
            break;
        }
    }
    x.resolved(&rows, ok)
}

/// Largest number of Laguerre steps per end. Linear convergence (an extreme eigenvalue within a
/// small gap of the next) keeps iterating: the convergence test is valid for it too, and 3-4
/// steps are typical. An iteration still running after this many leaves the common path (QR at
/// `f64`, the one-pose route in lanes).
pub const MAX_STEPS: usize = 16;

/// The extreme eigenvalues of a symmetric PSD matrix (row-major; its lower triangle, `m[i][j]`
/// with j ≤ i, is read) by the method of the module doc, in any lane type: exact power-of-two
/// scaling, Householder tridiagonalisation (GVL Algorithm 8.3.1), Gershgorin and Frobenius
/// bounds, then Laguerre's method on det(T - λI) from outside the spectrum at both ends
/// ([`Extremes::step`]). p, p' and p'' come from the three-term recurrence of the leading
/// principal minors, whose ratios are the pivots of the LDLᵀ factorisation of T - xI and whose
/// signs give the Sturm count (Wilkinson, *The Algebraic Eigenvalue Problem*, ch. 5; Parlett, *The
/// Symmetric Eigenvalue Problem*, ch. 3). For a polynomial with real roots Laguerre's iterates
/// from outside the roots converge monotonically to the nearest root, cubically if it is simple
/// (Wilkinson, ch. 7), linearly (ratio ≈ 0.28 for N = 6) if it is double.
///
/// A lane leaves the common path (`ok` cleared) for a non-finite or zero matrix, a split
/// tridiagonal matrix (a negligible sub-diagonal entry: multiple extreme eigenvalues, as at the
/// device's symmetric poses), a start inside the spectrum (not PSD to rounding), or no
/// convergence in [`MAX_STEPS`] steps; at `f64` [`Extremes::resolved`] then runs the QR iteration.
pub(crate) struct Extremes<T: Lane, const N: usize> {
    d: [T; N],
    e2: [T; N],
    tol: T,
    unscale: T,
    hi: End<T>,
    lo: End<T>,
}

impl<T: Lane, const N: usize> Extremes<T, N> {
    /// Scaling, tridiagonalisation, bounds and the starts of the iteration.
    #[inline(always)]
    #[allow(clippy::needless_range_loop)] // the subscripts of GVL's algorithms, kept for reading
    pub fn new(m: &[[T; N]; N], ok: &mut T::Mask) -> Self {
        let mut amax = T::ZERO;
        let mut finite = T::all_true();
        for (i, row) in m.iter().enumerate() {
            for x in &row[..=i] {
                finite &= x.is_finite();
                amax = amax.max(x.abs());
            }
        }
        *ok &= finite & amax.cmp_gt(T::ZERO);
        // Exact power-of-two scaling per lane: amax·2^-k in [1/2, 2) for a normal amax.
        let scale = amax.map(|a| pow2(-scale_exponent(a)));
        let unscale = amax.map(|a| pow2(scale_exponent(a)));
        let mut a = [[T::ZERO; N]; N];
        for i in 0..N {
            for j in 0..N {
                a[i][j] = (if j <= i { m[i][j] } else { m[j][i] }) * scale;
            }
        }
        let floor = T::splat(ABS_FLOOR) * amax * scale;
        // Householder tridiagonalisation: v = x + sign(x0)‖x‖ e₁ with (I - β v vᵀ) x =
        // -sign(x0)‖x‖ e₁ (GVL §5.1.2, the sign as in LAPACK's dlarfg, so that |v0| ≥ ‖x‖), left
        // unnormalised: vᵀv = 2‖x‖(‖x‖ + |x0|), so β = 2/vᵀv = 1/(sign(x0)‖x‖ v0), one division
        // (the divider bounds the kernel); a column whose part below the sub-diagonal has
        // squared norm ≤ floor² is left as is.
        let mut d = [T::ZERO; N];
        let mut e = [T::ZERO; N];
        for k in 0..N - 2 {
            d[k] = a[k][k];
            let x0 = a[k + 1][k];
            let mut sigma = T::ZERO;
            for row in a.iter().skip(k + 2) {
                sigma += row[k] * row[k];
            }
            let skip = sigma.cmp_le(floor * floor);
            let mu = (x0 * x0 + sigma).sqrt();
            let alpha = mu.copysign(x0);
            let v0 = x0 + alpha;
            let beta = T::select(skip, T::ZERO, T::ONE / (alpha * v0));
            let mut v = [T::ZERO; N];
            v[k + 1] = v0;
            for i in k + 2..N {
                v[i] = a[i][k];
            }
            e[k] = T::select(skip, x0, mu);
            // p = β A v, w = p - (β pᵀv / 2) v, A ← A - v wᵀ - w vᵀ on the trailing block.
            let mut p = [T::ZERO; N];
            let mut pv = T::ZERO;
            for i in k + 1..N {
                let mut s = T::ZERO;
                for j in k + 1..N {
                    s += a[i][j] * v[j];
                }
                p[i] = beta * s;
                pv += p[i] * v[i];
            }
            let half = T::splat(0.5) * beta * pv;
            let mut w = [T::ZERO; N];
            for i in k + 1..N {
                w[i] = p[i] - half * v[i];
            }
            for i in k + 1..N {
                for j in k + 1..N {
                    a[i][j] -= v[i] * w[j] + w[i] * v[j];
                }
            }
        }
        d[N - 2] = a[N - 2][N - 2];
        e[N - 2] = a[N - 1][N - 2];
        d[N - 1] = a[N - 1][N - 1];
        // Gershgorin bounds of the tridiagonal matrix, Frobenius norm, e ← e².
        let mut g_lo = T::splat(f64::INFINITY);
        let mut g_hi = T::splat(f64::NEG_INFINITY);
        let mut frob2 = T::ZERO;
        for i in 0..N {
            let left = if i > 0 { e[i - 1].abs() } else { T::ZERO };
            let right = if i + 1 < N { e[i].abs() } else { T::ZERO };
            g_lo = g_lo.min(d[i] - left - right);
            g_hi = g_hi.max(d[i] + left + right);
            frob2 += d[i] * d[i];
        }
        let mut e2 = [T::ZERO; N];
        for i in 0..N - 1 {
            e2[i] = e[i] * e[i];
            frob2 += T::splat(2.0) * e2[i];
        }
        // Frobenius norm ≥ λ_max; the factor keeps a rank-one matrix's start outside.
        let hi0 = g_hi.min(frob2.sqrt()) * T::splat(1.0 + 4.0 * f64::EPSILON);
        // A sub-diagonal entry |e| ≤ ε·hi0 splits the matrix (multiple extreme eigenvalues,
        // where Laguerre would converge only linearly): off the common path.
        let eps_hi = T::splat(f64::EPSILON) * hi0;
        for x in e2.iter().take(N - 1) {
            *ok &= x.cmp_gt(eps_hi * eps_hi);
        }
        Extremes {
            d,
            e2,
            tol: T::splat(0.5) * eps_hi,
            unscale,
            hi: End::start(hi0),
            lo: End::start(g_lo.max(T::ZERO)),
        }
    }

    /// One Laguerre step at each end.
    #[inline(always)]
    pub fn step(&mut self, ok: &mut T::Mask) {
        self.hi.advance(&self.d, &self.e2, -1.0, self.tol, ok);
        self.lo.advance(&self.d, &self.e2, 1.0, self.tol, ok);
    }

    /// Lanes where both ends have converged.
    #[inline(always)]
    pub fn done(&self) -> T::Mask {
        self.hi.done & self.lo.done
    }

    /// (λ_min, λ_max), unscaled.
    #[inline(always)]
    pub fn result(&self) -> (T, T) {
        (self.lo.x * self.unscale, self.hi.x * self.unscale)
    }
}

impl<const N: usize> Extremes<f64, N> {
    /// (λ_min, λ_max) at `f64` of the matrix `m` this was built from: the Laguerre result on
    /// the common path, else (0, 0) for a zero matrix, (NaN, NaN) for a non-finite one and the
    /// QR iteration on the tridiagonal matrix for the rest.
    pub fn resolved(&self, m: &[[f64; N]; N], on_path: bool) -> (f64, f64) {
        if on_path && self.done() {
            return self.result();
        }
        let mut amax = 0.0f64;
        for (i, row) in m.iter().enumerate() {
            for x in &row[..=i] {
                if !x.is_finite() {
                    return (f64::NAN, f64::NAN);
                }
                amax = amax.max(x.abs());
            }
        }
        if amax == 0.0 {
            return (0.0, 0.0);
        }
        let floor = ABS_FLOOR * amax * pow2(-scale_exponent(amax));
        let (mut d, mut e2) = (self.d, self.e2);
        if !qr_eigenvalues(&mut d, &mut e2, floor) {
            return (f64::NAN, f64::NAN);
        }
        let (mut lo, mut hi) = (d[0], d[0]);
        for &x in &d[1..] {
            lo = lo.min(x);
            hi = hi.max(x);
        }
        (lo * self.unscale, hi * self.unscale)
    }
}

/// Three iterations advanced together (the 6×6 and two 3×3 Gram matrices of the indices):
/// independent work for the processor to overlap instead of three dependent chains in turn.
/// A lane that leaves the common path in any of them is cleared in `ok` and stops in all.
#[inline(always)]
pub(crate) fn iterate_together<T: Lane>(
    six: &mut Extremes<T, 6>,
    t3: &mut Extremes<T, 3>,
    r3: &mut Extremes<T, 3>,
    ok: &mut T::Mask,
) {
    for _ in 0..MAX_STEPS {
        six.step(ok);
        t3.step(ok);
        r3.step(ok);
        if ((six.done() & t3.done() & r3.done()) | !*ok).all() {
            break;
        }
    }
}

/// One end of the Laguerre iteration.
struct End<T: Lane> {
    x: T,
    /// The last iterate known to lie outside the spectrum.
    valid: T,
    /// The last step's size (NaN before the first).
    step: T,
    shrinking: T::Mask,
    done: T::Mask,
}

impl<T: Lane> End<T> {
    #[inline(always)]
    fn start(x: T) -> End<T> {
        End {
            x,
            valid: x,
            step: T::splat(f64::NAN),
            shrinking: !T::all_true(),
            done: !T::all_true(),
        }
    }

    /// One step, `sign` = +1 below the spectrum and -1 above: Laguerre's step
    /// x - n/(G ± √((n-1)(nH - G²))) (G = p'/p = Σ 1/(x - λ_i), H = G² - p''/p, the sign that
    /// of G) from outside; an iterate that crossed the eigenvalue (by rounding only: exact
    /// iterates never do) ends the iteration if the steps were already shrinking superlinearly
    /// or Newton's distance |p/p'| from it to the eigenvalue is ≤ tol, else is bisected back
    /// towards the last valid iterate until that interval is ≤ tol. A start inside the spectrum
    /// clears the lane in `ok`. (Measured on 200 000 poses of the bench's box: the Newton test
    /// took the lane groups that reach the step bound, and go to the `f64` route, from 198 to 0,
    /// and the mean number of steps per group from 4.75 to 4.17.)
    #[inline(always)]
    fn advance<const N: usize>(
        &mut self,
        d: &[T; N],
        e2: &[T; N],
        sign: f64,
        tol: T,
        ok: &mut T::Mask,
    ) {
        let active = !self.done & *ok;
        if active.none() {
            return;
        }
        let x = self.x;
        // p_k = (d_k - x) p_{k-1} - e2_{k-1} p_{k-2} and its derivatives; every pivot
        // p_k/p_{k-1} has the sign `sign` outside the spectrum.
        let (mut p0, mut p1) = (T::ONE, d[0] - x);
        let (mut dp0, mut dp1) = (T::ZERO, -T::ONE);
        let (mut ddp0, mut ddp1) = (T::ZERO, T::ZERO);
        let mut sg = sign;
        let mut outside = (p1 * T::splat(sg)).cmp_gt(T::ZERO);
        for k in 1..N {
            let c = d[k] - x;
            let e = e2[k - 1];
            let p2 = c * p1 - e * p0;
            let dp2 = c * dp1 - p1 - e * dp0;
            let ddp2 = c * ddp1 - T::splat(2.0) * dp1 - e * ddp0;
            sg *= sign;
            outside &= (p2 * T::splat(sg)).cmp_gt(T::ZERO);
            (p0, p1, dp0, dp1, ddp0, ddp1) = (p1, p2, dp1, dp2, ddp1, ddp2);
        }
        // With G = p'/p and H = G² - p''/p, nH - G² = ((n-1)p'² - n p p'')/p², so the step
        // n/(G ± √((n-1)(nH - G²))) is n p/(p' ± √((n-1)((n-1)p'² - n p p''))), the sign that of
        // p' (= that of G times that of p): one division and one square root (the divider, shared
        // by both, bounds the kernel: callgrind counted 112 divisions and 58 square roots of
        // four lanes per pose group before, this loop's three of them per end and step).
        let good = outside & (dp1 * p1 * T::splat(sign)).cmp_lt(T::ZERO);
        let n = T::splat(N as f64);
        let nm1 = T::splat(N as f64 - 1.0);
        let disc = sqrt_pos(nm1 * (nm1 * dp1 * dp1 - n * p1 * ddp1));
        let step = n * p1 / (dp1 + disc.copysign(dp1));
        let astep = step.abs();
        let prev = self.step;
        let half_prev = T::splat(0.5) * prev;
        // Converged: the step is ≤ tol, or the steps shrink at least geometrically (ratio
        // ρ = step/prev ≤ 1/2) and the remaining ≤ step·ρ/(1-ρ) ≤ 2 tol; and, one step sooner,
        // when they shrink at least quadratically (ρ ≤ 1/2, remaining ≤ step·ρ², Laguerre's
        // iterates converge cubically to a simple root) to ≤ tol.
        let geometric = astep.cmp_le(half_prev);
        let conv = astep.cmp_le(tol)
            | (geometric & (astep * astep).cmp_le(tol * prev))
            | (geometric & (astep * astep * astep).cmp_le(tol * prev * prev));
        let upd = active & good;
        // A crossing: rounding noise (done), the start itself (off the path), or bisect.
        let crossed = active & !good;
        let start = crossed & x.cmp_eq(self.valid);
        // Newton's distance to the eigenvalue, |p/p'|, within tol: a crossing by rounding of an
        // iterate that is already there.
        let newton_close = p1.abs().cmp_le(tol * dp1.abs());
        let noise = crossed & !start & (self.shrinking | newton_close);
        let bisect = crossed & !start & !(self.shrinking | newton_close);
        let half = T::splat(0.5) * (x - self.valid);
        let close = half.abs().cmp_le(tol);
        *ok &= !start;
        self.done |= (upd & conv) | noise | (bisect & close);
        let bisected = T::select(close, self.valid, self.valid + half);
        self.x = T::select(upd, x - step, T::select(bisect, bisected, x));
        self.valid = T::select(upd, x, self.valid);
        self.shrinking = (upd & geometric) | (!upd & self.shrinking);
        self.step = T::select(upd, astep, prev);
    }
}

/// Eigenvalues of the symmetric tridiagonal matrix with diagonal d and squared sub-diagonal
/// e2, in place in d, by the square-root-free QR iteration of Pal, Walker and Kahan
/// (Parlett, *The Symmetric Eigenvalue Problem*, §8.15) with the Wilkinson
/// shift of GVL Algorithm 8.3.2 and deflation when |e_i| ≤ ε(|d_i| + |d_{i+1}|) + floor
/// (GVL §8.3.5); 2×2 blocks are solved in closed form. Returns false if it did not converge
/// within the step bound.
#[inline]
fn qr_eigenvalues<const N: usize>(d: &mut [f64; N], e2: &mut [f64; N], floor: f64) -> bool {
    let eps2 = f64::EPSILON * f64::EPSILON;
    let floor2 = floor * floor;
    let negligible = |d: &[f64; N], e2: &[f64; N], i: usize| {
        let g = d[i].abs() + d[i + 1].abs();
        e2[i] <= eps2 * g * g + floor2
    };
    let mut steps = 0;
    let mut hi = N.saturating_sub(1);
    while hi > 0 {
        if negligible(d, e2, hi - 1) {
            hi -= 1;
            continue;
        }
        // Unreduced block [lo, hi].
        let mut lo = hi - 1;
        while lo > 0 && !negligible(d, e2, lo - 1) {
            lo -= 1;
        }
        if lo + 1 == hi {
            // 2×2 block [[a, b], [b, c]]: (a+c)/2 ± sqrt(((a-c)/2)² + b²); no underflow since
            // b² > floor² and the entries are O(1).
            let (a, c) = (d[lo], d[hi]);
            let mean = 0.5 * (a + c);
            let half = 0.5 * (a - c);
            let r = (half * half + e2[lo]).sqrt();
            d[lo] = mean + r;
            d[hi] = mean - r;
            e2[lo] = 0.0;
            hi = lo;
            continue;
        }
        steps += 1;
        if steps > MAX_STEPS_PER_EIGENVALUE * N {
            return false;
        }
        // Wilkinson shift: the eigenvalue of the trailing 2×2 closer to d[hi].
        let half = 0.5 * (d[hi - 1] - d[hi]);
        let bb = e2[hi - 1];
        let r = (half * half + bb).sqrt();
        let sigma = d[hi] - bb / (half + r.copysign(half));
        // One QR step on T - σI from the top, carrying the squared cosine and sine of each
        // rotation, γ (the rotated shifted diagonal entry) and p = γ²/c² (the squared pivot),
        // so that no square root is needed. With r = p + b² and w = p(α - σ) - b²γ_old one
        // has c² = p/r, s² = b²/r, γ = w/r and the next p = w²/(r·p): a single division.
        let (mut c2, mut s2) = (1.0, 0.0);
        let mut gamma = d[lo] - sigma;
        let mut p = gamma * gamma;
        for i in lo..hi {
            let bb = e2[i];
            let r = p + bb;
            if i > lo {
                e2[i - 1] = s2 * r;
            }
            let alpha = d[i + 1];
            let old_gamma = gamma;
            let w = p * (alpha - sigma) - bb * old_gamma;
            let rp = r * p;
            if rp > SAFE_PRODUCT {
                let inv = 1.0 / rp;
                let pinv = p * inv;
                c2 = p * pinv;
                s2 = bb * pinv;
                gamma = w * pinv;
                p = w * w * inv;
            } else {
                // p tiny or zero: the same with two divisions, and p = c²_old b² if c² = 0.
                let old_c2 = c2;
                c2 = p / r;
                s2 = bb / r;
                gamma = w / r;
                p = if p != 0.0 {
                    gamma * gamma / c2
                } else {
                    old_c2 * bb
                };
            }
            d[i] = old_gamma + (alpha - gamma);
        }
        e2[hi - 1] = s2 * p;
        d[hi] = sigma + gamma;
    }
    d.iter().all(|x| !x.is_nan())
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, SMatrix};
    use rand::rngs::StdRng;
    use rand::{Rng, SeedableRng};

    /// Allowed absolute error, in units of ε·λ_max, where the reference is exact (diagonal and
    /// rank-one matrices).
    const C: f64 = 8.0;
    /// Allowed difference, in units of ε·λ_max, from references that are themselves off by a
    /// few ε·λ_max: the spectrum a matrix was built from (forming Q diag Qᵀ rounds) and
    /// nalgebra's `symmetric_eigenvalues` (off by up to 10 against 40-digit eigenvalues).
    const C_REF: f64 = 16.0;

    /// Random orthogonal N×N matrix: Q of the QR factorisation of a Gaussian-like matrix.
    fn orthogonal<const N: usize>(rng: &mut StdRng) -> SMatrix<f64, N, N> {
        let g = DMatrix::<f64>::from_fn(N, N, |_, _| {
            rng.gen::<f64>() + rng.gen::<f64>() + rng.gen::<f64>() - 1.5
        });
        SMatrix::from_column_slice(g.qr().q().as_slice())
    }

    /// Q diag(λ) Qᵀ, exactly symmetrised.
    fn with_spectrum<const N: usize>(
        q: &SMatrix<f64, N, N>,
        lambda: &[f64; N],
    ) -> SMatrix<f64, N, N> {
        let mut a =
            q * SMatrix::<f64, N, N>::from_diagonal(&lambda.to_owned().into()) * q.transpose();
        for j in 0..N {
            for i in 0..j {
                a[(i, j)] = a[(j, i)];
            }
        }
        a
    }

    fn extremes_n<const N: usize>(a: &SMatrix<f64, N, N>) -> (f64, f64) {
        extremes::<N>(a.data.0)
    }

    /// Worst error of (λ_min, λ_max) against `reference`, in units of ε·λ_max.
    fn error<const N: usize>(a: &SMatrix<f64, N, N>, reference: (f64, f64)) -> f64 {
        let (lo, hi) = extremes_n(a);
        assert!(lo.is_finite() && hi.is_finite(), "{lo} {hi} for {a}");
        assert!(lo <= hi);
        let lmax = reference.1.abs().max(f64::MIN_POSITIVE);
        ((lo - reference.0).abs()).max((hi - reference.1).abs()) / (f64::EPSILON * lmax)
    }

    fn nalgebra_reference<const N: usize>(a: &SMatrix<f64, N, N>) -> (f64, f64) {
        let ev = DMatrix::from_column_slice(N, N, a.as_slice()).symmetric_eigenvalues();
        (ev.min(), ev.max())
    }

    /// Spectra: random with log-uniform condition number up to 1e12, with exact repeats,
    /// with zeros; the exact extremes are those of λ (up to the ~ε·λ_max of forming A).
    fn random_spectrum<const N: usize>(rng: &mut StdRng, case: usize) -> [f64; N] {
        let cond = 10f64.powf(rng.gen_range(0.0..12.0));
        let mut l = [0.0; N];
        for x in l.iter_mut() {
            *x = cond.powf(-rng.gen::<f64>());
        }
        l[0] = 1.0;
        l[N - 1] = 1.0 / cond;
        match case % 5 {
            0 => {}
            // double / triple eigenvalues (at the top, bottom or middle)
            1 => l[1] = l[0],
            2 => {
                l[N - 2] = l[N - 1];
                l[N - 3] = l[N - 1];
            }
            3 => {
                let v = l[1];
                l.iter_mut().skip(1).take(N - 1).for_each(|x| *x = v);
                l[N - 1] = 1.0 / cond;
            }
            // singular
            _ => l[N - 1] = 0.0,
        }
        l
    }

    fn random_suite<const N: usize>(seed: u64, count: usize) -> (f64, f64) {
        let mut rng = StdRng::seed_from_u64(seed);
        let (mut worst_exact, mut worst_nalgebra) = (0.0f64, 0.0f64);
        for case in 0..count {
            let l = random_spectrum::<N>(&mut rng, case);
            let q = orthogonal::<N>(&mut rng);
            let scale = [1.0, 1e-150, 1e150, 3.7e-7, 2.1e5][case % 7 % 5];
            let ls = l.map(|x| x * scale);
            let a = with_spectrum(&q, &ls);
            let lo = ls.iter().cloned().fold(f64::INFINITY, f64::min);
            let hi = ls.iter().cloned().fold(0.0, f64::max);
            worst_exact = worst_exact.max(error(&a, (lo, hi)));
            worst_nalgebra = worst_nalgebra.max(error(&a, nalgebra_reference(&a)));
        }
        (worst_exact, worst_nalgebra)
    }

    #[test]
    fn random_spd_3x3() {
        let (exact, nalg) = random_suite::<3>(3, 20_000);
        eprintln!("3x3: max error / (ε λmax): {exact:.2} vs spectrum, {nalg:.2} vs nalgebra");
        assert!(exact <= C_REF && nalg <= C_REF, "{exact} {nalg}");
    }

    #[test]
    fn random_spd_6x6() {
        let (exact, nalg) = random_suite::<6>(6, 20_000);
        eprintln!("6x6: max error / (ε λmax): {exact:.2} vs spectrum, {nalg:.2} vs nalgebra");
        assert!(exact <= C_REF && nalg <= C_REF, "{exact} {nalg}");
    }

    #[test]
    fn gram_matrices_match_singular_values() {
        let mut rng = StdRng::seed_from_u64(11);
        let mut worst = 0.0f64;
        for case in 0..5000 {
            // 6×6 with graded columns (like [G_u^A][S]⁻¹) and 3×6 rows of its inverse.
            let m = SMatrix::<f64, 6, 6>::from_fn(|_, j| {
                (rng.gen::<f64>() - 0.5) * if j >= 3 { 6.7 } else { 1.0 }
            });
            let m = if case % 3 == 0 {
                // nearly singular: shrink one singular value
                let svd = m.svd(true, true);
                let mut s = svd.singular_values;
                s[5] *= 10f64.powf(-rng.gen_range(0.0..6.0));
                svd.u.unwrap() * SMatrix::<f64, 6, 6>::from_diagonal(&s) * svd.v_t.unwrap()
            } else {
                m
            };
            let sv = m.singular_values();
            let smax2 = sv.max() * sv.max();
            let (lo, hi) = sym_extremes6(&(m.transpose() * m));
            let err = (lo - sv.min().powi(2)).abs().max((hi - smax2).abs());
            worst = worst.max(err / (f64::EPSILON * smax2));
            let r = m.fixed_rows::<3>(3 * (case % 2)).into_owned();
            let sv = r.singular_values();
            let smax2 = sv.max() * sv.max();
            let (lo, hi) = sym_extremes3(&(r * r.transpose()));
            let err = (lo - sv.min().powi(2)).abs().max((hi - smax2).abs());
            worst = worst.max(err / (f64::EPSILON * smax2));
        }
        eprintln!("Gram vs SVD: max |λ - σ²| / (ε σmax²): {worst:.2}");
        // Forming the Gram matrix adds up to ~n·ε·σmax² to the eigenvalue error.
        assert!(worst <= C_REF, "{worst}");
    }

    #[test]
    fn clustered_extremes_6x6() {
        // Extreme eigenvalues in tight clusters (gaps 1e-2 … 1e-14 of λ_max), where the
        // Laguerre iteration of the fast path converges slowly or crosses by rounding.
        let mut rng = StdRng::seed_from_u64(17);
        let mut worst = 0.0f64;
        for case in 0..20_000 {
            let gap = 10f64.powf(-rng.gen_range(2.0..14.0));
            let cond = 10f64.powf(rng.gen_range(0.0..12.0));
            let mut l = [0.0; 6];
            for x in l.iter_mut() {
                *x = cond.powf(-rng.gen::<f64>());
            }
            l[0] = 1.0;
            l[1] = 1.0 - gap * rng.gen::<f64>();
            l[5] = 1.0 / cond;
            l[4] = l[5] * (1.0 + gap * rng.gen::<f64>() * if case % 2 == 0 { 1.0 } else { cond });
            let q = orthogonal::<6>(&mut rng);
            let a = with_spectrum(&q, &l);
            let lo = l.iter().cloned().fold(f64::INFINITY, f64::min);
            worst = worst.max(error(&a, (lo, 1.0)));
        }
        eprintln!("6x6 clusters: max error / (ε λmax): {worst:.2}");
        assert!(worst <= C_REF, "{worst}");
    }

    #[test]
    fn diagonal_zero_and_repeated() {
        assert_eq!(sym_extremes6(&Matrix6::zeros()), (0.0, 0.0));
        assert_eq!(sym_extremes3(&Matrix3::zeros()), (0.0, 0.0));
        assert_eq!(sym_extremes6(&Matrix6::identity()), (1.0, 1.0));
        assert_eq!(
            sym_extremes3(&(Matrix3::identity() * 1e-300)),
            (1e-300, 1e-300)
        );
        let d6 = Matrix6::from_diagonal(&nalgebra::Vector6::new(3.0, 1e-12, 7.0, 0.0, 2.0, 7.0));
        assert_eq!(sym_extremes6(&d6), (0.0, 7.0));
        let d3 = Matrix3::from_diagonal(&nalgebra::Vector3::new(2.0, 5e-9, 2.0));
        assert_eq!(sym_extremes3(&d3), (5e-9, 2.0));
        // Rank one: v vᵀ.
        let v = nalgebra::Vector6::new(1.0, -2.0, 3.0, 0.5, 0.0, 1e-3);
        let (lo, hi) = sym_extremes6(&(v * v.transpose()));
        let n2 = v.norm_squared();
        assert!(lo.abs() <= C * f64::EPSILON * n2 && (hi - n2).abs() <= C * f64::EPSILON * n2);
        // Exact multiples of the identity plus rank one (a double and a quintuple eigenvalue).
        let a = Matrix6::identity() * 2.0 + v * v.transpose();
        let (lo, hi) = sym_extremes6(&a);
        assert!((lo - 2.0).abs() <= C * f64::EPSILON * (2.0 + n2));
        assert!((hi - 2.0 - n2).abs() <= C * f64::EPSILON * (2.0 + n2));
        // Subnormal and near-overflow scales.
        for s in [1e-310, 1e-150, 1e150, 1e306] {
            let (lo, hi) = sym_extremes3(&(d3 * s));
            assert!(
                (lo - 5e-9 * s).abs() <= C * f64::EPSILON * 2.0 * s,
                "{s} {lo}"
            );
            assert!(
                (hi - 2.0 * s).abs() <= C * f64::EPSILON * 2.0 * s,
                "{s} {hi}"
            );
        }
    }

    #[test]
    fn non_finite_input_gives_nan() {
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            for (i, j) in [(0, 0), (3, 1), (5, 5), (1, 4)] {
                let mut a = Matrix6::identity();
                a[(i, j)] = bad;
                a[(j, i)] = bad;
                let (lo, hi) = sym_extremes6(&a);
                assert!(lo.is_nan() && hi.is_nan());
                // The caller's admissibility test fails.
                assert!(!(lo > 0.0 && hi.is_finite()));
                let mut b = Matrix3::identity();
                b[(i % 3, j % 3)] = bad;
                b[(j % 3, i % 3)] = bad;
                let (lo, hi) = sym_extremes3(&b);
                assert!(lo.is_nan() && hi.is_nan());
            }
        }
    }

    #[test]
    fn indefinite_and_unsymmetric_input_stays_finite() {
        // Not PSD (outside the contract), but still finite eigenvalues from the lower triangle.
        let mut rng = StdRng::seed_from_u64(5);
        for _ in 0..2000 {
            let a = Matrix6::from_fn(|_, _| rng.gen::<f64>() - 0.5);
            let (lo, hi) = sym_extremes6(&a);
            let sym = a.lower_triangle() + a.lower_triangle().transpose()
                - Matrix6::from_diagonal(&a.diagonal());
            let ev = sym.symmetric_eigenvalues();
            let tol = C_REF * f64::EPSILON * ev.amax();
            assert!(
                (lo - ev.min()).abs() <= tol && (hi - ev.max()).abs() <= tol,
                "{lo} {hi} {ev}"
            );
        }
    }
}
