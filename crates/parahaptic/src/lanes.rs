//! Pose-parallel evaluation: IK (eq 10-11, model.md §4), [G_u^A] (eq 16-32), det [G_u^A] and
//! the local indices (eq 37-41) of four poses at a time, one pose per SIMD lane
//! ([`wide::f64x4`]). This is what the batch functions run; the one-pose functions
//! ([`Device::evaluate`]) remain the reference it is tested against.
//!
//! | symbol | here | meaning |
//! |--------|------|---------|
//! | F | [`F`] | four f64 lanes, one pose each |
//! | ᵐC, A, B, E, D, F, w, u1, h, n | as in [`crate::leg`] | leg points and axes, per lane |
//! | [ᵐG_θ^c]⁻¹ | rows `q0..q2` | adjugate rows of eq (21)'s matrix over its determinant |
//! | [G_u^A] = Q R | `r` | Householder QR (GVL Algorithm 5.2.1), Q not formed |
//! | [G_A^u][G_A^u]ᵀ = R⁻¹R⁻ᵀ | `x` = R⁻¹ | Gram matrices of the translational and rotational rows |
//!
//! Why it is faster: the one-pose code is a chain of dependent divisions, square roots and
//! inverse-trigonometric calls, so the processor waits on latencies; four independent poses in
//! lanes fill those waits (and use the vector units), and the forward Jacobian's Gram matrices
//! come from the triangular R (R⁻¹R⁻ᵀ, since [G_u^A]⁻¹ = R⁻¹Qᵀ) instead of an LU inverse.
//!
//! Same method as the reference, lane by lane: the same closed-form IK and the same
//! eigenvalue method ([`crate::eigen`]: power-of-two scaling, Householder tridiagonalisation,
//! Laguerre's iteration from outside the spectrum with the same crossing and bisection rules).
//! Two differences in the iteration, both for lanes that must wait for each other: the
//! three iterations of a group (6×6, two 3×3) advance together, and linear convergence (an
//! extreme eigenvalue close to the next) keeps iterating instead of switching to QR; a step
//! that shrinks at least quadratically also ends the iteration when the bound on what remains,
//! step·(step/prev)², is ≤ tol (one step before the reference's geometric test would).
//!
//! Any lane that leaves the common path — unreachable or non-finite pose, |angle| >
//! [`MAX_LANE_ANGLE`], a singular block, a split tridiagonal matrix (multiple extreme
//! eigenvalues, as at the symmetric poses), a start inside the spectrum, no convergence in
//! [`MAX_STEPS`] steps — is recomputed by the one-pose reference, so every error and edge case
//! is the reference's. The lanes differ from the reference only by rounding (wide's polynomial
//! atan2/acos/sin_cos, ≤ ~2 ulp, against the C library's; R⁻¹R⁻ᵀ against an LU inverse): the
//! tests bound the differences on random and special poses (`tests/lanes.rs`, largest seen:
//! angles 1e-13 rad, [G_u^A] 3e-12 of its largest entry, det 4e-11 relative, indices
//! 2.4e-16·κ² with κ = 1/σ_i).
//!
//! Instruction set: the lane type [`F`] is a plain `[f64; 4]` (module `simd4`) so that the whole
//! loop can be compiled twice — for AVX2 + FMA, chosen at run time when the processor has them,
//! and for the baseline target (SSE2 on x86-64) — with bit-identical results (a test).
//!
//! Speed (one core of the 2-core Xeon VM, `one_thread_1024_poses` bench): 0.43–0.49 µs per pose
//! for [`summarize_each`] and 0.52–0.61 µs for [`evaluate_each`] on the AVX2 path (0.60 µs for
//! `summarize_each` on the baseline path), against 1.9 µs for [`Device::evaluate`].

use crate::design::{Device, LowerMotor};
use crate::eigen::{pow2, scale_exponent, ABS_FLOOR};
use crate::error::Result;
use crate::ik::IkSolution;
use crate::indices::{LocalIndices, PoseEvaluation, PoseSummary};
use crate::leg::LegIk;
use crate::pose::Pose;
use nalgebra::{Matrix6, Vector3};
mod simd4;

/// Four f64 lanes ([`simd4::F4`]: compiled for AVX2 + FMA when the processor has them).
pub type F = simd4::F4;

/// Number of poses per lane group.
pub const LANES: usize = 4;

/// Poses with an angle beyond this (rad) go to the reference: wide's sin/cos reduce the
/// argument in double precision only (accurate far beyond the device's ±π, not for any f64).
pub const MAX_LANE_ANGLE: f64 = 64.0;

/// A 3-vector of lanes.
#[derive(Clone, Copy, Default)]
struct V3 {
    x: F,
    y: F,
    z: F,
}

