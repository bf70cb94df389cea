//! The lane type of the kinematics kernel: every piece of the model (leg IK in [`crate::kernel`],
//! the influence coefficients and [G_u^A] in [`crate::kernel`], the rotation in
//! [`crate::model`], the indices in [`crate::kernel`], the eigenvalue extremes in
//! `crate::kernel`) is written once over [`Lane`], and runs at `f64` (one pose: the public
//! `Device` methods) and at [`F4`] (four poses, one per lane: [`crate::kernel`]).
//!
//! As nalgebra's `SimdRealField` / `SimdOption`: a lane that fails a test (out of reach, a
//! singular block, an iteration that leaves the common path) is not a branch but a cleared lane
//! of a [`Lane::Mask`]; the `f64` edge turns a cleared mask into a typed [`crate::Error`] (or the
//! off-path route), the four-lane driver recomputes such a pose at `f64`.
//!
//! | symbol | here | meaning |
//! |--------|------|---------|
//! | T | [`Lane`] | `f64` or [`F4`] |
//! | mask | [`Lane::Mask`] | `bool` for `f64`; all-ones/all-zeros lanes of an [`F4`] |
//! | (x, y, z) | `V3` | a 3-vector of lanes |

use std::ops::{
    Add, AddAssign, BitAnd, BitAndAssign, BitOr, BitOrAssign, Div, Mul, MulAssign, Neg, Not, Sub,
    SubAssign,
};

mod simd4;
mod trig;
pub use simd4::F4;

/// The processor has AVX2 and FMA, the instruction set of the kernel's dispatched loops and
/// functions (std caches the check after the first call).
#[cfg(target_arch = "x86_64")]
#[inline(always)]
pub(crate) fn avx2_fma() -> bool {
    std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
}

/// For the tests comparing the dispatched loops with the baseline ones: true (after saying so
/// on stderr, `cargo test -- --nocapture` shows it) when this processor has no AVX2 + FMA or is
/// not x86_64, where the dispatch has only the baseline loop and the comparison would be of the
/// baseline with itself; the test then returns early.
#[cfg(test)]
pub(crate) fn skip_without_avx2_fma(test: &str) -> bool {
    #[cfg(target_arch = "x86_64")]
    let has = avx2_fma();
    #[cfg(not(target_arch = "x86_64"))]
    let has = false;
    if !has {
        eprintln!(
            "SKIPPED {test}: this CPU has no AVX2 + FMA (or is not x86_64), so the dispatch \
             has only the baseline loop"
        );
    }
    !has
}

/// A lane mask: which lanes passed a test.
pub trait Mask:
    Copy
    + Default
    + BitAnd<Output = Self>
    + BitOr<Output = Self>
    + Not<Output = Self>
    + BitAndAssign
    + BitOrAssign
{
    /// True in every lane.
    fn all(self) -> bool;
    /// True in no lane.
    fn none(self) -> bool;
}

/// One or several f64 values computed together (module doc). The transcendental functions are
/// the C library's for `f64` and the kernel's own polynomials (≤ 2-3 ulp, `lane/trig.rs`) for [`F4`].
pub trait Lane:
    Copy
    + Default
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
{
    type Mask: Mask;
    const ZERO: Self;
    const ONE: Self;
    /// The value `x` in every lane.
    fn splat(x: f64) -> Self;
    /// `f` lane by lane (for bit-level helpers such as the power-of-two scaling).
    fn map(self, f: impl Fn(f64) -> f64) -> Self;
    fn sqrt(self) -> Self;
    fn abs(self) -> Self;
    /// Lanewise maximum; a NaN lane takes the other operand.
    fn max(self, o: Self) -> Self;
    /// Lanewise minimum; a NaN lane takes the other operand.
    fn min(self, o: Self) -> Self;
    fn copysign(self, sign: Self) -> Self;
    /// self·a + b, rounded once.
    fn mul_add(self, a: Self, b: Self) -> Self;
    /// √(self² + o²) by the plain formula, the same in every lane type (the kernel's lengths and
    /// unit-vector components are far from overflow and underflow, where `f64::hypot` would
    /// differ).
    fn hypot(self, o: Self) -> Self;
    /// atan2(self, x).
    fn atan2(self, x: Self) -> Self;
    fn acos(self) -> Self;
    /// (sin, cos).
    fn sin_cos(self) -> (Self, Self);
    fn is_finite(self) -> Self::Mask;
    fn cmp_eq(self, o: Self) -> Self::Mask;
    fn cmp_gt(self, o: Self) -> Self::Mask;
    fn cmp_ge(self, o: Self) -> Self::Mask;
    fn cmp_lt(self, o: Self) -> Self::Mask;
    fn cmp_le(self, o: Self) -> Self::Mask;
    /// `t` where `m` is true, else `f`.
    fn select(m: Self::Mask, t: Self, f: Self) -> Self;
    /// A mask true in every lane.
    fn all_true() -> Self::Mask;
}

impl Mask for bool {
    #[inline(always)]
    fn all(self) -> bool {
        self
    }
    #[inline(always)]
    fn none(self) -> bool {
        !self
    }
}

