//! First-order kinematics (§II.3-4, eq 16-34, model.md §6).
//!
//! | symbol | here | meaning |
//! |--------|------|---------|
//! | [ᵐG_u^c] (3×6) | [`Device::g_u_c_leg`] | Ċ_m = [I, -[ᵐr]×] u̇ (eq 16-17) |
//! | [ᵐG_θ^c] (3×3) | [`Device::g_theta_c`] | Ċ_m from the upper-chain rates θ̇1..θ̇3 (eq 21) |
//! | [ᵐG_{u,θ}^D], [ᵐG_{l,θ}^D] | [`Device::g_upper_d`], [`Device::g_lower_d`] | Ḋ_m from each branch (eq 24) |
//! | [ᵐG_{u,θ}^A] | row 1 of [ᵐG_{l,θ}^D]⁻¹[ᵐG_{u,θ}^D] | θ̇4 from the upper rates (eq 25) |
//! | [G_u^A] (6×6) | [`Device::g_u_a`] | q̇_A = [G_u^A] u̇ (eq 31-32) |
//! | [G_A^u] | [`Device::g_a_u`] | forward Jacobian, ([G_u^A])⁻¹ (eq 33) |
//! | T_u = [G_u^A]ᵀ T_A | [`Device::statics`] | eq (34) |
//!
//! The block structure of eq (23), (27) and (30) is used leg by leg: with the 9×9 block-diagonal
//! [ᵘG_c^θ] and the sparse 6×9 [G_{uθ}^A], row θ1 of leg m of [G_u^A] is e₁ᵀ[ᵐG_θ^c]⁻¹[ᵐG_u^c]
//! and row θ4 is e₁ᵀ[ᵐG_{l,θ}^D]⁻¹[ᵐG_{u,θ}^D][ᵐG_θ^c]⁻¹[ᵐG_u^c], which is the same product
//! without multiplying zeros.

use crate::design::{Device, LowerMotor};
use crate::error::{Chain, Error, Result};
use crate::ik::IkSolution;
use crate::pose::Pose;
use nalgebra::{Matrix3, Matrix3x6, Matrix6, RowVector3, RowVector6, Vector3, Vector6};

/// Settings of the singularity classification (model.md §6).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SingularityTolerance {
    /// A chain is serially singular when its reach margin (1 - |cos| of its closing angle)
    /// falls below this (default 1e-6: the Gram-matrix singular values resolve isotropy down to ~1e-8).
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

/// eq (17) as a 3×6 block for the vector ᵐr = C_m - u_t.
#[inline]
fn g_u_c_block(rc: &Vector3<f64>) -> Matrix3x6<f64> {
    Matrix3x6::new(
        1.0, 0.0, 0.0, 0.0, rc.z, -rc.y, //
        0.0, 1.0, 0.0, -rc.z, 0.0, rc.x, //
        0.0, 0.0, 1.0, rc.y, -rc.x, 0.0,
    )
}

/// Row 0 of the inverse of a 3x3 matrix: e₁ᵀ M⁻¹ (the solution of Mᵀ x = e₁).
#[inline]
fn first_row_of_inverse(m: &Matrix3<f64>) -> Option<RowVector3<f64>> {
    let inv = m.try_inverse()?;
    let row = inv.row(0).into_owned();
    row.iter().all(|x| x.is_finite()).then_some(row)
}

impl Device {
    /// eq (16-17): [ᵐG_u^c] of leg index `i` at a pose.
    pub fn g_u_c_leg(&self, pose: &Pose, ik: &IkSolution, i: usize) -> Matrix3x6<f64> {
        g_u_c_block(&(ik.legs[i].c - pose.p))
    }