impl V3 {
    #[inline(always)]
    fn splat(v: &Vector3<f64>) -> V3 {
        V3 {
            x: F::splat(v.x),
            y: F::splat(v.y),
            z: F::splat(v.z),
        }
    }
    #[inline(always)]
    fn add(self, o: V3) -> V3 {
        V3 {
            x: self.x + o.x,
            y: self.y + o.y,
            z: self.z + o.z,
        }
    }
    #[inline(always)]
    fn sub(self, o: V3) -> V3 {
        V3 {
            x: self.x - o.x,
            y: self.y - o.y,
            z: self.z - o.z,
        }
    }
    #[inline(always)]
    fn scale(self, s: F) -> V3 {
        V3 {
            x: self.x * s,
            y: self.y * s,
            z: self.z * s,
        }
    }
    #[inline(always)]
    fn dot(self, o: V3) -> F {
        self.x * o.x + self.y * o.y + self.z * o.z
    }
    #[inline(always)]
    fn cross(self, o: V3) -> V3 {
        V3 {
            x: self.y * o.z - self.z * o.y,
            y: self.z * o.x - self.x * o.z,
            z: self.x * o.y - self.y * o.x,
        }
    }
    #[inline(always)]
    fn lane(&self, l: usize) -> Vector3<f64> {
        Vector3::new(
            self.x.as_array_ref()[l],
            self.y.as_array_ref()[l],
            self.z.as_array_ref()[l],
        )
    }
}

/// Constant geometry of one leg, broadcast to the lanes.
#[derive(Clone, Copy)]
struct LegConst {
    r: V3,
    t: V3,
    a: V3,
    b: V3,
    c_local: V3,
    /// In-plane partner of r about M2's axis (t, or z for the variant).
    other: V3,
    /// Fixed in-plane axis n of the lower arm plane (z, or t for the variant).
    n: V3,
}

/// The device's constants in lanes.
struct DeviceConst {
    legs: [LegConst; 3],
    l1: F,
    l2: F,
    l3: F,
    l4: F,
    l5: F,
    /// l1² - l2², 1/(2 l1), 1/l2, l3² + l4², 1/(2 l3 l4).
    l1_sq_minus_l2_sq: F,
    inv_2l1: F,
    inv_l2: F,
    l3_sq_plus_l4_sq: F,
    inv_2l3l4: F,
    z: V3,
}

impl DeviceConst {
    fn new(dev: &Device) -> DeviceConst {
        let dz = dev.design();
        let z = Vector3::z();
        let legs = [0, 1, 2].map(|i| {
            let g = &dev.legs[i];
            let (other, n) = match dev.lower_motor() {
                LowerMotor::Vertical => (g.frame.t, z),
                LowerMotor::Horizontal => (z, g.frame.t),
            };
            LegConst {
                r: V3::splat(&g.frame.r),
                t: V3::splat(&g.frame.t),
                a: V3::splat(&g.a),
                b: V3::splat(&g.b),
                c_local: V3::splat(&g.c_local),
                other: V3::splat(&other),
                n: V3::splat(&n),
            }
        });
        DeviceConst {
            legs,
            l1: F::splat(dz.l1),
            l2: F::splat(dz.l2()),
            l3: F::splat(dz.l3),
            l4: F::splat(dz.l4),
            l5: F::splat(dz.l5),
            l1_sq_minus_l2_sq: F::splat(dz.l1 * dz.l1 - dz.l2() * dz.l2()),
            inv_2l1: F::splat(1.0 / (2.0 * dz.l1)),
            inv_l2: F::splat(1.0 / dz.l2()),
            l3_sq_plus_l4_sq: F::splat(dz.l3 * dz.l3 + dz.l4 * dz.l4),
            inv_2l3l4: F::splat(1.0 / (2.0 * dz.l3 * dz.l4)),
            z: V3::splat(&z),
        }
    }
}

/// One leg's IK in lanes (the fields of [`LegIk`]).
#[derive(Clone, Copy, Default)]
struct LegLanes {
    theta: [F; 6],
    c: V3,
    d: V3,
    e: V3,
    f: V3,
    w: V3,
    u1: V3,
    h: V3,
    upper_margin: F,
    lower_margin: F,
}

/// wrap(a) into (-π, π] ([`crate::leg`]).
#[inline(always)]
fn wrap(a: F) -> F {
    let pi = F::splat(std::f64::consts::PI);
    let two_pi = F::splat(2.0 * std::f64::consts::PI);
    let a = a.cmp_gt(pi).blend(a - two_pi, a);
    a.cmp_le(-pi).blend(a + two_pi, a)
}

/// sqrt(max(x, 0)) keeping NaN (wide's `max` would drop it).
#[inline(always)]
fn sqrt_pos(x: F) -> F {
    x.cmp_lt(F::ZERO).blend(F::ZERO, x).sqrt()
}

