//! atan2, acos and (sin, cos) of four lanes, written lane by lane like the rest of [`F4`] so that
//! they follow the kernel's runtime instruction set (AVX2 + FMA or the baseline).
//!
//! Why not a library: `wide::f64x4`'s functions (used before) pick SSE2 when the crate is
//! compiled, so inside the AVX2 loop they ran at half width behind a function call: callgrind
//! put 7.4 % of `evaluate`'s instructions in them, with 36 two-lane divisions per lane group.
//!
//! Method (Cephes, S. L. Moshier, *Methods and Programs for Mathematical Functions*, 1989; the
//! coefficients are Cephes' `atan.c` and `sin.c` ones):
//!
//! | function | reduction | approximation |
//! |----------|-----------|---------------|
//! | atan2(y, x) | to t = min/max(\|x\|, \|y\|) ∈ [0, 1], then z = t or (t - 1)/(t + 1) for t > tan(π/8), one division | atan z = z + z³ P(z²)/Q(z²) on \|z\| ≤ tan(π/8) |
//! | acos(x) | atan2(√((1 - x)(1 + x)), x) | as atan2 |
//! | (sin, cos)(x) | r = \|x\| - n π/2 (n nearest, π/2 in two parts, FMA) | r + r³ S(r²), 1 - r²/2 + r⁴ C(r²) on \|r\| ≤ π/4, swapped and signed by n mod 4 |
//!
//! Accuracy (tests below, against the C library on 10⁶ arguments each): ≤ 2 ulp for atan2, ≤ 3
//! for acos; sin and cos within 2 ulp or 2⁻⁵³ absolute. Arguments: finite, and |x| ≤ 2⁵⁰ for
//! sin/cos (the kernel's lanes hold |angle| ≤ [`crate::kernel::MAX_LANE_ANGLE`]); NaN gives NaN,
//! other non-finite arguments unspecified values (such lanes leave the common path earlier).

#[cfg(target_arch = "x86_64")]
use super::avx2_fma;
use super::F4;

/// π/2 rounded to f64, and the rest π/2 - PIO2_HI.
const PIO2_HI: f64 = std::f64::consts::FRAC_PI_2;
const PIO2_LO: f64 = 6.123_233_995_736_766e-17;
/// tan(π/8) = √2 - 1.
const TAN_PI_8: f64 = std::f64::consts::SQRT_2 - 1.0;

/// Cephes atan.c: P (degree 4) and Q (monic, degree 5), highest power first.
const ATAN_P: [f64; 5] = [
    -8.750_608_600_031_904e-1,
    -1.615_753_718_733_365e1,
    -7.500_855_792_314_705e1,
    -1.228_866_684_490_136e2,
    -6.485_021_904_942_025e1,
];
const ATAN_Q: [f64; 5] = [
    2.485_846_490_142_306e1,
    1.650_270_098_316_988_5e2,
    4.328_810_604_912_903e2,
    4.853_903_996_359_137e2,
    1.945_506_571_482_614e2,
];
/// Cephes sin.c: sin r = r + r³ S(r²), cos r = 1 - r²/2 + r⁴ C(r²), highest power first.
const SIN_S: [f64; 6] = [
    1.589_623_015_765_465_7e-10,
    -2.505_074_776_285_780_7e-8,
    2.755_731_362_138_572e-6,
    -1.984_126_982_958_954e-4,
    8.333_333_333_322_118e-3,
    -1.666_666_666_666_663e-1,
];
const COS_C: [f64; 6] = [
    -1.135_853_652_138_768_2e-11,
    2.087_570_084_197_473e-9,
    -2.755_731_417_929_674e-7,
    2.480_158_728_885_170_5e-5,
    -1.388_888_888_887_305_6e-3,
    4.166_666_666_666_659e-2,
];

/// 1.5·2⁵²: y + ROUND - ROUND is y rounded to the nearest integer (ties to even) for |y| < 2⁵¹,
/// and the low bits of y + ROUND are that integer.
const ROUND: f64 = 6_755_399_441_055_744.0;

/// Horner's rule with `c` highest power first.
#[inline(always)]
fn horner<const K: usize>(x: F4, c: &[f64; K]) -> F4 {
    let mut acc = F4::splat(c[0]);
    for &ck in &c[1..] {
        acc = acc.mul_add(x, F4::splat(ck));
    }
    acc
}

/// Q(x) = x⁵ + q0 x⁴ + … + q4 (monic).
#[inline(always)]
fn horner_monic(x: F4, c: &[f64; 5]) -> F4 {
    let mut acc = x + F4::splat(c[0]);
    for &ck in &c[1..] {
        acc = acc.mul_add(x, F4::splat(ck));
    }
    acc
}

