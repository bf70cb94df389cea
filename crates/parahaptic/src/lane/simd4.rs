//! Four f64 lanes as a plain array, for code the compiler can retarget at run time.
//!
//! `wide::f64x4` picks its instruction set when the crate is compiled (SSE2 on the baseline
//! x86-64 target), so it cannot follow a runtime feature check. [`F4`] holds `[f64; 4]` and
//! writes every operation lane by lane; inlined into a function compiled with
//! `#[target_feature(enable = "avx2,fma")]` these become 256-bit instructions, and on the
//! baseline the same source becomes SSE2 pairs. The method names are wide's (`cmp_gt`, `blend`,
//! `move_mask`, …). The transcendental functions (atan2, acos, sin/cos) are in `trig`, written
//! the same way.
//!
//! Masks follow wide's convention: a lane is all ones (true) or all zeros (false), held in an
//! `F4`, combined with `&`, `|`, `!` and used by [`F4::blend`].

use std::ops::{
    Add, AddAssign, BitAnd, BitAndAssign, BitOr, BitOrAssign, BitXor, Div, Mul, MulAssign, Neg,
    Not, Sub, SubAssign,
};

/// Four f64 lanes (or a mask of four lanes).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C, align(32))]
pub struct F4(pub [f64; 4]);

/// All ones: a true mask lane.
#[inline(always)]
fn true_lane() -> f64 {
    f64::from_bits(u64::MAX)
}

impl F4 {
    pub const ONE: F4 = F4([1.0; 4]);
    pub const ZERO: F4 = F4([0.0; 4]);

    #[inline(always)]
    pub fn splat(x: f64) -> F4 {
        F4([x; 4])
    }

    #[inline(always)]
    fn map(self, f: impl Fn(f64) -> f64) -> F4 {
        F4([f(self.0[0]), f(self.0[1]), f(self.0[2]), f(self.0[3])])
    }

    #[inline(always)]
    fn zip(self, o: F4, f: impl Fn(f64, f64) -> f64) -> F4 {
        F4([
            f(self.0[0], o.0[0]),
            f(self.0[1], o.0[1]),
            f(self.0[2], o.0[2]),
            f(self.0[3], o.0[3]),
        ])
    }

    #[inline(always)]
    fn bits(self, o: F4, f: impl Fn(u64, u64) -> u64) -> F4 {
        self.zip(o, |a, b| f64::from_bits(f(a.to_bits(), b.to_bits())))
    }

    #[inline(always)]
    fn mask(self, o: F4, f: impl Fn(f64, f64) -> bool) -> F4 {
        self.zip(o, |a, b| if f(a, b) { true_lane() } else { 0.0 })
    }

    #[inline(always)]
    pub fn to_array(self) -> [f64; 4] {
        self.0
    }

    #[inline(always)]
    pub fn as_array_ref(&self) -> &[f64; 4] {
        &self.0
    }

    #[inline(always)]
    pub fn sqrt(self) -> F4 {
        self.map(f64::sqrt)
    }

    /// self·a + b lanewise, rounded once (an FMA instruction on the AVX2 + FMA path).
    #[inline(always)]
    pub fn mul_add(self, a: F4, b: F4) -> F4 {
        F4(std::array::from_fn(|i| self.0[i].mul_add(a.0[i], b.0[i])))
    }

    #[inline(always)]
    pub fn abs(self) -> F4 {
        self.map(f64::abs)
    }

    /// Lanewise maximum; a NaN lane takes the other operand (as `f64::max` and wide).
    #[inline(always)]
    pub fn max(self, o: F4) -> F4 {
        self.zip(o, f64::max)
    }

    /// Lanewise minimum; a NaN lane takes the other operand.
    #[inline(always)]
    pub fn min(self, o: F4) -> F4 {
        self.zip(o, f64::min)
    }

    #[inline(always)]
    pub fn copysign(self, sign: F4) -> F4 {
        self.zip(sign, f64::copysign)
    }

    #[inline(always)]
    pub fn is_finite(self) -> F4 {
        self.mask(self, |a, _| a.is_finite())
    }

    #[inline(always)]
    pub fn cmp_eq(self, o: F4) -> F4 {
        self.mask(o, |a, b| a == b)
    }

    #[inline(always)]
    pub fn cmp_gt(self, o: F4) -> F4 {
        self.mask(o, |a, b| a > b)
    }

    #[inline(always)]
    pub fn cmp_ge(self, o: F4) -> F4 {
        self.mask(o, |a, b| a >= b)
    }

