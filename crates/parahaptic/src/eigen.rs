//! Extreme eigenvalues (λ_min, λ_max) of small symmetric positive semi-definite matrices,
//! eigenvalues only, for the singular values of the local indices ([`crate::indices`]).
//!
//! Method (both sizes): the matrix is scaled by an exact power of two so that its largest entry
//! lies in [1/2, 2), reduced to tridiagonal form by Householder reflections (Golub & Van Loan,
//! *Matrix Computations*, 4th ed., Algorithm 8.3.1), and the tridiagonal matrix is diagonalised
//! by symmetric QR steps with the Wilkinson shift (GVL Algorithm 8.3.2) in the square-root-free
//! form of Pal, Walker and Kahan (Parlett, *The Symmetric Eigenvalue Problem*, §8.15) on its
//! diagonal and squared sub-diagonal only, with deflation of negligible sub-diagonal entries
//! (GVL §8.3.5) and the last 2×2 blocks solved in closed form. No eigenvectors are formed.
//! The QR iteration is preceded by a faster path that finds only the two extremes, by
//! Laguerre's method on det(T - λI) from outside the spectrum (`newton_extremes`, typically
//! 3-4 steps per end); QR runs only if that path gives up (multiple extreme eigenvalues, e.g.
//! at the device's axially symmetric poses, where it costs ~0.1-0.25 µs more than QR alone).
//! Cost (2.6 GHz Xeon, general device poses): ~0.15-0.19 µs for 3×3 (0.21 by QR alone) and
//! ~0.40 µs for 6×6 (0.69 by QR alone) against 0.34 and 1.45 µs for nalgebra's
//! `symmetric_eigenvalues`.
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

use nalgebra::{Matrix3, Matrix6};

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
#[inline]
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

/// The scaling, tridiagonalisation and QR iteration of the module doc on an N×N array whose
/// lower triangle (column-major: `m[j][i]`, i ≥ j) holds the matrix.
#[inline]
fn extremes<const N: usize>(m: [[f64; N]; N]) -> (f64, f64) {
    // Largest |a_ij| of the lower triangle; a NaN or infinity anywhere fails the finite test.
    let mut amax = 0.0f64;
    let mut finite = true;
    for (j, col) in m.iter().enumerate() {
        for &x in &col[j..] {
            finite &= x.is_finite();
            amax = amax.max(x.abs());
        }
    }
    if !finite {
        return (f64::NAN, f64::NAN);
    }
    if amax == 0.0 {
        return (0.0, 0.0);
    }
    // Exact power-of-two scaling: amax·2^-k in [1/2, 2) for normal amax (clamped so both 2^-k
    // and 2^k stay normal; a subnormal amax is then only scaled up to ≥ 2^-53, which is
    // harmless since all tolerances below are relative to the scaled amax).
    let k = scale_exponent(amax);
    let (scale, unscale) = (pow2(-k), pow2(k));
    let mut a = [[0.0f64; N]; N];
    for j in 0..N {
        for i in j..N {
            let x = m[j][i] * scale;
            a[j][i] = x;
            a[i][j] = x;
        }
    }
    let floor = ABS_FLOOR * amax * scale;
    let (mut d, mut e) = tridiagonalise(&mut a, floor);
    // Gershgorin bounds of the tridiagonal matrix, then e ← e².
    let (mut g_lo, mut g_hi) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut frob2 = 0.0;
    for i in 0..N {
        let left = if i > 0 { e[i - 1].abs() } else { 0.0 };
        let right = if i + 1 < N { e[i].abs() } else { 0.0 };
        g_lo = g_lo.min(d[i] - left - right);
        g_hi = g_hi.max(d[i] + left + right);
        frob2 += d[i] * d[i];
    }
    for x in e.iter_mut().take(N.saturating_sub(1)) {
        *x *= *x;
        frob2 += 2.0 * *x;
    }
    // Frobenius norm ≥ λ_max; the factor keeps a rank-one matrix's start outside.
    let hi0 = g_hi.min(frob2.sqrt()) * (1.0 + 4.0 * f64::EPSILON);
    if let Some((lo, hi)) = newton_extremes(&d, &e, g_lo, hi0) {
        return (lo * unscale, hi * unscale);
    }
    if !qr_eigenvalues(&mut d, &mut e, floor) {
        return (f64::NAN, f64::NAN);
    }
    let (mut lo, mut hi) = (d[0], d[0]);
    for &x in &d[1..] {
        lo = lo.min(x);
        hi = hi.max(x);
    }
    (lo * unscale, hi * unscale)
}