impl Lane for f64 {
    type Mask = bool;
    const ZERO: f64 = 0.0;
    const ONE: f64 = 1.0;
    #[inline(always)]
    fn splat(x: f64) -> f64 {
        x
    }
    #[inline(always)]
    fn map(self, f: impl Fn(f64) -> f64) -> f64 {
        f(self)
    }
    #[inline(always)]
    fn sqrt(self) -> f64 {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn abs(self) -> f64 {
        f64::abs(self)
    }
    #[inline(always)]
    fn max(self, o: f64) -> f64 {
        f64::max(self, o)
    }
    #[inline(always)]
    fn min(self, o: f64) -> f64 {
        f64::min(self, o)
    }
    #[inline(always)]
    fn copysign(self, sign: f64) -> f64 {
        f64::copysign(self, sign)
    }
    #[inline(always)]
    fn mul_add(self, a: f64, b: f64) -> f64 {
        f64::mul_add(self, a, b)
    }
    #[inline(always)]
    fn hypot(self, o: f64) -> f64 {
        (self * self + o * o).sqrt()
    }
    #[inline(always)]
    fn atan2(self, x: f64) -> f64 {
        f64::atan2(self, x)
    }
    #[inline(always)]
    fn acos(self) -> f64 {
        f64::acos(self)
    }
    #[inline(always)]
    fn sin_cos(self) -> (f64, f64) {
        f64::sin_cos(self)
    }
    #[inline(always)]
    fn is_finite(self) -> bool {
        f64::is_finite(self)
    }
    #[inline(always)]
    fn cmp_eq(self, o: f64) -> bool {
        self == o
    }
    #[inline(always)]
    fn cmp_gt(self, o: f64) -> bool {
        self > o
    }
    #[inline(always)]
    fn cmp_ge(self, o: f64) -> bool {
        self >= o
    }
    #[inline(always)]
    fn cmp_lt(self, o: f64) -> bool {
        self < o
    }
    #[inline(always)]
    fn cmp_le(self, o: f64) -> bool {
        self <= o
    }
    #[inline(always)]
    fn select(m: bool, t: f64, f: f64) -> f64 {
        if m {
            t
        } else {
            f
        }
    }
    #[inline(always)]
    fn all_true() -> bool {
        true
    }
}

impl Mask for F4 {
    #[inline(always)]
    fn all(self) -> bool {
        F4::all(self)
    }
    #[inline(always)]
    fn none(self) -> bool {
        F4::none(self)
    }
}

impl Lane for F4 {
    type Mask = F4;
    const ZERO: F4 = F4::ZERO;
    const ONE: F4 = F4::ONE;
    #[inline(always)]
    fn splat(x: f64) -> F4 {
        F4::splat(x)
    }
    #[inline(always)]
    fn map(self, f: impl Fn(f64) -> f64) -> F4 {
        // Not `<[f64; 4]>::map`, which may be outlined without the caller's AVX2 + FMA.
        let a = self.0;
        F4([f(a[0]), f(a[1]), f(a[2]), f(a[3])])
    }
    #[inline(always)]
    fn sqrt(self) -> F4 {
        F4::sqrt(self)
    }
    #[inline(always)]
    fn abs(self) -> F4 {
        F4::abs(self)
    }
    #[inline(always)]
    fn max(self, o: F4) -> F4 {
        F4::max(self, o)
    }
    #[inline(always)]
    fn min(self, o: F4) -> F4 {
        F4::min(self, o)
    }
    #[inline(always)]
    fn copysign(self, sign: F4) -> F4 {
        F4::copysign(self, sign)
    }
    #[inline(always)]
    fn mul_add(self, a: F4, b: F4) -> F4 {
        F4::mul_add(self, a, b)
    }
    #[inline(always)]
    fn hypot(self, o: F4) -> F4 {
        (self * self + o * o).sqrt()
    }
    #[inline(always)]
    fn atan2(self, x: F4) -> F4 {
        F4::atan2(self, x)
    }
    #[inline(always)]
    fn acos(self) -> F4 {
        F4::acos(self)
    }
    #[inline(always)]
    fn sin_cos(self) -> (F4, F4) {
        F4::sin_cos(self)
    }
    #[inline(always)]
    fn is_finite(self) -> F4 {
        F4::is_finite(self)
    }
    #[inline(always)]
    fn cmp_eq(self, o: F4) -> F4 {
        F4::cmp_eq(self, o)
    }
    #[inline(always)]
    fn cmp_gt(self, o: F4) -> F4 {
        F4::cmp_gt(self, o)
    }
    #[inline(always)]
    fn cmp_ge(self, o: F4) -> F4 {
        F4::cmp_ge(self, o)
    }
    #[inline(always)]
    fn cmp_lt(self, o: F4) -> F4 {
        F4::cmp_lt(self, o)
    }
    #[inline(always)]
    fn cmp_le(self, o: F4) -> F4 {
        F4::cmp_le(self, o)
    }
    #[inline(always)]
    fn select(m: F4, t: F4, f: F4) -> F4 {
        m.blend(t, f)
    }
    #[inline(always)]
    fn all_true() -> F4 {
        F4::splat(f64::from_bits(u64::MAX))
    }
}

/// sqrt(max(x, 0)) keeping NaN (a rounding-negative square is 0).
#[inline(always)]
pub(crate) fn sqrt_pos<T: Lane>(x: T) -> T {
    T::select(x.cmp_lt(T::ZERO), T::ZERO, x).sqrt()
}

/// A 3-vector of lanes.
#[derive(Clone, Copy, Default, Debug, PartialEq)]
pub(crate) struct V3<T> {
    pub x: T,
    pub y: T,
    pub z: T,
}

impl<T: Lane> V3<T> {
    #[inline(always)]
    pub fn splat(v: &V3<f64>) -> V3<T> {
        V3 {
            x: T::splat(v.x),
            y: T::splat(v.y),
            z: T::splat(v.z),
        }
    }
    #[inline(always)]
    pub fn add(self, o: V3<T>) -> V3<T> {
        V3 {
            x: self.x + o.x,
            y: self.y + o.y,
            z: self.z + o.z,
        }
    }
    #[inline(always)]
    pub fn sub(self, o: V3<T>) -> V3<T> {
        V3 {
            x: self.x - o.x,
            y: self.y - o.y,
            z: self.z - o.z,
        }
    }
    #[inline(always)]
    pub fn scale(self, s: T) -> V3<T> {
        V3 {
            x: self.x * s,
            y: self.y * s,
            z: self.z * s,
        }
    }
    #[inline(always)]
    pub fn dot(self, o: V3<T>) -> T {
        self.x * o.x + self.y * o.y + self.z * o.z
    }
    #[inline(always)]
    pub fn cross(self, o: V3<T>) -> V3<T> {
        V3 {
            x: self.y * o.z - self.z * o.y,
            y: self.z * o.x - self.x * o.z,
            z: self.x * o.y - self.y * o.x,
        }
    }
    #[inline(always)]
    pub fn is_finite(self) -> T::Mask {
        self.x.is_finite() & self.y.is_finite() & self.z.is_finite()
    }
}

impl V3<f64> {
    #[inline(always)]
    pub fn from_vector(v: &nalgebra::Vector3<f64>) -> V3<f64> {
        V3 {
            x: v.x,
            y: v.y,
            z: v.z,
        }
    }
    #[inline(always)]
    pub fn to_vector(self) -> nalgebra::Vector3<f64> {
        nalgebra::Vector3::new(self.x, self.y, self.z)
    }
}

impl V3<F4> {
    /// Lane `l` as a vector.
    #[inline(always)]
    pub fn lane(&self, l: usize) -> nalgebra::Vector3<f64> {
        nalgebra::Vector3::new(self.x.0[l], self.y.0[l], self.z.0[l])
    }
}

/// A 6×6 matrix as rows: `m[i][j]` is row i, column j (numpy's (6, 6) C order); the kernel
/// forms [G_u^A] in it.
pub type Rows6 = [[f64; 6]; 6];

/// A matrix from its rows.
#[inline]
pub(crate) fn matrix6(g: &Rows6) -> nalgebra::Matrix6<f64> {
    nalgebra::Matrix6::from_fn(|i, j| g[i][j])
}

/// The rows of a matrix.
#[inline]
pub(crate) fn row_major(m: &nalgebra::Matrix6<f64>) -> Rows6 {
    std::array::from_fn(|i| std::array::from_fn(|j| m[(i, j)]))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The two lane types agree lane by lane on the operations whose result is exact (IEEE) and
    /// masks mean the same.
    #[test]
    fn f64_and_four_lanes_agree_on_exact_operations() {
        let a = [1.5, -0.0, 3.0, f64::NAN];
        let b = [2.0, 1.0, -7.25, 0.5];
        let (fa, fb) = (F4(a), F4(b));
        for l in 0..4 {
            let bits = |x: f64| x.to_bits();
            assert_eq!(bits((fa + fb).0[l]), bits(a[l] + b[l]));
            assert_eq!(bits((fa * fb).0[l]), bits(a[l] * b[l]));
            assert_eq!(bits((fa / fb).0[l]), bits(a[l] / b[l]));
            assert_eq!(bits(Lane::sqrt(fb).0[l]), bits(Lane::sqrt(b[l])));
            assert_eq!(
                bits(Lane::mul_add(fa, fb, fb).0[l]),
                bits(a[l].mul_add(b[l], b[l]))
            );
            let m = Lane::cmp_lt(fa, fb);
            assert_eq!(m.move_mask() & (1 << l) != 0, a[l] < b[l]);
            let s = <F4 as Lane>::select(m, fa, fb).0[l];
            assert_eq!(
                bits(s),
                bits(<f64 as Lane>::select(a[l] < b[l], a[l], b[l]))
            );
            assert_eq!(bits(sqrt_pos(fb).0[l]), bits(sqrt_pos(b[l])));
        }
        assert!(Mask::all(<F4 as Lane>::all_true()) && <f64 as Lane>::all_true());
    }
}
