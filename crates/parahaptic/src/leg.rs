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
    /// Direction of l1: u1 = cos θ1 r + sin θ1 z.
    pub u1: Vector3<f64>,
    /// In-plane axis h of the lower arm plane (depends on θ4).
    pub h: Vector3<f64>,
    /// Fixed in-plane axis n of the lower arm plane.
    pub n: Vector3<f64>,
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
    ///
    /// Each angle costs one inverse trigonometric call; the unit vectors that the Jacobian needs
    /// are formed algebraically from the same quantities instead of from sines and cosines.
    pub fn leg_ik(&self, i: usize, c: &Vector3<f64>) -> Result<LegIk> {
        let dz = self.design();
        let g = &self.legs[i];
        let (r, t, z) = (g.frame.r, g.frame.t, Vector3::z());
        let (l1, l2, l3, l4, l5) = (dz.l1, dz.l2(), dz.l3, dz.l4, dz.l5);
        // Upper chain: |C - E(θ1)| = l2, i.e. d_r cos θ1 + d_z sin θ1 = K.
        let dv = c - g.a;
        let (d_r, d_z) = (dv.dot(&r), dv.z);
        let k = (dv.norm_squared() + l1 * l1 - l2 * l2) / (2.0 * l1);
        let rho2 = d_r * d_r + d_z * d_z;
        let ratio = k / rho2.sqrt();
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
        // Outward elbow: θ1 = atan2(d_z, d_r) - acos(K/ρ), the smaller elevation.
        let sb = (1.0 - ratio * ratio).max(0.0).sqrt();
        let rho = rho2.sqrt();
        let (c1, s1) = (
            (d_r * ratio + d_z * sb) / rho,
            (d_z * ratio - d_r * sb) / rho,
        );
        let theta1 = s1.atan2(c1);
        let u1 = c1 * r + s1 * z;
        let e = g.a + l1 * u1;
        let w = (c - e) / l2;
        let (w_r, w_t) = (w.dot(&r), w.dot(&t));
        let theta3 = w_t.atan2(w_r.hypot(w.z));
        let theta2 = wrap(w.z.atan2(w_r) - theta1);
        let d = e - l5 * w;
        // Lower chain: θ4 is the azimuth of e = D - B about M2's axis; then planar two-link.
        let ev = d - g.b;
        let other = self.arm_other(i);
        let (e_r, e_o) = (ev.dot(&r), ev.dot(&other));
        let theta4 = e_o.atan2(e_r);
        let rho4 = e_r.hypot(e_o);
        let h = if rho4 > 0.0 {
            (e_r * r + e_o * other) / rho4
        } else {
            r
        };
        let n = self.arm_normal(i);
        let (pa, pb) = (rho4, ev.dot(&n));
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
        // Elbow down: θ6 in (0, π); θ5 = atan2(pb, pa) - atan2(l4 sin θ6, l3 + l4 cos θ6).
        let theta6 = c6.acos();
        let (x6, y6) = (l3 + l4 * c6, l4 * (1.0 - c6 * c6).max(0.0).sqrt());
        let (cx, sx) = (pa * x6 + pb * y6, pb * x6 - pa * y6);
        let theta5 = sx.atan2(cx);
        let norm5 = cx.hypot(sx);
        let f = if norm5 > 0.0 {
            g.b + (l3 / norm5) * (cx * h + sx * n)
        } else {
            g.b + l3 * h
        };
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
            u1,
            h,
            n,
            upper_margin,
            lower_margin,
        })
    }

    /// The in-plane partner of r in the plane normal to M2's axis: t for the vertical M2,
    /// z for the Gosselin-type variant (θ4 = atan2(e·other, e·r)).
    #[inline]
    pub(crate) fn arm_other(&self, i: usize) -> Vector3<f64> {
        match self.lower_motor() {
            LowerMotor::Vertical => self.legs[i].frame.t,
            LowerMotor::Horizontal => Vector3::z(),
        }
    }

    /// The fixed in-plane axis n of the lower arm plane: z (vertical M2) or t (variant).
    #[inline]
    pub(crate) fn arm_normal(&self, i: usize) -> Vector3<f64> {
        match self.lower_motor() {
            LowerMotor::Vertical => Vector3::z(),
            LowerMotor::Horizontal => self.legs[i].frame.t,
        }
    }

    /// Partial derivatives of the lever direction w with respect to φ = θ1 + θ2 and θ3, from w:
    /// with w = cos θ3 (cos φ r + sin φ z) + sin θ3 t,
    /// ∂w/∂φ = -w_z r + w_r z and ∂w/∂θ3 = -w_t (w_r r + w_z z)/cos θ3 + cos θ3 t.
    #[inline]
    fn dw(&self, i: usize, leg: &LegIk) -> (Vector3<f64>, Vector3<f64>) {
        let fr = &self.legs[i].frame;
        let (w_r, w_t, w_z) = (leg.w.dot(&fr.r), leg.w.dot(&fr.t), leg.w.z);
        let c3 = w_r.hypot(w_z);
        let dphi = -w_z * fr.r + w_r * Vector3::z();
        let d3 = -(w_t / c3) * (w_r * fr.r + w_z * Vector3::z()) + c3 * fr.t;
        (dphi, d3)
    }

    /// ∂E/∂θ1 from the l1 direction u1 = cos θ1 r + sin θ1 z.
    #[inline]
    fn de_du1(&self, i: usize, u1: &Vector3<f64>) -> Vector3<f64> {
        let r = self.legs[i].frame.r;
        self.design().l1 * (-u1.z * r + u1.dot(&r) * Vector3::z())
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
        Matrix3::from_columns(&[self.de_du1(i, &leg.u1) + c2, c2, l2 * d3])
    }

    /// eq (24), upper branch: columns ∂D/∂θ1, ∂D/∂θ2, ∂D/∂θ3 with D = E - l5 w.
    pub fn g_upper_d(&self, i: usize, leg: &LegIk) -> Matrix3<f64> {
        let l5 = self.design().l5;
        let (dphi, d3) = self.dw(i, leg);
        let c2 = -l5 * dphi;
        Matrix3::from_columns(&[self.de_du1(i, &leg.u1) + c2, c2, -l5 * d3])
    }

    /// eq (24), lower branch: columns ∂D/∂θ4, ∂D/∂θ5, ∂D/∂θ6 of the lower arms. Each column is a
    /// 90° turn of a lever arm: about M2's axis for θ4, in the arm plane for θ5 and θ6.
    pub fn g_lower_d(&self, i: usize, leg: &LegIk) -> Matrix3<f64> {
        let r = self.legs[i].frame.r;
        let other = self.arm_other(i);
        let (h, n) = (leg.h, leg.n);
        let dh = -h.dot(&other) * r + h.dot(&r) * other;
        let in_plane = |v: Vector3<f64>| -v.dot(&n) * h + v.dot(&h) * n;
        let db = leg.d - self.legs[i].b;
        Matrix3::from_columns(&[db.dot(&h) * dh, in_plane(db), in_plane(leg.d - leg.f)])
    }
}