/// Largest number of Laguerre steps per extreme eigenvalue before falling back to QR (3-4 are
/// typical; slow convergence is detected and handed to QR after three).
const MAX_NEWTON_STEPS: usize = 8;

/// (λ_min, λ_max) of the symmetric tridiagonal matrix with diagonal d and squared sub-diagonal
/// e2 (e2[N-1] unused) by Laguerre's method on its characteristic polynomial p(x) = det(T - xI)
/// from outside the spectrum: from an upper bound `hi0` down to λ_max and from a lower bound
/// (0 for a PSD matrix, else the Gershgorin bound `lo0`) up to λ_min. p, p' and p'' come from
/// the three-term recurrence of the leading principal minors, whose ratios are the pivots of
/// the LDLᵀ factorisation of T - xI and whose signs give the Sturm count (Wilkinson, *The
/// Algebraic Eigenvalue Problem*, ch. 5, Sturm sequences of tridiagonal matrices; Parlett, *The
/// Symmetric Eigenvalue Problem*, ch. 3). For a polynomial with real roots Laguerre's iterates
/// from outside the roots converge monotonically to the nearest root, cubically if it is simple
/// (Wilkinson, ch. 7, Laguerre's method), linearly (ratio ≈ 0.28 for N = 6) if it is double.
/// The matrix is first split at negligible sub-diagonal entries (blocks of 1 and 2 in closed
/// form). Converged when a step is ≤ ε·hi0/2 or the steps shrink geometrically to that size; an
/// iterate that lands beyond the eigenvalue (by rounding only) ends the iteration once the
/// steps shrink superlinearly, else is bisected back. Returns None, and the caller runs QR, if
/// a start is inside the spectrum, the steps shrink by less than 1/5 after the first two
/// (linear convergence to a multiple or tightly clustered extreme eigenvalue, as at the
/// device's symmetric poses) or the step bound is hit. Measured error: as QR's (module doc),
/// ≤ 9.5 ε·λ_max on clustered extremes.
#[inline]
fn newton_extremes<const N: usize>(
    d: &[f64; N],
    e2: &[f64; N],
    lo0: f64,
    hi0: f64,
) -> Option<(f64, f64)> {
    // Split at sub-diagonal entries |e| ≤ ε·hi0 (a perturbation ≤ ε·hi0 ≤ √N ε λ_max): an
    // unreduced tridiagonal matrix has simple eigenvalues, and the multiple eigenvalues of
    // symmetric poses show up as such splits, where Laguerre would converge only linearly.
    let split2 = (f64::EPSILON * hi0) * (f64::EPSILON * hi0);
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut a = 0;
    for b in 0..N {
        if b + 1 == N || e2[b] <= split2 {
            let (l, h) = if a == b {
                (d[a], d[a])
            } else if a + 1 == b {
                // 2×2 block in closed form, as in the QR iteration.
                let mean = 0.5 * (d[a] + d[b]);
                let half = 0.5 * (d[a] - d[b]);
                let r = (half * half + e2[a]).sqrt();
                (mean - r, mean + r)
            } else {
                block_extremes(&d[a..=b], &e2[a..b], lo0, hi0)?
            };
            lo = lo.min(l);
            hi = hi.max(h);
            a = b + 1;
        }
    }
    Some((lo, hi))
}