/// [`Device::leg_ik`] in lanes; lanes for which it would fail are cleared in `ok`. The passive
/// angles θ2, θ3, θ5, θ6 (four inverse-trigonometric calls) only if `PASSIVE`: [G_u^A] needs
/// none of them.
#[inline(always)]
fn leg_ik<const PASSIVE: bool>(k: &DeviceConst, g: &LegConst, c: V3, ok: &mut F) -> LegLanes {
    let one = F::ONE;
    let (l1, l3, l4, l5) = (k.l1, k.l3, k.l4, k.l5);
    let z = k.z;
    let dv = c.sub(g.a);
    let (d_r, d_z) = (dv.dot(g.r), dv.z);
    let kk = (dv.dot(dv) + k.l1_sq_minus_l2_sq) * k.inv_2l1;
    let rho2 = d_r * d_r + d_z * d_z;
    let ratio = kk / rho2.sqrt();
    let upper_margin = one - ratio.abs();
    *ok &= upper_margin.cmp_ge(F::ZERO);
    let sb = sqrt_pos(one - ratio * ratio);
    let rho = rho2.sqrt();
    let inv_rho = F::ONE / rho;
    let c1 = (d_r * ratio + d_z * sb) * inv_rho;
    let s1 = (d_z * ratio - d_r * sb) * inv_rho;
    let theta1 = s1.atan2(c1);
    let u1 = g.r.scale(c1).add(z.scale(s1));
    let e = g.a.add(u1.scale(l1));
    let w = c.sub(e).scale(k.inv_l2);
    let (w_r, w_t) = (w.dot(g.r), w.dot(g.t));
    let (theta2, theta3) = if PASSIVE {
        (
            wrap(w.z.atan2(w_r) - theta1),
            w_t.atan2((w_r * w_r + w.z * w.z).sqrt()),
        )
    } else {
        (F::ZERO, F::ZERO)
    };
    let d = e.sub(w.scale(l5));
    let ev = d.sub(g.b);
    let (e_r, e_o) = (ev.dot(g.r), ev.dot(g.other));
    let theta4 = e_o.atan2(e_r);
    let rho4 = (e_r * e_r + e_o * e_o).sqrt();
    *ok &= rho4.cmp_gt(F::ZERO);
    let h = g.r.scale(e_r).add(g.other.scale(e_o)).scale(F::ONE / rho4);
    let (pa, pb) = (rho4, ev.dot(g.n));
    let c6 = (pa * pa + pb * pb - k.l3_sq_plus_l4_sq) * k.inv_2l3l4;
    let lower_margin = one - c6.abs();
    *ok &= lower_margin.cmp_ge(F::ZERO);
    let (x6, y6) = (l3 + l4 * c6, l4 * sqrt_pos(one - c6 * c6));
    let (cx, sx) = (pa * x6 + pb * y6, pb * x6 - pa * y6);
    let (theta5, theta6) = if PASSIVE {
        (sx.atan2(cx), c6.acos())
    } else {
        (F::ZERO, F::ZERO)
    };
    let norm5 = (cx * cx + sx * sx).sqrt();
    *ok &= norm5.cmp_gt(F::ZERO);
    let f = g.b.add(h.scale(cx).add(g.n.scale(sx)).scale(l3 / norm5));
    LegLanes {
        theta: [theta1, theta2, theta3, theta4, theta5, theta6],
        c,
        d,
        e,
        f,
        w,
        u1,
        h,
        upper_margin,
        lower_margin,
    }
}

/// Rows θ1 and θ4 of leg `g` in [G_u^A] (eq 21-32, as [`Device::g_u_a`]), each as (v, ω) parts.
#[inline(always)]
fn leg_rows(k: &DeviceConst, g: &LegConst, leg: &LegLanes, p: V3) -> [[F; 6]; 2] {
    let (l1, l2, l5) = (k.l1, k.l2, k.l5);
    let z = k.z;
    let w = leg.w;
    let (w_r, w_t, w_z) = (w.dot(g.r), w.dot(g.t), w.z);
    let c3 = (w_r * w_r + w_z * w_z).sqrt();
    let dphi = g.r.scale(-w_z).add(z.scale(w_r));
    let d3 =
        g.r.scale(w_r)
            .add(z.scale(w_z))
            .scale(-(w_t / c3))
            .add(g.t.scale(c3));
    let de = g.r.scale(-leg.u1.z).add(z.scale(leg.u1.dot(g.r))).scale(l1);
    // eq (21) columns and its inverse by the adjugate: rows (c1×c2, c2×c0, c0×c1)/det.
    let (t0, t1, t2) = (de.add(dphi.scale(l2)), dphi.scale(l2), d3.scale(l2));
    let det_t = t0.dot(t1.cross(t2));
    let inv_det_t = F::ONE / det_t;
    let q0 = t1.cross(t2).scale(inv_det_t);
    let q1 = t2.cross(t0).scale(inv_det_t);
    let q2 = t0.cross(t1).scale(inv_det_t);
    // eq (24): upper branch columns and the first row of the lower branch's inverse.
    let (u0, u1, u2) = (de.sub(dphi.scale(l5)), dphi.scale(-l5), d3.scale(-l5));
    let other = g.other;
    let (h, n) = (leg.h, g.n);
    let dh = g.r.scale(-h.dot(other)).add(other.scale(h.dot(g.r)));
    let in_plane = |v: V3| h.scale(-v.dot(n)).add(n.scale(v.dot(h)));
    let db = leg.d.sub(g.b);
    let (m0, m1, m2) = (
        dh.scale(db.dot(h)),
        in_plane(db),
        in_plane(leg.d.sub(leg.f)),
    );
    let m12 = m1.cross(m2);
    let lower_row = m12.scale(F::ONE / m0.dot(m12));
    // eq (25): θ̇4 row over the upper rates, then both rows over Ċ (eq 26-30) and u̇ (eq 17).
    let (a0, a1, a2) = (lower_row.dot(u0), lower_row.dot(u1), lower_row.dot(u2));
    let x1 = q0;
    let x4 = q0.scale(a0).add(q1.scale(a1)).add(q2.scale(a2));
    let rc = leg.c.sub(p);
    let (y1, y4) = (rc.cross(x1), rc.cross(x4));
    [
        [x1.x, x1.y, x1.z, y1.x, y1.y, y1.z],
        [x4.x, x4.y, x4.z, y4.x, y4.y, y4.z],
    ]
}