    #[inline(always)]
    pub fn cmp_lt(self, o: F4) -> F4 {
        self.mask(o, |a, b| a < b)
    }

    #[inline(always)]
    pub fn cmp_le(self, o: F4) -> F4 {
        self.mask(o, |a, b| a <= b)
    }

    /// `t` where the mask `self` is true, else `f`.
    #[inline(always)]
    pub fn blend(self, t: F4, f: F4) -> F4 {
        let m = self;
        F4(std::array::from_fn(|i| {
            let mb = m.0[i].to_bits();
            f64::from_bits((mb & t.0[i].to_bits()) | (!mb & f.0[i].to_bits()))
        }))
    }

    /// Bit l set when lane l's sign bit is (as wide's `move_mask`).
    #[inline(always)]
    pub fn move_mask(self) -> i32 {
        (0..4).fold(0, |acc, l| {
            acc | (((self.0[l].to_bits() >> 63) as i32) << l)
        })
    }

    #[inline(always)]
    pub fn all(self) -> bool {
        self.move_mask() == 0b1111
    }

    #[inline(always)]
    pub fn none(self) -> bool {
        self.move_mask() == 0
    }
}

impl From<[f64; 4]> for F4 {
    #[inline(always)]
    fn from(a: [f64; 4]) -> F4 {
        F4(a)
    }
}

macro_rules! arith {
    ($tr:ident, $f:ident, $atr:ident, $af:ident, $op:tt) => {
        impl $tr for F4 {
            type Output = F4;
            #[inline(always)]
            fn $f(self, o: F4) -> F4 {
                self.zip(o, |a, b| a $op b)
            }
        }
        impl $atr for F4 {
            #[inline(always)]
            fn $af(&mut self, o: F4) {
                *self = *self $op o;
            }
        }
    };
}
arith!(Add, add, AddAssign, add_assign, +);
arith!(Sub, sub, SubAssign, sub_assign, -);
arith!(Mul, mul, MulAssign, mul_assign, *);

impl Div for F4 {
    type Output = F4;
    #[inline(always)]
    fn div(self, o: F4) -> F4 {
        self.zip(o, |a, b| a / b)
    }
}

impl Neg for F4 {
    type Output = F4;
    #[inline(always)]
    fn neg(self) -> F4 {
        self.map(|a| -a)
    }
}

impl BitAnd for F4 {
    type Output = F4;
    #[inline(always)]
    fn bitand(self, o: F4) -> F4 {
        self.bits(o, |a, b| a & b)
    }
}

impl BitOr for F4 {
    type Output = F4;
    #[inline(always)]
    fn bitor(self, o: F4) -> F4 {
        self.bits(o, |a, b| a | b)
    }
}

impl BitXor for F4 {
    type Output = F4;
    #[inline(always)]
    fn bitxor(self, o: F4) -> F4 {
        self.bits(o, |a, b| a ^ b)
    }
}

impl BitAndAssign for F4 {
    #[inline(always)]
    fn bitand_assign(&mut self, o: F4) {
        *self = *self & o;
    }
}

impl BitOrAssign for F4 {
    #[inline(always)]
    fn bitor_assign(&mut self, o: F4) {
        *self = *self | o;
    }
}

impl Not for F4 {
    type Output = F4;
    #[inline(always)]
    fn not(self) -> F4 {
        self.map(|a| f64::from_bits(!a.to_bits()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn masks_and_blends_follow_the_all_ones_convention() {
        let a = F4([1.0, f64::NAN, -0.0, 3.0]);
        let b = F4::splat(1.0);
        assert_eq!(a.cmp_ge(b).move_mask(), 0b1001);
        assert_eq!(a.cmp_lt(b).move_mask(), 0b0100);
        assert_eq!(a.cmp_ge(b).0[0].to_bits(), u64::MAX);
        assert_eq!(a.cmp_ge(b).0[1].to_bits(), 0);
        assert_eq!(a.is_finite().move_mask(), 0b1101);
        assert_eq!((!a.is_finite()).move_mask(), 0b0010);
        let m = a.cmp_gt(F4::ZERO);
        assert_eq!(m.blend(b, F4::ZERO).0, [1.0, 0.0, 0.0, 1.0]);
        assert_eq!(a.max(F4::ZERO).0[1], 0.0);
        assert_eq!(F4::splat(2.0).copysign(a).0, [2.0, 2.0, -2.0, 2.0]);
        assert!((m | !m).all() && (m & !m).none());
    }
}
