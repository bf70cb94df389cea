//! Gravity loads of a lumped mass model (model.md §9, the T^G of eq 51), shared by the servo
//! runtime's gravity compensation and by actuator sizing.
//!
//! | symbol | here | meaning |
//! |--------|------|---------|
//! | m_k | [`MassModel`] fields | lumped masses, kg: plate + handle at the plate centre, each link at its middle |
//! | g | [`GRAVITY`] | 9.81 m/s² along -z of {B} |
//! | p_k | — | position of mass k in {B}, m |
//! | U = g Σ m_k z_k | [`Device::potential_energy`] | gravitational potential energy, J |
//! | ∂p_k/∂u | — | 3×6, from the per-leg joint rates θ̇_upper = [G_θ^c]⁻¹ Ċ (eq 22), θ̇_lower = [G_{l,θ}^D]⁻¹[G_{u,θ}^D] θ̇_upper (eq 25) |
//! | T_u^G = -Σ m_k (∂p_k/∂u)ᵀ g | [`Device::gravity_wrench`] | plate wrench that balances gravity, (N, N·m) |
//! | [G_u^A], T_u^G | [`Device::g_u_a_and_gravity_wrench`] | both in one pass (shared joint-rate maps) |
//! | T^G = [G_A^u]ᵀ T_u^G | [`Device::gravity_torques`] | motor torques holding the device static (virtual work, eq 34), N·m |
//!
//! Virtual work: the motors hold the device still against gravity when T^Gᵀ δq_A = δU for every
//! virtual displacement, i.e. T^G = ∂U/∂q_A = -Σ_k m_k (∂p_k/∂q_A)ᵀ g with
//! ∂p_k/∂q_A = (∂p_k/∂u) [G_A^u]. The pose velocity u̇ = (v, ω) is the one of eq (18) (ω in {B}).
//!
//! Link midpoints per leg (model.md §3): l1 between A and E, l2 between E and C, l5 between E
//! and D, l3 between B and F, l4 between F and D.

use crate::design::Device;
use crate::error::{Chain, Error, Result};
use crate::ik::IkSolution;
use crate::pose::Pose;
use nalgebra::{Matrix3, Matrix3x6, Matrix6, RowVector6, Vector6};

/// Gravitational acceleration, m/s², acting along -z of the base frame {B}.
pub const GRAVITY: f64 = 9.81;

/// Lumped masses in kg (model.md §9). `Default` is all zero (no gravity load).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MassModel {
    /// Top plate and handle, at the plate centre.
    pub plate: f64,
    /// Link l1 (A-E), at its middle; the same on each of the three legs.
    pub l1: f64,
    /// Lever part l2 (E-C), at its middle.
    pub l2: f64,
    /// Lower arm l3 (B-F), at its middle.
    pub l3: f64,
    /// Lower arm l4 (F-D), at its middle.
    pub l4: f64,
    /// Lever extension l5 (E-D), at its middle.
    pub l5: f64,
}

impl MassModel {
    /// A validated mass model (every mass finite and ≥ 0).
    pub fn new(plate: f64, l1: f64, l2: f64, l3: f64, l4: f64, l5: f64) -> Result<Self> {
        let m = MassModel {
            plate,
            l1,
            l2,
            l3,
            l4,
            l5,
        };
        m.validate()?;
        Ok(m)
    }

    /// The masses with their names, in constructor order.
    pub fn named(&self) -> [(&'static str, f64); 6] {
        [
            ("plate", self.plate),
            ("l1", self.l1),
            ("l2", self.l2),
            ("l3", self.l3),
            ("l4", self.l4),
            ("l5", self.l5),
        ]
    }

    /// Error naming the first mass that is not finite or is negative.
    pub fn validate(&self) -> Result<()> {
        for (name, value) in self.named() {
            if !(value.is_finite() && value >= 0.0) {
                return Err(Error::InvalidOption {
                    name,
                    value: format!("{value} kg"),
                    expected: "a finite mass >= 0 kg",
                });
            }
        }
        Ok(())
    }

    /// Total moving mass, kg (plate plus three legs).
    pub fn total(&self) -> f64 {
        self.plate + 3.0 * (self.l1 + self.l2 + self.l3 + self.l4 + self.l5)
    }

    /// True when every mass is zero (the gravity load vanishes).
    pub fn is_zero(&self) -> bool {
        self.named().iter().all(|(_, m)| *m == 0.0)
    }
}

impl Device {
    /// U = g Σ m_k z_k, J: the potential energy of the mass model at a reached pose (datum: the
    /// base plane z = 0).
    pub fn potential_energy(&self, pose: &Pose, ik: &IkSolution, mass: &MassModel) -> f64 {
        let mut weighted_z = mass.plate * pose.p.z;
        for (i, leg) in ik.legs.iter().enumerate() {
            let (a, b) = (self.legs[i].a, self.legs[i].b);
            weighted_z += 0.5
                * (mass.l1 * (a.z + leg.e.z)
                    + mass.l2 * (leg.e.z + leg.c.z)
                    + mass.l5 * (leg.e.z + leg.d.z)
                    + mass.l3 * (b.z + leg.f.z)
                    + mass.l4 * (leg.f.z + leg.d.z));
        }
        GRAVITY * weighted_z
    }