/// [`newton_extremes`] on one unreduced block (d: diagonal, e2: its n - 1 squared sub-diagonal
/// entries).
#[inline(always)]
fn block_extremes(d: &[f64], e2: &[f64], lo0: f64, hi0: f64) -> Option<(f64, f64)> {
    // p'/p and p''/p at x for p(x) = det(T - xI) by the three-term recurrence of the leading
    // minors p_k = (d_k - x) p_{k-1} - e2_{k-1} p_{k-2} (the pivots are q_k = p_k/p_{k-1}),
    // and `ok` if every q_k has the sign `sign`.
    #[inline(always)]
    fn eval(d: &[f64], e2: &[f64], x: f64, sign: f64) -> (f64, f64, bool) {
        let (mut p0, mut p1) = (1.0, d[0] - x);
        let (mut dp0, mut dp1) = (0.0, -1.0);
        let (mut ddp0, mut ddp1) = (0.0, 0.0);
        let mut ok = p1 * sign > 0.0;
        let mut sg = sign;
        for k in 1..d.len() {
            let c = d[k] - x;
            let e = e2[k - 1];
            let p2 = c * p1 - e * p0;
            let dp2 = c * dp1 - p1 - e * dp0;
            let ddp2 = c * ddp1 - 2.0 * dp1 - e * ddp0;
            sg *= sign;
            ok &= p2 * sg > 0.0;
            (p0, p1, dp0, dp1, ddp0, ddp1) = (p1, p2, dp1, dp2, ddp1, ddp2);
        }
        let inv = 1.0 / p1;
        (dp1 * inv, ddp1 * inv, ok)
    }
    // Laguerre's step from outside the spectrum (G = p'/p = Σ 1/(x - λ_i), H = G² - p''/p):
    // x - n/(G ± √((n-1)(nH - G²))), the sign that of G.
    #[inline(always)]
    fn laguerre(n: f64, g: f64, pp: f64) -> f64 {
        let h = g * g - pp;
        let disc = ((n - 1.0) * (n * h - g * g)).max(0.0).sqrt();
        n / (g + disc.copysign(g))
    }
    // Converged when the step is ≤ tol, or the steps shrink at least geometrically (ratio
    // ρ ≤ 1/2) and the remaining distance, ≤ step·ρ/(1 - ρ), is ≤ 2·tol.
    #[inline(always)]
    fn converged(step: f64, prev: f64, tol: f64) -> bool {
        step <= tol || (step <= 0.5 * prev && step * step <= tol * prev)
    }
    // One end: the iterate x, the last iterate known to lie outside the spectrum, the last
    // Laguerre step and whether the iteration has converged.
    struct End {
        x: f64,
        valid: f64,
        step: f64,
        shrinking: bool,
        done: bool,
        count: u32,
    }
    impl End {
        // Still in the first steps from the start, which may shrink slowly.
        #[inline(always)]
        fn done_early(&self) -> bool {
            self.count < 2
        }
    }
    // Steps shrinking by less than this factor after the first two mean linear convergence.
    const SLOW: f64 = 0.2;
    // One step at end `e`, `sign` = +1 below the spectrum and -1 above. An iterate that
    // crossed the eigenvalue (by rounding: exact iterates never do) is accepted if the steps
    // were already shrinking superlinearly, else replaced by the midpoint between it and the
    // last valid one, until that interval is below tol. Returns false if the start itself is
    // inside the spectrum.
    #[inline(always)]
    fn advance(end: &mut End, d: &[f64], e2: &[f64], sign: f64, tol: f64) -> Result<(), bool> {
        let (g, pp, ok) = eval(d, e2, end.x, sign);
        if ok && g * sign < 0.0 {
            let step = laguerre(d.len() as f64, g, pp);
            end.valid = end.x;
            end.x -= step;
            let step = step.abs();
            end.done = converged(step, end.step, tol);
            if !end.done && step > SLOW * end.step && !end.done_early() {
                // Linear convergence: a multiple or tightly clustered extreme eigenvalue.
                return Err(true);
            }
            end.shrinking = step <= 0.5 * end.step;
            end.step = step;
            end.count += 1;
        } else if end.x == end.valid {
            return Err(false);
        } else if end.shrinking {
            // Crossed after a step in the superlinear phase: the crossing is rounding noise
            // around the eigenvalue.
            end.done = true;
        } else {
            let half = 0.5 * (end.x - end.valid);
            if half.abs() <= tol {
                end.x = end.valid;
                end.done = true;
            } else {
                end.x = end.valid + half;
            }
        }
        Ok(())
    }
    let tol = 0.5 * f64::EPSILON * hi0;
    let mut hi = End {
        x: hi0,
        valid: hi0,
        step: f64::NAN,
        shrinking: false,
        done: false,
        count: 0,
    };
    let mut lo = End {
        x: lo0.max(0.0),
        valid: lo0.max(0.0),
        step: f64::NAN,
        shrinking: false,
        done: false,
        count: 0,
    };
    let mut lo_restarted = lo0 >= 0.0;
    for _ in 0..MAX_NEWTON_STEPS {
        if !hi.done && advance(&mut hi, d, e2, -1.0, tol).is_err() {
            return None;
        }
        if !lo.done {
            match advance(&mut lo, d, e2, 1.0, tol) {
                Ok(()) => {}
                Err(false) if !lo_restarted => {
                    // 0 is not below the spectrum (not PSD to rounding): start at Gershgorin.
                    lo_restarted = true;
                    lo.x = lo0;
                    lo.valid = lo0;
                }
                Err(_) => return None,
            }
        }
        if hi.done && lo.done {
            return Some((lo.x, hi.x));
        }
    }
    None
}

