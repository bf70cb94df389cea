//! Gravity loads of a lumped mass model (model.md §9, the T^G of eq 51), shared by the servo
//! runtime's gravity compensation and by actuator sizing.
//!
//! | symbol | here | meaning |
//! |--------|------|---------|
//! | m_k | [`MassModel`] fields | lumped masses, kg: plate + handle at the plate centre, each link at its middle |
//! | g | [`GRAVITY`] | 9.81 m/s² along -z of {B} |
//! | p_k | — | position of mass k in {B}, m |
//! | U = g Σ m_k z_k | [`Device::potential_energy`] | gravitational potential energy, J |
//! | ∂p_k/∂u | — | 3×6, from the kernel's per-leg joint rates θ̇_upper = [G_θ^c]⁻¹ Ċ (eq 22), θ̇_lower = [G_{l,θ}^D]⁻¹[G_{u,θ}^D] θ̇_upper (eq 25), [`crate::kernel`] |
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

use super::ik::IkSolution;
use super::jacobian::over_u;
use super::jacobian::LegRates;
use super::leg::LegState;
use crate::error::Error;
use crate::error::Result;
use crate::lane::matrix6;
use crate::lane::Lane;
use crate::lane::V3;
use crate::model::Device;
use crate::model::KernelConst;
use crate::model::Pose;
use crate::model::{MassModel, GRAVITY};
use nalgebra::{Matrix6, Vector6};

/// The masses of a [`MassModel`] in every lane, for [`gravity_wrench_of_rates`].
#[derive(Clone, Copy)]
pub(crate) struct MassLanes<T> {
    pub plate: T,
    pub l1: T,
    pub l2: T,
    pub l3: T,
    pub l4: T,
    pub l5: T,
}

impl<T: Lane> MassLanes<T> {
    #[inline(always)]
    pub(crate) fn splat(m: &MassModel) -> Self {
        MassLanes {
            plate: T::splat(m.plate),
            l1: T::splat(m.l1),
            l2: T::splat(m.l2),
            l3: T::splat(m.l3),
            l4: T::splat(m.l4),
            l5: T::splat(m.l5),
        }
    }
}

/// T_u^G = -Σ m_k (∂p_k/∂u)ᵀ g (module doc) from the kernel's IK states and joint-rate maps
/// (θ̇_upper = [G_θ^c]⁻¹ Ċ, θ̇_lower = [G_{l,θ}^D]⁻¹[G_{u,θ}^D] θ̇_upper, eq 22-30), written once
/// over [`Lane`]: the one-pose [`Device::gravity_wrench`] at `f64` and the batch
/// ([`crate::batch::gravity_torques_into`]) four poses at a time. The states need no passive
/// angles. Non-finite where a chain is serially singular.
#[inline(always)]
pub(crate) fn gravity_wrench_of_rates<T: Lane>(
    k: &KernelConst<T>,
    mass: &MassLanes<T>,
    states: &[LegState<T>; 3],
    rates: &[LegRates<T>; 3],
    p: V3<T>,
) -> [T; 6] {
    // ∂z_plate/∂u = e_z on the translation.
    let mut dz_du = [T::ZERO, T::ZERO, mass.plate, T::ZERO, T::ZERO, T::ZERO];
    let ez = k.z;
    let half = T::splat(0.5);
    for (i, (leg, r)) in states.iter().zip(rates).enumerate() {
        // The z rates over Ċ (rows over u̇ by eq 16-17 at the end): Ė = ∂E/∂θ1 θ̇1,
        // Ḋ = [G_{u,θ}^D] θ̇_upper (eq 24), and θ̇4, θ̇5 of the lower chain (eq 25).
        let [q0, q1, q2] = r.q;
        let u = r.cols.upper_d;
        let dz_e = q0.scale(r.cols.de.z);
        let dz_d = q0.scale(u[0].z).add(q1.scale(u[1].z)).add(q2.scale(u[2].z));
        let row5 = r.lower_inv[1];
        let theta5_rate = q0
            .scale(row5.dot(u[0]))
            .add(q1.scale(row5.dot(u[1])))
            .add(q2.scale(row5.dot(u[2])));
        // F - B = l3 (cos θ5 h + sin θ5 n): F moves with θ4 (through h) and θ5. The lever's
        // components l3 cos θ5 = (F - B)·h and l3 sin θ5 = (F - B)·n come from the IK's points,
        // not from θ5 (so the batch needs no passive angles: fewer inverse trigonometric calls).
        let n = k.legs[i].n;
        let fb = leg.f.sub(k.legs[i].b);
        let (l3c5, l3s5) = (fb.dot(leg.h), fb.dot(n));
        let df_dtheta4_z = l3c5 * r.cols.dh.z;
        let df_dtheta5_z = -l3s5 * leg.h.z + l3c5 * n.z;
        let dz_f =
            r.x4.scale(df_dtheta4_z)
                .add(theta5_rate.scale(df_dtheta5_z));
        // Midpoints: ∂z_mid = ½ (∂z_end1 + ∂z_end2); A and B are fixed.
        let y = dz_e
            .scale(mass.l1)
            .add(dz_e.add(ez).scale(mass.l2))
            .add(dz_e.add(dz_d).scale(mass.l5))
            .add(dz_f.scale(mass.l3))
            .add(dz_f.add(dz_d).scale(mass.l4))
            .scale(half);
        let row = over_u(y, leg.c.sub(p));
        for (a, b) in dz_du.iter_mut().zip(row) {
            *a += b;
        }
    }
    let g = T::splat(GRAVITY);
    dz_du.map(|x| g * x)
}

impl Device {
    /// U = g Σ m_k z_k, J: the potential energy of the mass model at a reached pose (datum: the
    /// base plane z = 0).
    pub fn potential_energy(&self, pose: &Pose, ik: &IkSolution, mass: &MassModel) -> f64 {
        let mut weighted_z = mass.plate * pose.p.z;
        for (i, leg) in ik.legs.iter().enumerate() {
            let (a, b) = (
                self.kernel.legs[i].a.to_vector(),
                self.kernel.legs[i].b.to_vector(),
            );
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
    /// velocities are the kernel's that give the actuated rows (θ̇_upper = [G_θ^c]⁻¹ Ċ,
    /// θ̇_lower = [G_{l,θ}^D]⁻¹[G_{u,θ}^D] θ̇_upper, eq 22-30, [`crate::kernel`]), so the servo
    /// step pays for them once.
    pub fn g_u_a_and_gravity_wrench(
        &self,
        pose: &Pose,
        ik: &IkSolution,
        mass: &MassModel,
    ) -> Result<(Matrix6<f64>, Vector6<f64>)> {
        let states = ik.legs.map(|l| LegState::from_leg_ik(&l));
        let (g, rates) = self.g_u_a_rows(&pose.p, &states)?;
        let masses = MassLanes::splat(mass);
        let w = Vector6::from(gravity_wrench_of_rates(
            &self.kernel,
            &masses,
            &states,
            &rates,
            V3::from_vector(&pose.p),
        ));
        if w.iter().all(|x| x.is_finite()) {
            Ok((matrix6(&g), w))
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