    /// T_u^G = -Σ m_k (∂p_k/∂u)ᵀ g = ∂U/∂u: the plate wrench (force, moment about the plate
    /// centre, in {B}) that balances the mass model's weight, with u̇ = (v, ω) as in eq (18).
    ///
    /// Errors at a serial singularity (the joint rates of a chain are unbounded).
    pub fn gravity_wrench(
        &self,
        pose: &Pose,
        ik: &IkSolution,
        mass: &MassModel,
    ) -> Result<Vector6<f64>> {
        Ok(self.g_u_a_and_gravity_wrench(pose, ik, mass)?.1)
    }

    /// [G_u^A] (eq 32) and T_u^G in one pass: the per-leg joint-rate maps that give the link
    /// velocities are the same that give the actuated rows (θ̇1 = row 1 of [G_θ^c]⁻¹[G_u^c],
    /// θ̇4 = row 1 of [G_{l,θ}^D]⁻¹[G_{u,θ}^D][G_θ^c]⁻¹[G_u^c], eq 22-30), so the servo step pays
    /// for them once.
    pub fn g_u_a_and_gravity_wrench(
        &self,
        pose: &Pose,
        ik: &IkSolution,
        mass: &MassModel,
    ) -> Result<(Matrix6<f64>, Vector6<f64>)> {
        let mut g_u_a = Matrix6::zeros();
        // ∂z_plate/∂u = e_z on the translation.
        let mut dz_du = RowVector6::new(0.0, 0.0, mass.plate, 0.0, 0.0, 0.0);
        let l3 = self.design().l3;
        for (i, leg) in ik.legs.iter().enumerate() {
            let serial = |chain| Error::SerialSingular { leg: i + 1, chain };
            // Ċ = [G_u^c] u̇ (eq 16-17).
            let j_c: Matrix3x6<f64> = self.g_u_c_leg(pose, ik, i);
            // eq (22): θ̇_upper = [G_θ^c]⁻¹ Ċ.
            let g_theta_c_inv: Matrix3<f64> = self
                .g_theta_c(i, leg)
                .try_inverse()
                .ok_or(serial(Chain::Upper))?;
            let j_up: Matrix3x6<f64> = g_theta_c_inv * j_c;
            // Ė = ∂E/∂θ1 θ̇1; Ḋ = [G_{u,θ}^D] θ̇_upper (eq 24).
            let dz_e: RowVector6<f64> = self.de_dtheta1(i, leg.theta1).z * j_up.row(0);
            let g_upper_d = self.g_upper_d(i, leg);
            let dz_d: RowVector6<f64> = g_upper_d.row(2) * j_up;
            let dz_c: RowVector6<f64> = j_c.row(2).into_owned();
            // eq (25): θ̇_lower = [G_{l,θ}^D]⁻¹ [G_{u,θ}^D] θ̇_upper; F moves with θ4 and θ5.
            let g_lower_d_inv = self
                .g_lower_d(i, leg)
                .try_inverse()
                .ok_or(serial(Chain::Lower))?;
            let j_low: Matrix3x6<f64> = g_lower_d_inv * g_upper_d * j_up;
            // eq (26-32): the actuated rows θ̇1, θ̇4 of leg m.
            g_u_a.set_row(2 * i, &j_up.row(0));
            g_u_a.set_row(2 * i + 1, &j_low.row(0));
            let (h, n, dh) = self.arm_axes(i, leg.theta4);
            let (s5, c5) = leg.theta5.sin_cos();
            let df_dtheta4_z = l3 * c5 * dh.z;
            let df_dtheta5_z = l3 * (-s5 * h.z + c5 * n.z);
            let dz_f: RowVector6<f64> = df_dtheta4_z * j_low.row(0) + df_dtheta5_z * j_low.row(1);
            // Midpoints: ∂z_mid = ½ (∂z_end1 + ∂z_end2); A and B are fixed.
            dz_du += 0.5
                * (mass.l1 * dz_e
                    + mass.l2 * (dz_e + dz_c)
                    + mass.l5 * (dz_e + dz_d)
                    + mass.l3 * dz_f
                    + mass.l4 * (dz_f + dz_d));
        }
        let w = GRAVITY * dz_du.transpose();
        if w.iter().chain(g_u_a.iter()).all(|x| x.is_finite()) {
            Ok((g_u_a, w))
        } else {
            Err(Error::Singular { det: f64::NAN })
        }
    }

    /// T^G: the motor torques (paper order θ1¹, θ4¹, θ1², θ4², θ1³, θ4³) that hold the device
    /// static against gravity, T^G = [G_A^u]ᵀ T_u^G (virtual work with eq 33-34), N·m.
    pub fn gravity_torques(
        &self,
        pose: &Pose,
        ik: &IkSolution,
        mass: &MassModel,
    ) -> Result<Vector6<f64>> {
        let g_u_a = self.g_u_a(pose, ik)?;
        Device::torques(&g_u_a, &self.gravity_wrench(pose, ik, mass)?)
    }
}