/// `f` on the bits of each lane, written out lane by lane (as `F4`'s own operations, so that
/// it is vectorised with them; `[f64; 4]::map` can be left as a call).
#[inline(always)]
fn on_bits(x: F4, f: impl Fn(u64) -> u64) -> F4 {
    let b = |l: usize| f64::from_bits(f(x.0[l].to_bits()));
    F4([b(0), b(1), b(2), b(3)])
}

/// The sign bit of each lane as a mask (all ones where set): 0 - (bits >> 63), logical shifts
/// and a subtraction, which AVX2 has for 64-bit lanes (an arithmetic shift it has not).
#[inline(always)]
fn sign_mask(x: F4) -> F4 {
    on_bits(x, |b| 0u64.wrapping_sub(b >> 63))
}

/// Lanes of `v` with their sign flipped where `m` has its sign bit.
#[inline(always)]
fn flip_sign(v: F4, m: F4) -> F4 {
    v ^ (m & F4::splat(-0.0))
}

/// Each function is compiled twice, for AVX2 + FMA and for the baseline target, outlined, and
/// picked by the processor's features (std caches the check): inlined into the kernel's largest
/// loops, the lane-by-lane code was not always turned into vector instructions (callgrind: the
/// gravity-torque loop ran atan2 in scalar divisions, 1.8× the time of `evaluate`), while a
/// small function of its own always is.
macro_rules! dispatched {
    ($name:ident, $avx2:ident, $base:ident, ($($arg:ident),*) -> $ret:ty) => {
        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = "avx2,fma")]
        #[inline(never)]
        unsafe fn $avx2($($arg: F4),*) -> $ret {
            $name($($arg),*)
        }

        #[inline(never)]
        fn $base($($arg: F4),*) -> $ret {
            $name($($arg),*)
        }
    };
}

dispatched!(atan2_body, atan2_avx2, atan2_base, (y, x) -> F4);
dispatched!(sin_cos_body, sin_cos_avx2, sin_cos_base, (x) -> (F4, F4));

impl F4 {
    /// atan2(self, x) lanewise, in [-π, π] (module doc).
    #[inline(always)]
    pub fn atan2(self, x: F4) -> F4 {
        #[cfg(target_arch = "x86_64")]
        if avx2_fma() {
            // SAFETY: the processor has AVX2 and FMA (checked just above).
            return unsafe { atan2_avx2(self, x) };
        }
        atan2_base(self, x)
    }

    /// acos lanewise, in [0, π]; NaN outside [-1, 1] (module doc).
    #[inline(always)]
    pub fn acos(self) -> F4 {
        ((F4::ONE - self) * (F4::ONE + self)).sqrt().atan2(self)
    }

    /// (sin, cos) lanewise (module doc).
    #[inline(always)]
    pub fn sin_cos(self) -> (F4, F4) {
        #[cfg(target_arch = "x86_64")]
        if avx2_fma() {
            // SAFETY: the processor has AVX2 and FMA (checked just above).
            return unsafe { sin_cos_avx2(self) };
        }
        sin_cos_base(self)
    }
}

/// atan2(y, x) lanewise, in [-π, π] (module doc).
#[inline(always)]
fn atan2_body(y: F4, x: F4) -> F4 {
    let (ax, ay) = (x.abs(), y.abs());
    let swap = ay.cmp_gt(ax);
    let (lo, hi) = (swap.blend(ax, ay), swap.blend(ay, ax));
    // atan(lo/hi) = off + atan z, off = π/4 where lo/hi > tan(π/8) (compared without the
    // division).
    let medium = lo.cmp_gt(F4::splat(TAN_PI_8) * hi);
    let z = medium.blend(lo - hi, lo) / medium.blend(lo + hi, hi);
    let zz = z * z;
    let p = (z * zz).mul_add(horner(zz, &ATAN_P) / horner_monic(zz, &ATAN_Q), z);
    // The result is c + e: c a multiple of π/4 (as f64), e = ±atan z plus the low parts of
    // the multiples of π/2 taken (π/4 = PIO2_HI/2 + PIO2_LO/2).
    let quarter = F4::splat(0.5 * PIO2_HI);
    let low_quarter = F4::splat(0.5 * PIO2_LO);
    let off = medium & quarter;
    let off_lo = medium & low_quarter;
    // swap: π/2 - (off + p).
    let c1 = swap.blend(F4::splat(PIO2_HI) - off, off);
    let e1 = swap.blend(F4::splat(PIO2_LO) - off_lo - p, off_lo + p);
    // x < 0 (its sign bit, so that atan2(±0, -0) = ±π): π - (c1 + e1).
    let neg_x = sign_mask(x);
    let c2 = neg_x.blend(F4::splat(2.0 * PIO2_HI) - c1, c1);
    let e2 = neg_x.blend(F4::splat(2.0 * PIO2_LO) - e1, e1);
    // 0/0 where x = y = 0: atan2 is 0 (or π for x = -0) there.
    let zero = (ax + ay).cmp_eq(F4::ZERO);
    let r = zero.blend(neg_x & F4::splat(std::f64::consts::PI), c2 + e2);
    r.copysign(y)
}