/// Householder tridiagonalisation of a symmetric matrix (GVL Algorithm 8.3.1), in place on the
/// full array; returns its diagonal d and sub-diagonal e (e[N-1] unused). A column whose part
/// below the sub-diagonal has squared norm ≤ floor² is left as is (a perturbation ≤ floor).
#[inline]
fn tridiagonalise<const N: usize>(a: &mut [[f64; N]; N], floor: f64) -> ([f64; N], [f64; N]) {
    let mut d = [0.0; N];
    let mut e = [0.0; N];
    for k in 0..N.saturating_sub(2) {
        d[k] = a[k][k];
        let x0 = a[k][k + 1];
        let sigma: f64 = a[k][k + 2..].iter().map(|x| x * x).sum();
        if sigma <= floor * floor {
            e[k] = x0;
            continue;
        }
        // Householder vector v (v[k+1] = 1) with (I - β v vᵀ) x = -sign(x0)‖x‖ e₁ (GVL §5.1.2
        // with the sign chosen as in LAPACK's dlarfg, so that |v0| ≥ ‖x‖ and |v_i| ≤ 1).
        let mu = (x0 * x0 + sigma).sqrt();
        let v0 = x0 + mu.copysign(x0);
        let beta = 2.0 * v0 * v0 / (sigma + v0 * v0);
        let inv_v0 = 1.0 / v0;
        let mut v = [0.0; N];
        v[k + 1] = 1.0;
        for i in k + 2..N {
            v[i] = a[k][i] * inv_v0;
        }
        e[k] = mu;
        // p = β A v, w = p - (β pᵀv / 2) v, A ← A - v wᵀ - w vᵀ on the trailing block.
        let mut p = [0.0; N];
        let mut pv = 0.0;
        for i in k + 1..N {
            let mut s = 0.0;
            for j in k + 1..N {
                s += a[j][i] * v[j];
            }
            p[i] = beta * s;
            pv += p[i] * v[i];
        }
        let half = 0.5 * beta * pv;
        let mut w = [0.0; N];
        for i in k + 1..N {
            w[i] = p[i] - half * v[i];
        }
        for j in k + 1..N {
            for i in k + 1..N {
                a[j][i] -= v[i] * w[j] + w[i] * v[j];
            }
        }
    }
    if N >= 2 {
        d[N - 2] = a[N - 2][N - 2];
        e[N - 2] = a[N - 2][N - 1];
    }
    if N >= 1 {
        d[N - 1] = a[N - 1][N - 1];
    }
    (d, e)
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