/// Everything of one lane group: IK per leg, [G_u^A] (row-major), det and the indices.
struct GroupResult {
    legs: [LegLanes; 3],
    g: [[F; 6]; 6],
    det: F,
    indices: [F; 6],
    ok: F,
}

/// The pipeline of the module doc on four poses.
#[inline(always)]
fn group<const PASSIVE: bool>(
    k: &DeviceConst,
    poses: &[Pose; LANES],
    nominal_length: f64,
) -> GroupResult {
    let col = |f: &dyn Fn(&Pose) -> f64| F::from(poses.each_ref().map(f));
    let p = V3 {
        x: col(&|q| q.p.x),
        y: col(&|q| q.p.y),
        z: col(&|q| q.p.z),
    };
    let ang = [
        col(&|q| q.angles.x),
        col(&|q| q.angles.y),
        col(&|q| q.angles.z),
    ];
    let mut ok = p.x.is_finite() & p.y.is_finite() & p.z.is_finite();
    for a in &ang {
        ok &= a.abs().cmp_le(F::splat(MAX_LANE_ANGLE));
    }
    // eq (2) and (10-11), as Pose::rotation.
    let (sx, cx) = ang[0].sin_cos();
    let (sy, cy) = ang[1].sin_cos();
    let (sz, cz) = ang[2].sin_cos();
    let rot = [
        [cy * cz, -cy * sz, sy],
        [sx * sy * cz + cx * sz, -sx * sy * sz + cx * cz, -sx * cy],
        [-cx * sy * cz + sx * sz, cx * sy * sz + sx * cz, cx * cy],
    ];
    let mut legs = [LegLanes::default(); 3];
    let mut g = [[F::ZERO; 6]; 6];
    for (i, lc) in k.legs.iter().enumerate() {
        let cl = lc.c_local;
        let rc = V3 {
            x: rot[0][0] * cl.x + rot[0][1] * cl.y + rot[0][2] * cl.z,
            y: rot[1][0] * cl.x + rot[1][1] * cl.y + rot[1][2] * cl.z,
            z: rot[2][0] * cl.x + rot[2][1] * cl.y + rot[2][2] * cl.z,
        };
        let leg = leg_ik::<PASSIVE>(k, lc, p.add(rc), &mut ok);
        let rows = leg_rows(k, lc, &leg, p);
        g[2 * i] = rows[0];
        g[2 * i + 1] = rows[1];
        legs[i] = leg;
    }
    for row in &g {
        for x in row {
            ok &= x.is_finite();
        }
    }
    let (det, indices) = indices_lanes(&g, nominal_length, &mut ok);
    GroupResult {
        legs,
        g,
        det,
        indices,
        ok,
    }
}