/// (sin, cos) lanewise (module doc).
#[inline(always)]
fn sin_cos_body(x: F4) -> (F4, F4) {
    let xa = x.abs();
    let shifted = xa.mul_add(F4::splat(std::f64::consts::FRAC_2_PI), F4::splat(ROUND));
    let n = shifted - F4::splat(ROUND);
    let r = (-n).mul_add(F4::splat(PIO2_HI), xa);
    let r = (-n).mul_add(F4::splat(PIO2_LO), r);
    let rr = r * r;
    let s = (r * rr).mul_add(horner(rr, &SIN_S), r);
    let c = (rr * rr).mul_add(horner(rr, &COS_C), F4::splat(-0.5).mul_add(rr, F4::ONE));
    // n mod 4 from the low bits of `shifted`: odd n swaps sin and cos; sin changes sign for
    // n mod 4 ∈ {2, 3} (and with the sign of x), cos for n mod 4 ∈ {1, 2}.
    let odd = on_bits(shifted, |b| 0u64.wrapping_sub(b & 1));
    let sin_neg = on_bits(shifted, |b| ((b >> 1) & 1) << 63);
    let cos_neg = on_bits(shifted, |b| ((((b & 3) + 1) >> 1) & 1) << 63);
    let sin = flip_sign(flip_sign(odd.blend(c, s), sin_neg), x);
    let cos = flip_sign(odd.blend(s, c), cos_neg);
    (sin, cos)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{rngs::StdRng, Rng, SeedableRng};

    /// Distance in units in the last place (same sign, finite).
    fn ulps(a: f64, b: f64) -> u64 {
        if a == b {
            return 0;
        }
        if a.is_nan() || b.is_nan() || a.signum() != b.signum() {
            return u64::MAX;
        }
        a.to_bits().abs_diff(b.to_bits())
    }

    /// Seeded draws: uniform in [0, 1), and `spread`: uniform in [-s, s] with the scale s itself
    /// log-uniform over 1e-8..1e2.
    struct Uniform(StdRng);
    impl Uniform {
        fn new(seed: u64) -> Uniform {
            Uniform(StdRng::seed_from_u64(seed))
        }
        fn next(&mut self) -> f64 {
            self.0.gen::<f64>()
        }
        fn spread(&mut self) -> f64 {
            let s = 10f64.powf(-8.0 + 10.0 * self.next());
            s * (2.0 * self.next() - 1.0)
        }
    }

    #[allow(clippy::needless_range_loop)] // lane l of the argument and of the result
    fn check4(
        args: &[[f64; 2]],
        max_ulp: u64,
        f: impl Fn(F4, F4) -> F4,
        g: impl Fn(f64, f64) -> f64,
    ) -> u64 {
        let mut worst = 0;
        for chunk in args.chunks_exact(4) {
            let y = F4(std::array::from_fn(|l| chunk[l][0]));
            let x = F4(std::array::from_fn(|l| chunk[l][1]));
            let r = f(y, x);
            for l in 0..4 {
                let want = g(chunk[l][0], chunk[l][1]);
                let d = ulps(r.0[l], want);
                assert!(
                    d <= max_ulp,
                    "({}, {}): {} against {want} ({d} ulp)",
                    chunk[l][0],
                    chunk[l][1],
                    r.0[l]
                );
                worst = worst.max(d);
            }
        }
        worst
    }

    /// The two compiled versions give the same bits (the same IEEE operations; FMA is one
    /// rounding in both).
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn avx2_and_baseline_versions_agree_bit_for_bit() {
        if !avx2_fma() {
            return;
        }
        let mut u = Uniform::new(17);
        for _ in 0..100_000 {
            let y = F4(std::array::from_fn(|_| u.spread()));
            let x = F4(std::array::from_fn(|_| u.spread()));
            // SAFETY: AVX2 and FMA checked above.
            let (a, b) = (unsafe { atan2_avx2(y, x) }, atan2_base(y, x));
            assert_eq!(a.0.map(f64::to_bits), b.0.map(f64::to_bits));
            let (a, b) = (unsafe { sin_cos_avx2(x) }, sin_cos_base(x));
            assert_eq!(a.0 .0.map(f64::to_bits), b.0 .0.map(f64::to_bits));
            assert_eq!(a.1 .0.map(f64::to_bits), b.1 .0.map(f64::to_bits));
        }
    }

    #[test]
    fn atan2_within_two_ulp_of_the_c_library() {
        let mut u = Uniform::new(7);
        let mut args: Vec<[f64; 2]> = (0..1_000_000).map(|_| [u.spread(), u.spread()]).collect();
        // Octant edges, axes, signed zeros, equal magnitudes.
        let t = TAN_PI_8;
        for (y, x) in [
            (0.0, 1.0),
            (-0.0, 1.0),
            (0.0, -1.0),
            (-0.0, -1.0),
            (0.0, 0.0),
            (-0.0, 0.0),
            (0.0, -0.0),
            (-0.0, -0.0),
            (1.0, 0.0),
            (-1.0, -0.0),
            (1.0, 1.0),
            (-1.0, 1.0),
            (1.0, -1.0),
            (t, 1.0),
            (1.0, t),
            (-t, -1.0),
            (1e-300, 1.0),
            (1.0, 1e-300),
            (3.0, -4.0),
        ] {
            args.push([y, x]);
        }
        while args.len() % 4 != 0 {
            args.push([1.0, 2.0]);
        }
        let worst = check4(&args, 2, |y, x| y.atan2(x), f64::atan2);
        assert!(worst <= 2, "worst {worst} ulp");
    }

    #[test]
    fn acos_within_three_ulp_of_the_c_library() {
        let mut u = Uniform::new(11);
        let mut args: Vec<[f64; 2]> = (0..1_000_000)
            .map(|_| [2.0 * u.next() - 1.0, 0.0])
            .collect();
        for x in [
            -1.0,
            1.0,
            0.0,
            -0.0,
            0.5,
            -0.5,
            1.0 - 1e-12,
            -1.0 + 1e-12,
            1e-300,
        ] {
            args.push([x, 0.0]);
        }
        while args.len() % 4 != 0 {
            args.push([0.25, 0.0]);
        }
        // The square root and atan2 compound: 3 ulp (2·atan2(√(1-x), √(1+x)) measured the same).
        check4(&args, 3, |x, _| x.acos(), |x, _| x.acos());
        assert!(F4::splat(1.5).acos().0[0].is_nan());
        assert!(F4::splat(f64::NAN).acos().0[0].is_nan());
    }

    #[test]
    #[allow(clippy::needless_range_loop)] // lane l of the argument and of the results
    fn sin_cos_within_two_ulp_of_the_c_library() {
        let mut u = Uniform::new(13);
        let mut args: Vec<f64> = (0..1_000_000).map(|_| u.spread()).collect();
        let q = std::f64::consts::FRAC_PI_4;
        for k in -90..=90 {
            // Near multiples of π/4 (the reduction's and the swap's edges), up to ±70 rad.
            args.extend([k as f64 * q, k as f64 * q + 1e-9, k as f64 * q - 1e-12]);
        }
        args.extend([0.0, -0.0, 1e-300, -1e-300, 64.0, -64.0]);
        while args.len() % 4 != 0 {
            args.push(0.5);
        }
        let mut worst = 0u64;
        for chunk in args.chunks_exact(4) {
            let x = F4(std::array::from_fn(|l| chunk[l]));
            let (s, c) = x.sin_cos();
            for l in 0..4 {
                let (ws, wc) = chunk[l].sin_cos();
                for (got, want) in [(s.0[l], ws), (c.0[l], wc)] {
                    // 2 ulp, or 2⁻⁵³ absolute where the value is near zero.
                    let ok = ulps(got, want) <= 2 || (got - want).abs() <= f64::EPSILON / 2.0;
                    assert!(ok, "sin_cos({}): {got} against {want}", chunk[l]);
                    if (got - want).abs() > f64::EPSILON / 2.0 {
                        worst = worst.max(ulps(got, want));
                    }
                }
            }
        }
        assert!(worst <= 2);
        let (s, c) = F4::splat(f64::NAN).sin_cos();
        assert!(s.0[0].is_nan() && c.0[0].is_nan());
        let (s, _) = F4::splat(-0.0).sin_cos();
        assert_eq!(s.0[0].to_bits(), (-0.0f64).to_bits());
    }
}
