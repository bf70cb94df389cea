//! One leg (Fig 7, model.md §3): closed-form inverse kinematics of its two chains and the
//! first-order influence coefficients of eq (21) and (24).
//!
//! | symbol | here | meaning |
//! |--------|------|---------|
//! | A | `a` | θ1 joint centre, R_B1 r |
//! | E | `e` | universal joint (θ2, θ3) at the end of l1 |
//! | C | `c` | plate contact point, C = E + l2 w |
//! | D | `d` | lower contact point, D = E - l5 w |
//! | B | `b` | θ4 joint centre, R_B2 r - H_B z |
//! | F | `f` | elbow θ6 between l3 and l4 |
//! | w | `w` | unit direction of the lever E→C |
//! | h, n | `h`, `n` | in-plane axes of the lower arm plane (h depends on θ4) |
//! | θ1..θ6 | `theta1`..`theta6` | joint angles, rad |

use crate::design::{Device, LowerMotor};
use crate::error::{Chain, Error, Result};
use nalgebra::{Matrix3, Vector3};

/// Joint angles and points of one leg at a pose (SI).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegIk {
    pub theta1: f64,
    pub theta2: f64,
    pub theta3: f64,
    pub theta4: f64,
    pub theta5: f64,
    pub theta6: f64,
    pub c: Vector3<f64>,
    pub d: Vector3<f64>,
    pub e: Vector3<f64>,
    pub f: Vector3<f64>,
    /// Lever direction w = (C - E)/l2.
    pub w: Vector3<f64>,
    /// 1 - |cos| of the upper chain's closing angle: 0 at the reach boundary (serial singularity).
    pub upper_margin: f64,
    /// 1 - |cos θ6|: 0 when the lower arms are stretched or folded (serial singularity).
    pub lower_margin: f64,
}

/// Wrap an angle into (-π, π].
#[inline]
pub(crate) fn wrap(a: f64) -> f64 {
    use std::f64::consts::PI;
    if a > PI {
        a - 2.0 * PI
    } else if a <= -PI {
        a + 2.0 * PI
    } else {
        a
    }
}

