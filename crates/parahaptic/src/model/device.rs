//! The device (model.md §1-3): a validated design, the lower-motor variant, the constant leg
//! geometry written once, as the kernel reads it ([`KernelConst`]), and the physical data.
//!
//! | symbol | here | meaning (SI, metres) |
//! |--------|------|----------------------|
//! | A | `LegConst::a` | θ1 joint centre, R_B1 r |
//! | B | `LegConst::b` | θ4 joint centre, R_B2 r - H_B z |
//! | c_m | `LegConst::c_local` | plate contact point in {T}, R_t r_m |
//! | r, t | `LegConst::r`, `LegConst::t` | radial and tangential unit vectors of the leg |
//! | other, n | `LegConst::other`, `LegConst::n` | the lower-motor variant's in-plane axes (model.md §3) |

use super::design::{Design, LegFrame, LowerMotor};
use super::physical::Physical;
use crate::error::Result;
use crate::lane::Lane;
use crate::lane::V3;
use nalgebra::Vector3;

/// The device: a validated design, the lower-motor variant, the precomputed leg geometry and
/// the physical data ([`Device::with_physical`]).
/// Immutable and cheap to copy; per-call results live in their own structs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Device {
    design: Design,
    lower_motor: LowerMotor,
    /// The leg geometry and the link lengths as the kernel reads them, stored once.
    pub(crate) kernel: KernelConst<f64>,
    /// Joint limits, solids, masses, motors (model.md §11); [`Physical::default`] from `new`.
    pub(crate) physical: Physical,
}

impl Device {
    /// A device of `design` (validated again here, so a hand-built `Design` cannot slip through),
    /// with the paper's idealised physical data.
    pub fn new(design: Design, lower_motor: LowerMotor) -> Result<Self> {
        design.validate()?;
        Ok(Device {
            design,
            lower_motor,
            kernel: KernelConst::new(&design, lower_motor),
            physical: Physical::default(),
        })
    }

    /// The paper's device (Table 2, vertical lower motors).
    pub fn paper() -> Self {
        Device::new(Design::paper(), LowerMotor::Vertical).expect("Table 2 is a valid design")
    }

    pub fn design(&self) -> &Design {
        &self.design
    }

    pub fn lower_motor(&self) -> LowerMotor {
        self.lower_motor
    }

    /// Frame of leg index `i` in 0..3.
    pub fn leg_frame(&self, i: usize) -> LegFrame {
        LegFrame::new(i)
    }
}

impl Device {
    /// A device of `design` with physical data `physical` (both validated).
    /// [`Device::new`] is this with [`Physical::default`].
    pub fn with_physical(
        design: Design,
        lower_motor: LowerMotor,
        physical: Physical,
    ) -> Result<Device> {
        physical.validate()?;
        let mut dev = Device::new(design, lower_motor)?;
        dev.physical = physical;
        Ok(dev)
    }

    /// The physical data (model.md §11).
    pub fn physical(&self) -> &Physical {
        &self.physical
    }
}

/// Constant geometry of one leg in {B} as the kernel reads it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct LegConst<T> {
    pub r: V3<T>,
    pub t: V3<T>,
    pub a: V3<T>,
    pub b: V3<T>,
    pub c_local: V3<T>,
    /// In-plane partner of r about M2's axis: t for the vertical M2, z for the variant.
    pub other: V3<T>,
    /// Fixed in-plane axis n of the lower arm plane: z for the vertical M2, t for the variant.
    pub n: V3<T>,
}

/// The device's constants as the kernel reads them: the legs, the link lengths and the
/// combinations of them that the IK divides by (computed once in [`Device::new`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct KernelConst<T> {
    pub legs: [LegConst<T>; 3],
    pub l1: T,
    pub l2: T,
    pub l3: T,
    pub l4: T,
    pub l5: T,
    /// l1² - l2².
    pub l1_sq_minus_l2_sq: T,
    /// 1/(2 l1).
    pub inv_2l1: T,
    /// 1/l2.
    pub inv_l2: T,
    /// l3² + l4².
    pub l3_sq_plus_l4_sq: T,
    /// 1/(2 l3 l4).
    pub inv_2l3l4: T,
    pub z: V3<T>,
}

/// The axes (other, n) of the lower-motor variant for a leg of radial r, tangential t (model.md
/// §3): the only place where the variant is told apart.
pub(crate) fn variant_axes(lm: LowerMotor, t: Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    match lm {
        LowerMotor::Vertical => (t, Vector3::z()),
        LowerMotor::Horizontal => (Vector3::z(), t),
    }
}

impl KernelConst<f64> {
    /// The constants of `dz` with the axes of the lower-motor variant `lm` ([`variant_axes`]).
    pub(crate) fn new(dz: &Design, lm: LowerMotor) -> KernelConst<f64> {
        let v = V3::from_vector;
        let legs = [0, 1, 2].map(|i| {
            let frame = LegFrame::new(i);
            let (other, n) = variant_axes(lm, frame.t);
            LegConst {
                r: v(&frame.r),
                t: v(&frame.t),
                a: v(&(dz.r_b1 * frame.r)),
                b: v(&(dz.r_b2 * frame.r - dz.h_b * Vector3::z())),
                c_local: v(&(dz.r_t * frame.r)),
                other: v(&other),
                n: v(&n),
            }
        });
        let (l1, l2, l3, l4) = (dz.l1, dz.l2(), dz.l3, dz.l4);
        KernelConst {
            legs,
            l1,
            l2,
            l3,
            l4,
            l5: dz.l5,
            l1_sq_minus_l2_sq: l1 * l1 - l2 * l2,
            inv_2l1: 1.0 / (2.0 * l1),
            inv_l2: 1.0 / l2,
            l3_sq_plus_l4_sq: l3 * l3 + l4 * l4,
            inv_2l3l4: 1.0 / (2.0 * l3 * l4),
            z: v(&Vector3::z()),
        }
    }
}

impl<T: Lane> KernelConst<T> {
    /// The constants broadcast to every lane.
    #[inline(always)]
    pub(crate) fn splat(k: &KernelConst<f64>) -> KernelConst<T> {
        let s = T::splat;
        KernelConst {
            legs: k.legs.map(|g| LegConst {
                r: V3::splat(&g.r),
                t: V3::splat(&g.t),
                a: V3::splat(&g.a),
                b: V3::splat(&g.b),
                c_local: V3::splat(&g.c_local),
                other: V3::splat(&g.other),
                n: V3::splat(&g.n),
            }),
            l1: s(k.l1),
            l2: s(k.l2),
            l3: s(k.l3),
            l4: s(k.l4),
            l5: s(k.l5),
            l1_sq_minus_l2_sq: s(k.l1_sq_minus_l2_sq),
            inv_2l1: s(k.inv_2l1),
            inv_l2: s(k.inv_l2),
            l3_sq_plus_l4_sq: s(k.l3_sq_plus_l4_sq),
            inv_2l3l4: s(k.inv_2l3l4),
            z: V3::splat(&k.z),
        }
    }
}