/// det [G_u^A] and the six indices (order of [`LocalIndices::to_array`]) from a Householder QR of
/// [G_u^A]: σ([G_u^A][S]⁻¹) = σ(R[S]⁻¹), and the rows of [G_A^u] = R⁻¹Qᵀ have the Gram matrix
/// R⁻¹R⁻ᵀ. Lanes at or near a parallel singularity (σ_min ≤ 0 by rounding) are cleared in `ok`.
#[inline(always)]
#[allow(clippy::needless_range_loop)] // the subscripts of GVL's algorithms, kept for reading
fn indices_lanes(g: &[[F; 6]; 6], nominal_length: f64, ok: &mut F) -> (F, [F; 6]) {
    let mut a = *g;
    let mut det = F::ONE;
    for kk in 0..5 {
        let x0 = a[kk][kk];
        let mut sigma = F::ZERO;
        for row in a.iter().skip(kk + 1) {
            sigma += row[kk] * row[kk];
        }
        let mu = (x0 * x0 + sigma).sqrt();
        let alpha = mu.copysign(x0);
        // H = I - β v vᵀ with v_kk = 1 maps the column to -α e_kk; det H = -1.
        det *= alpha;
        let v0 = x0 + alpha;
        let beta = F::splat(2.0) * v0 * v0 / (sigma + v0 * v0);
        let mut v = [F::ZERO; 6];
        v[kk] = F::ONE;
        let inv_v0 = F::ONE / v0;
        for i in kk + 1..6 {
            v[i] = a[i][kk] * inv_v0;
        }
        for j in kk + 1..6 {
            let mut s = a[kk][j];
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
    let mut inv_diag = [F::ZERO; 6];
    for i in 0..6 {
        inv_diag[i] = F::ONE / a[i][i];
    }
    let mut x = [[F::ZERO; 6]; 6];
    for j in 0..6 {
        x[j][j] = inv_diag[j];
        for i in (0..j).rev() {
            let mut s = F::ZERO;
            for m in i + 1..=j {
                s += a[i][m] * x[m][j];
            }
            x[i][j] = -(s * inv_diag[i]);
        }
    }
    let gram3 = |o: usize| {
        let mut t = [[F::ZERO; 3]; 3];
        for p in 0..3 {
            for q in 0..=p {
                let mut s = F::ZERO;
                for j in o + p..6 {
                    s += x[o + p][j] * x[o + q][j];
                }
                t[p][q] = s;
                t[q][p] = s;
            }
        }
        t
    };
    // (R[S]⁻¹)ᵀ(R[S]⁻¹), [S] = diag(1, 1, 1, l_NL, l_NL, l_NL) (eq 38).
    let inv_nl = F::splat(1.0 / nominal_length);
    let mut rs = [[F::ZERO; 6]; 6];
    for i in 0..6 {
        for j in i..6 {
            rs[i][j] = if j >= 3 { a[i][j] * inv_nl } else { a[i][j] };
        }
    }
    let mut m = [[F::ZERO; 6]; 6];
    for i in 0..6 {
        for j in 0..=i {
            let mut s = F::ZERO;
            for row in rs.iter().take(j + 1) {
                s += row[i] * row[j];
            }
            m[i][j] = s;
            m[j][i] = s;
        }
    }
    // The three Laguerre iterations advance together: independent work for the processor to
    // overlap (3 matrices × 2 ends × 4 lanes) instead of three dependent chains in turn.
    let mut six = extremes_lanes(&m, ok);
    let mut t3 = extremes_lanes(&gram3(0), ok);
    let mut r3 = extremes_lanes(&gram3(3), ok);
    for _ in 0..MAX_STEPS {
        six.step(ok);
        t3.step(ok);
        r3.step(ok);
        if ((six.done() & t3.done() & r3.done()) | !*ok).all() {
            break;
        }
    }
    *ok &= six.done() & t3.done() & r3.done();
    let ((lo2, hi2), (t_lo2, t_hi2), (r_lo2, r_hi2)) = (six.result(), t3.result(), r3.result());
    let (lo, hi) = (sqrt_pos(lo2), sqrt_pos(hi2));
    *ok &= lo.cmp_gt(F::ZERO) & hi.is_finite();
    let (t_lo, t_hi, r_lo, r_hi) = (
        sqrt_pos(t_lo2),
        sqrt_pos(t_hi2),
        sqrt_pos(r_lo2),
        sqrt_pos(r_hi2),
    );
    (
        det,
        [lo / hi, t_lo / t_hi, r_lo / r_hi, F::ONE / lo, t_hi, r_hi],
    )
}

/// Largest number of Laguerre steps per end. Unlike the reference, which hands linear
/// convergence (an extreme eigenvalue within a small gap of the next) to QR after three steps,
/// the lanes keep iterating: the convergence test is valid for linear convergence too, and
/// 3-4 steps are typical. A lane still iterating after this many goes to the reference.
pub const MAX_STEPS: usize = 16;

/// The extreme eigenvalues of a symmetric PSD matrix in lanes by the method of
/// [`crate::eigen`], up to the Laguerre iteration: scaling, tridiagonalisation, bounds and the
/// starts. Lanes that would leave its common path (module doc) are cleared in `ok`.
#[inline(always)]
fn extremes_lanes<const N: usize>(m: &[[F; N]; N], ok: &mut F) -> Extremes<N> {
    let mut amax = F::ZERO;
    for (i, row) in m.iter().enumerate() {
        for x in &row[..=i] {
            *ok &= x.is_finite();
            amax = amax.max(x.abs());
        }
    }
    *ok &= amax.cmp_gt(F::ZERO);
    // Exact power-of-two scaling per lane, as the reference.
    let kexp = amax.to_array().map(scale_exponent);
    let scale = F::from(kexp.map(|k| pow2(-k)));
    let unscale = F::from(kexp.map(pow2));
    let mut a = [[F::ZERO; N]; N];
    for i in 0..N {
        for j in 0..N {
            a[i][j] = m[i][j] * scale;
        }
    }
    let floor = F::splat(ABS_FLOOR) * amax * scale;
    // Householder tridiagonalisation (GVL Algorithm 8.3.1), as eigen::tridiagonalise.
    let mut d = [F::ZERO; N];
    let mut e = [F::ZERO; N];
    for k in 0..N - 2 {
        d[k] = a[k][k];
        let x0 = a[k + 1][k];
        let mut sigma = F::ZERO;
        for row in a.iter().skip(k + 2) {
            sigma += row[k] * row[k];
        }
        let skip = sigma.cmp_le(floor * floor);
        let mu = (x0 * x0 + sigma).sqrt();
        let v0 = skip.blend(F::ONE, x0 + mu.copysign(x0));
        let beta = skip.blend(F::ZERO, F::splat(2.0) * v0 * v0 / (sigma + v0 * v0));
        let mut v = [F::ZERO; N];
        v[k + 1] = F::ONE;
        let inv_v0 = F::ONE / v0;
        for i in k + 2..N {
            v[i] = a[i][k] * inv_v0;
        }
        e[k] = skip.blend(x0, mu);
        let mut p = [F::ZERO; N];
        let mut pv = F::ZERO;
        for i in k + 1..N {
            let mut s = F::ZERO;
            for j in k + 1..N {
                s += a[i][j] * v[j];
            }
            p[i] = beta * s;
            pv += p[i] * v[i];
        }
        let half = F::splat(0.5) * beta * pv;
        let mut w = [F::ZERO; N];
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
    // Gershgorin bounds, Frobenius norm, e ← e².
    let mut g_lo = F::splat(f64::INFINITY);
    let mut g_hi = F::splat(f64::NEG_INFINITY);
    let mut frob2 = F::ZERO;
    for i in 0..N {
        let left = if i > 0 { e[i - 1].abs() } else { F::ZERO };
        let right = if i + 1 < N { e[i].abs() } else { F::ZERO };
        g_lo = g_lo.min(d[i] - left - right);
        g_hi = g_hi.max(d[i] + left + right);
        frob2 += d[i] * d[i];
    }
    let mut e2 = [F::ZERO; N];
    for i in 0..N - 1 {
        e2[i] = e[i] * e[i];
        frob2 += F::splat(2.0) * e2[i];
    }
    let hi0 = g_hi.min(frob2.sqrt()) * F::splat(1.0 + 4.0 * f64::EPSILON);
    // A negligible sub-diagonal entry splits the matrix: the reference handles that.
    let eps_hi = F::splat(f64::EPSILON) * hi0;
    for x in e2.iter().take(N - 1) {
        *ok &= x.cmp_gt(eps_hi * eps_hi);
    }
    Extremes {
        d,
        e2,
        tol: F::splat(0.5) * eps_hi,
        unscale,
        hi: End::start(hi0),
        lo: End::start(g_lo.max(F::ZERO)),
    }
}

/// The Laguerre iteration of one tridiagonal matrix in lanes, from both ends.
struct Extremes<const N: usize> {
    d: [F; N],
    e2: [F; N],
    tol: F,
    unscale: F,
    hi: End,
    lo: End,
}

impl<const N: usize> Extremes<N> {
    /// One step at each end.
    #[inline(always)]
    fn step(&mut self, ok: &mut F) {
        self.hi.advance(&self.d, &self.e2, -1.0, self.tol, ok);
        self.lo.advance(&self.d, &self.e2, 1.0, self.tol, ok);
    }

    #[inline(always)]
    fn done(&self) -> F {
        self.hi.done & self.lo.done
    }

    /// (λ_min, λ_max), unscaled.
    #[inline(always)]
    fn result(&self) -> (F, F) {
        (self.lo.x * self.unscale, self.hi.x * self.unscale)
    }
}

/// One end of the Laguerre iteration in lanes (the reference's `End`).
struct End {
    x: F,
    /// The last iterate known to lie outside the spectrum.
    valid: F,
    /// The last step's size (NaN before the first).
    step: F,
    shrinking: F,
    done: F,
}

impl End {
    #[inline(always)]
    fn start(x: F) -> End {
        End {
            x,
            valid: x,
            step: F::splat(f64::NAN),
            shrinking: F::ZERO,
            done: F::ZERO,
        }
    }

    /// One step (eigen::block_extremes's `advance`), `sign` = +1 below the spectrum and -1
    /// above: a Laguerre step from outside; after an iterate that crossed the eigenvalue (by
    /// rounding), done if the steps were already shrinking superlinearly, else bisect back
    /// towards the last valid iterate. A start inside the spectrum clears the lane in `ok` (the
    /// reference restarts from the Gershgorin bound there).
    #[inline(always)]
    fn advance<const N: usize>(&mut self, d: &[F; N], e2: &[F; N], sign: f64, tol: F, ok: &mut F) {
        let active = !self.done & *ok;
        if active.none() {
            return;
        }
        let x = self.x;
        let (mut p0, mut p1) = (F::ONE, d[0] - x);
        let (mut dp0, mut dp1) = (F::ZERO, -F::ONE);
        let (mut ddp0, mut ddp1) = (F::ZERO, F::ZERO);
        let mut sg = sign;
        let mut outside = (p1 * F::splat(sg)).cmp_gt(F::ZERO);
        for k in 1..N {
            let c = d[k] - x;
            let e = e2[k - 1];
            let p2 = c * p1 - e * p0;
            let dp2 = c * dp1 - p1 - e * dp0;
            let ddp2 = c * ddp1 - F::splat(2.0) * dp1 - e * ddp0;
            sg *= sign;
            outside &= (p2 * F::splat(sg)).cmp_gt(F::ZERO);
            (p0, p1, dp0, dp1, ddp0, ddp1) = (p1, p2, dp1, dp2, ddp1, ddp2);
        }
        let inv = F::ONE / p1;
        let (gg, pp) = (dp1 * inv, ddp1 * inv);
        let good = outside & (gg * F::splat(sign)).cmp_lt(F::ZERO);
        // Laguerre's step x - n/(G ± √((n-1)(nH - G²))), H = G² - p''/p.
        let n = F::splat(N as f64);
        let h = gg * gg - pp;
        let disc = sqrt_pos((n - F::ONE) * (n * h - gg * gg));
        let step = n / (gg + disc.copysign(gg));
        let astep = step.abs();
        let prev = self.step;
        let half_prev = F::splat(0.5) * prev;
        // Converged (the reference's tests): the step is ≤ tol, or the steps shrink at least
        // geometrically (ratio ρ = step/prev ≤ 1/2) and the remaining ≤ step·ρ/(1-ρ) ≤ 2 tol;
        // and, one step sooner, when they shrink at least quadratically (ρ ≤ 1/2, remaining
        // ≤ step·ρ², Laguerre's iterates converge cubically to a simple root) to ≤ tol.
        let geometric = astep.cmp_le(half_prev);
        let conv = astep.cmp_le(tol)
            | (geometric & (astep * astep).cmp_le(tol * prev))
            | (geometric & (astep * astep * astep).cmp_le(tol * prev * prev));
        let upd = active & good;
        // A crossing: rounding noise (done), the start itself (the reference), or bisect.
        let crossed = active & !good;
        let start = crossed & x.cmp_eq(self.valid);
        let noise = crossed & !start & self.shrinking;
        let bisect = crossed & !start & !self.shrinking;
        let half = F::splat(0.5) * (x - self.valid);
        let close = half.abs().cmp_le(tol);
        *ok &= !start;
        self.done |= (upd & conv) | noise | (bisect & close);
        let bisected = close.blend(self.valid, self.valid + half);
        self.x = upd.blend(x - step, bisect.blend(bisected, x));
        self.valid = upd.blend(x, self.valid);
        self.shrinking = upd.blend(astep.cmp_le(half_prev), self.shrinking);
        self.step = upd.blend(astep, prev);
    }
}

/// Lane `l` of a group as the reference's [`PoseEvaluation`].
fn lane_result(res: &GroupResult, l: usize, normals: &[Vector3<f64>; 3]) -> PoseEvaluation {
    let at = |x: &F| x.as_array_ref()[l];
    let legs = std::array::from_fn(|i| {
        let leg = &res.legs[i];
        LegIk {
            theta1: at(&leg.theta[0]),
            theta2: at(&leg.theta[1]),
            theta3: at(&leg.theta[2]),
            theta4: at(&leg.theta[3]),
            theta5: at(&leg.theta[4]),
            theta6: at(&leg.theta[5]),
            c: leg.c.lane(l),
            d: leg.d.lane(l),
            e: leg.e.lane(l),
            f: leg.f.lane(l),
            w: leg.w.lane(l),
            u1: leg.u1.lane(l),
            h: leg.h.lane(l),
            n: normals[i],
            upper_margin: at(&leg.upper_margin),
            lower_margin: at(&leg.lower_margin),
        }
    });
    PoseEvaluation {
        ik: IkSolution { legs },
        g_u_a: Matrix6::from_fn(|i, j| at(&res.g[i][j])),
        det: at(&res.det),
        indices: LocalIndices::from_array(res.indices.each_ref().map(at)),
    }
}

/// Run `group` over every lane group of `poses` and hand each result to `sink(k, result)` in
/// order: `lane(res, l)` for lanes on the common path, `reference(pose)` otherwise (and for
/// the last `poses.len() % 4`). Returns how many poses were computed in lanes.
fn run<const PASSIVE: bool, T>(
    dev: &Device,
    poses: &[Pose],
    nominal_length: f64,
    lane: impl Fn(&GroupResult, usize) -> T,
    reference: impl Fn(&Pose) -> Result<T>,
    sink: impl FnMut(usize, Result<T>),
) -> usize {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
        {
            // SAFETY: `run_avx2` only needs AVX2 and FMA, which this processor has (checked
            // just above); it is otherwise the same safe code as `run_impl`.
            return unsafe {
                run_avx2::<PASSIVE, T>(dev, poses, nominal_length, lane, reference, sink)
            };
        }
    }
    run_impl::<PASSIVE, T>(dev, poses, nominal_length, lane, reference, sink)
}

/// [`run_impl`] compiled for AVX2 + FMA (the lane arithmetic of [`F`] becomes 256-bit).
///
/// # Safety
/// The processor must support AVX2 and FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn run_avx2<const PASSIVE: bool, T>(
    dev: &Device,
    poses: &[Pose],
    nominal_length: f64,
    lane: impl Fn(&GroupResult, usize) -> T,
    reference: impl Fn(&Pose) -> Result<T>,
    sink: impl FnMut(usize, Result<T>),
) -> usize {
    run_impl::<PASSIVE, T>(dev, poses, nominal_length, lane, reference, sink)
}

/// The loop of [`run`], inlined into its dispatch targets.
#[inline(always)]
fn run_impl<const PASSIVE: bool, T>(
    dev: &Device,
    poses: &[Pose],
    nominal_length: f64,
    lane: impl Fn(&GroupResult, usize) -> T,
    reference: impl Fn(&Pose) -> Result<T>,
    mut sink: impl FnMut(usize, Result<T>),
) -> usize {
    let k = DeviceConst::new(dev);
    let mut chunks = poses.chunks_exact(LANES);
    let mut base = 0;
    let mut in_lanes = 0;
    for chunk in &mut chunks {
        let group_poses: &[Pose; LANES] = chunk.try_into().expect("chunks_exact gives LANES");
        let res = group::<PASSIVE>(&k, group_poses, nominal_length);
        let ok = res.ok.move_mask();
        for (l, pose) in group_poses.iter().enumerate() {
            if ok & (1 << l) != 0 {
                sink(base + l, Ok(lane(&res, l)));
                in_lanes += 1;
            } else {
                sink(base + l, reference(pose));
            }
        }
        base += LANES;
    }
    for (l, pose) in chunks.remainder().iter().enumerate() {
        sink(base + l, reference(pose));
    }
    in_lanes
}

/// Evaluate every pose (IK, [G_u^A], det, indices; as [`Device::evaluate`]) and hand each
/// result to `sink(k, result)` in order, four poses at a time. Returns how many poses were
/// computed in lanes (the others by the reference).
pub fn evaluate_each<S>(dev: &Device, poses: &[Pose], nominal_length: f64, sink: S) -> usize
where
    S: FnMut(usize, Result<PoseEvaluation>),
{
    let normals = [0, 1, 2].map(|i| dev.arm_normal(i));
    run::<true, _>(
        dev,
        poses,
        nominal_length,
        |res, l| lane_result(res, l, &normals),
        |p| dev.evaluate(p, nominal_length),
        sink,
    )
}

/// Like [`evaluate_each`], keeping only the [`PoseSummary`] (q_A, [G_u^A], det, indices): the
/// passive angles and leg points are not formed.
pub fn summarize_each<S>(dev: &Device, poses: &[Pose], nominal_length: f64, sink: S) -> usize
where
    S: FnMut(usize, Result<PoseSummary>),
{
    run::<false, _>(
        dev,
        poses,
        nominal_length,
        lane_summary,
        |p| {
            dev.evaluate(p, nominal_length)
                .map(|e| PoseSummary::from(&e))
        },
        sink,
    )
}

/// Lane `l` of a group as a [`PoseSummary`].
fn lane_summary(res: &GroupResult, l: usize) -> PoseSummary {
    let at = |x: &F| x.as_array_ref()[l];
    let legs = &res.legs;
    PoseSummary {
        q_a: [
            at(&legs[0].theta[0]),
            at(&legs[0].theta[3]),
            at(&legs[1].theta[0]),
            at(&legs[1].theta[3]),
            at(&legs[2].theta[0]),
            at(&legs[2].theta[3]),
        ],
        g_u_a: Matrix6::from_fn(|i, j| at(&res.g[i][j])),
        det: at(&res.det),
        indices: LocalIndices::from_array(res.indices.each_ref().map(at)),
        margins: legs
            .each_ref()
            .map(|leg| [at(&leg.upper_margin), at(&leg.lower_margin)]),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The baseline build of the loop and the dispatched one (AVX2 + FMA where the processor has
    /// them) give the same bits: the same IEEE operations, only wider registers.
    #[test]
    fn dispatched_and_baseline_loops_agree_bit_for_bit() {
        let dev = Device::paper();
        let poses: Vec<Pose> = (0..997)
            .map(|k| {
                let s = (k as f64 * 0.618_033_988_7).fract() - 0.5;
                let r = (k as f64 * 0.414_213_562_4).fract() - 0.5;
                Pose::new(
                    0.2 * s,
                    0.2 * r,
                    0.15 + 0.1 * s * r,
                    0.9 * r,
                    0.9 * s,
                    2.0 * s,
                )
            })
            .collect();
        let collect = |dispatched: bool| {
            let mut out = Vec::new();
            let reference = |p: &Pose| dev.evaluate(p, 0.15).map(|e| PoseSummary::from(&e));
            let sink = |_: usize, r: Result<PoseSummary>| out.push(r);
            let n = if dispatched {
                run::<false, _>(&dev, &poses, 0.15, lane_summary, reference, sink)
            } else {
                run_impl::<false, _>(&dev, &poses, 0.15, lane_summary, reference, sink)
            };
            (n, out)
        };
        let (n_a, a) = collect(true);
        let (n_b, b) = collect(false);
        assert_eq!(n_a, n_b);
        assert!(n_a > 300, "{n_a} poses in lanes");
        assert_eq!(a, b);
    }
}