impl Device {
    /// Lower arm plane axes (h, n) for a given θ4 (model.md §3): vertical M2 has
    /// h = cos θ4 r + sin θ4 t, n = z; the Gosselin-type variant has h = cos θ4 r + sin θ4 z, n = t.
    #[inline]
    pub(crate) fn arm_axes(
        &self,
        i: usize,
        theta4: f64,
    ) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        let fr = &self.legs[i].frame;
        let (s, c) = theta4.sin_cos();
        match self.lower_motor() {
            LowerMotor::Vertical => {
                let h = c * fr.r + s * fr.t;
                let dh = -s * fr.r + c * fr.t;
                (h, Vector3::z(), dh)
            }
            LowerMotor::Horizontal => {
                let h = c * fr.r + s * Vector3::z();
                let dh = -s * fr.r + c * Vector3::z();
                (h, fr.t, dh)
            }
        }
    }

    /// Inverse kinematics of leg index `i` (0..3) for the plate contact point `c` in {B}
    /// (model.md §4). Errors name the leg (1-based) and the chain that cannot reach.
    pub fn leg_ik(&self, i: usize, c: &Vector3<f64>) -> Result<LegIk> {
        let dz = self.design();
        let g = &self.legs[i];
        let (r, t) = (g.frame.r, g.frame.t);
        let (l1, l2, l3, l4, l5) = (dz.l1, dz.l2(), dz.l3, dz.l4, dz.l5);
        // Upper chain: |C - E(θ1)| = l2.
        let dv = c - g.a;
        let (d_r, d_z) = (dv.dot(&r), dv.z);
        let k = (dv.norm_squared() + l1 * l1 - l2 * l2) / (2.0 * l1);
        let rho = d_r.hypot(d_z);
        let ratio = k / rho;
        let upper_margin = 1.0 - ratio.abs();
        if !(upper_margin >= 0.0) {
            return Err(Error::Unreachable {
                leg: i + 1,
                chain: Chain::Upper,
                margin: if upper_margin.is_nan() {
                    f64::NEG_INFINITY
                } else {
                    upper_margin
                },
            });
        }
        // Outward elbow: the smaller of the two elevations.
        let theta1 = d_z.atan2(d_r) - ratio.acos();
        let (s1, c1) = theta1.sin_cos();
        let e = g.a + l1 * (c1 * r + s1 * Vector3::z());
        let w = (c - e) / l2;
        let theta3 = w.dot(&t).clamp(-1.0, 1.0).asin();
        let theta2 = wrap(w.z.atan2(w.dot(&r)) - theta1);
        let d = e - l5 * w;
        // Lower chain: planar two-link in the arm plane.
        let ev = d - g.b;
        let theta4 = match self.lower_motor() {
            LowerMotor::Vertical => ev.dot(&t).atan2(ev.dot(&r)),
            LowerMotor::Horizontal => ev.z.atan2(ev.dot(&r)),
        };
        let (h, n, _) = self.arm_axes(i, theta4);
        let (pa, pb) = (ev.dot(&h), ev.dot(&n));
        let c6 = (pa * pa + pb * pb - l3 * l3 - l4 * l4) / (2.0 * l3 * l4);
        let lower_margin = 1.0 - c6.abs();
        if !(lower_margin >= 0.0) {
            return Err(Error::Unreachable {
                leg: i + 1,
                chain: Chain::Lower,
                margin: if lower_margin.is_nan() {
                    f64::NEG_INFINITY
                } else {
                    lower_margin
                },
            });
        }
        // Elbow down: θ6 in (0, π).
        let theta6 = c6.acos();
        let (s6, c6v) = theta6.sin_cos();
        let theta5 = pb.atan2(pa) - (l4 * s6).atan2(l3 + l4 * c6v);
        let (s5, c5) = theta5.sin_cos();
        let f = g.b + l3 * (c5 * h + s5 * n);
        Ok(LegIk {
            theta1,
            theta2,
            theta3,
            theta4,
            theta5,
            theta6,
            c: *c,
            d,
            e,
            f,
            w,
            upper_margin,
            lower_margin,
        })
    }

    /// Partial derivatives of the lever direction w with respect to φ = θ1 + θ2 and θ3.
    #[inline]
    fn dw(&self, i: usize, leg: &LegIk) -> (Vector3<f64>, Vector3<f64>) {
        let fr = &self.legs[i].frame;
        let phi = leg.theta1 + leg.theta2;
        let (sp, cp) = phi.sin_cos();
        let (s3, c3) = leg.theta3.sin_cos();
        let radial = cp * fr.r + sp * Vector3::z();
        let dphi = c3 * (-sp * fr.r + cp * Vector3::z());
        let d3 = -s3 * radial + c3 * fr.t;
        (dphi, d3)
    }

    /// ∂E/∂θ1 = l1 (-sin θ1 r + cos θ1 z).
    #[inline]
    pub(crate) fn de_dtheta1(&self, i: usize, theta1: f64) -> Vector3<f64> {
        let (s1, c1) = theta1.sin_cos();
        self.design().l1 * (-s1 * self.legs[i].frame.r + c1 * Vector3::z())
    }

    /// eq (21): [ᵐG_θ^c], columns ∂C/∂θ1, ∂C/∂θ2, ∂C/∂θ3 of the upper chain.
    pub fn g_theta_c(&self, i: usize, leg: &LegIk) -> Matrix3<f64> {
        let l2 = self.design().l2();
        let (dphi, d3) = self.dw(i, leg);
        let c2 = l2 * dphi;
        Matrix3::from_columns(&[self.de_dtheta1(i, leg.theta1) + c2, c2, l2 * d3])
    }

    /// eq (24), upper branch: columns ∂D/∂θ1, ∂D/∂θ2, ∂D/∂θ3 with D = E - l5 w.
    pub fn g_upper_d(&self, i: usize, leg: &LegIk) -> Matrix3<f64> {
        let l5 = self.design().l5;
        let (dphi, d3) = self.dw(i, leg);
        let c2 = -l5 * dphi;
        Matrix3::from_columns(&[self.de_dtheta1(i, leg.theta1) + c2, c2, -l5 * d3])
    }

    /// eq (24), lower branch: columns ∂D/∂θ4, ∂D/∂θ5, ∂D/∂θ6 of the lower arms.
    pub fn g_lower_d(&self, i: usize, leg: &LegIk) -> Matrix3<f64> {
        let dz = self.design();
        let (h, n, dh) = self.arm_axes(i, leg.theta4);
        let (s5, c5) = leg.theta5.sin_cos();
        let (s56, c56) = (leg.theta5 + leg.theta6).sin_cos();
        let reach = dz.l3 * c5 + dz.l4 * c56;
        let d6 = dz.l4 * (-s56 * h + c56 * n);
        let d5 = dz.l3 * (-s5 * h + c5 * n) + d6;
        Matrix3::from_columns(&[reach * dh, d5, d6])
    }
}