    /// eq (31-32): [G_u^A] = [G_c^A][G_u^c] along the paper's route (eq 16-30).
    pub fn g_u_a(&self, pose: &Pose, ik: &IkSolution) -> Result<Matrix6<f64>> {
        let mut g = Matrix6::zeros();
        for i in 0..3 {
            let leg = &ik.legs[i];
            let serial = |chain| Error::SerialSingular { leg: i + 1, chain };
            let gu_c = self.g_u_c_leg(pose, ik, i);
            // eq (22): upper-chain rates from Ċ, first row only needed for θ1; all three for D.
            let g_theta_c_inv = self
                .g_theta_c(i, leg)
                .try_inverse()
                .ok_or(serial(Chain::Upper))?;
            // eq (25): θ̇4 row of [G_{l,θ}^D]⁻¹ [G_{u,θ}^D].
            let lower_row =
                first_row_of_inverse(&self.g_lower_d(i, leg)).ok_or(serial(Chain::Lower))?;
            let row4: RowVector3<f64> = lower_row * self.g_upper_d(i, leg);
            // eq (26-30): select the actuated rows, then eq (32).
            let row_theta1: RowVector6<f64> = g_theta_c_inv.row(0) * gu_c;
            let row_theta4: RowVector6<f64> = row4 * g_theta_c_inv * gu_c;
            g.set_row(2 * i, &row_theta1);
            g.set_row(2 * i + 1, &row_theta4);
        }
        if g.iter().all(|x| x.is_finite()) {
            Ok(g)
        } else {
            Err(Error::Singular { det: f64::NAN })
        }
    }

    /// A second, direct derivation of [G_u^A] from each chain's closure constraint, used to check
    /// [`Device::g_u_a`]:
    /// |C - E(θ1)|² = l2² gives θ̇1 = (C - E)·Ċ / ((C - E)·∂E/∂θ1); D = (1 + l5/l2) E - (l5/l2) C,
    /// and θ4 is the azimuth of D - B about M2's axis.
    pub fn g_u_a_direct(&self, pose: &Pose, ik: &IkSolution) -> Result<Matrix6<f64>> {
        let dz = self.design();
        let k = dz.l5 / dz.l2();
        let mut g = Matrix6::zeros();
        for i in 0..3 {
            let leg = &ik.legs[i];
            let fr = &self.legs[i].frame;
            let dc = self.g_u_c_leg(pose, ik, i);
            let de = self.de_dtheta1(i, leg.theta1);
            let ce = leg.c - leg.e;
            let den = ce.dot(&de);
            let row1: RowVector6<f64> = ce.transpose() * dc / den;
            let dd: Matrix3x6<f64> = (1.0 + k) * de * row1 - k * dc;
            let ev = leg.d - self.legs[i].b;
            let other = match self.lower_motor() {
                LowerMotor::Vertical => fr.t,
                LowerMotor::Horizontal => Vector3::z(),
            };
            let (er, eo) = (ev.dot(&fr.r), ev.dot(&other));
            let row4: RowVector6<f64> =
                (er * other.transpose() * dd - eo * fr.r.transpose() * dd) / (er * er + eo * eo);
            g.set_row(2 * i, &row1);
            g.set_row(2 * i + 1, &row4);
        }
        if g.iter().all(|x| x.is_finite()) {
            Ok(g)
        } else {
            Err(Error::Singular { det: f64::NAN })
        }
    }

    /// eq (33): forward Jacobian [G_A^u] = [G_u^A]⁻¹.
    pub fn g_a_u(g_u_a: &Matrix6<f64>) -> Result<Matrix6<f64>> {
        let inv = g_u_a.lu().try_inverse();
        match inv {
            Some(m) if m.iter().all(|x| x.is_finite()) => Ok(m),
            _ => Err(Error::Singular {
                det: g_u_a.determinant(),
            }),
        }
    }

    /// eq (34): the plate wrench T_u = [G_u^A]ᵀ T_A balanced by the motor torques T_A.
    pub fn statics(g_u_a: &Matrix6<f64>, torques: &Vector6<f64>) -> Vector6<f64> {
        g_u_a.transpose() * torques
    }

    /// Inverse statics: the motor torques T_A = [G_A^u]ᵀ T_u that produce the plate wrench T_u.
    pub fn torques(g_u_a: &Matrix6<f64>, wrench: &Vector6<f64>) -> Result<Vector6<f64>> {
        let lu = g_u_a.transpose().lu();
        lu.solve(wrench)
            .filter(|t| t.iter().all(|x| x.is_finite()))
            .ok_or(Error::Singular {
                det: g_u_a.determinant(),
            })
    }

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
            Ok(g) => {
                let iso = crate::indices::inverse_isotropy(&g, nominal_length);
                (g.determinant(), iso < tol.parallel_isotropy)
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
