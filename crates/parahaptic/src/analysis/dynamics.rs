//! Apparent mass and inertia at the handle (model.md §11, issue 12): the kinetic-energy matrix
//! Λ(u) of the whole device in the pose velocity, and Khatib's effective mass and inertia.
//!
//! | symbol | here | meaning |
//! |--------|------|---------|
//! | u̇ = (v, ω) | — | velocity of the plate centre and angular velocity in {B} (eq 18) |
//! | Λ(u) | [`ApparentMass::lambda`] | 6×6, T = ½ u̇ᵀ Λ u̇, kg / kg·m / kg·m² blocks |
//! | ᵐr = C_m − u_t | — | lever arm of contact point m (eq 16-17) |
//! | Ċ_m = \[I, −\[ᵐr\]×\] u̇ | — | velocity of contact point m (eq 16-17) |
//! | M_X (3×3) | — | Ẋ = M_X Ċ_m for a joint point X = E, D, F of leg m (from eq 21-25) |
//! | K_m (3×3) | `leg_energy` | leg m's kinetic energy ½ Ċ_mᵀ K_m Ċ_m (rods and rotors) |
//! | m, L | [`Masses`] `l1`, `l2`, `l5`, `l3`, `l4` | a link's mass, kg, and length, m |
//! | T_rod = (m/6)(\|v_P\|² + v_P·v_Q + \|v_Q\|²) | `rod` | a uniform slender rod P–Q |
//! | J, g | [`Motors`] `rotor_inertia`, `gear_ratio` | rotor kg·m² at the shaft; motor turns per joint turn |
//! | J g² | — | rotor inertia reflected on the joint rate θ̇1 or θ̇4 |
//! | m_p, I_T | [`Masses`] plate + handle | plate and handle at the plate centre, principal moments in {T} |
//! | S_t = Λ_tt − Λ_tr Λ_rr⁺ Λ_rt | `shorted` | ((Λ⁻¹)_tt)⁻¹, the mass felt by a pure force |
//! | S_r = Λ_rr − Λ_rt Λ_tt⁺ Λ_tr | `shorted` | ((Λ⁻¹)_rr)⁻¹, the inertia felt by a pure moment |
//! | m_eff(d) = 1/(dᵀ (Λ⁻¹)_tt d) | — | effective mass along unit d (Khatib) |
//!
//! The bodies (model.md §11, the mass model of §9 with inertia): the plate and the handle, one
//! rigid body at the plate centre, T = ½ m_p \|v\|² + ½ ωᵀ R I_T Rᵀ ω; every link a uniform
//! slender rod (mass m at its middle, m L²/12 about every axis ⟂ the rod, none about its own
//! axis) — l1 on A–E, l3 on B–F, l4 on F–D, and the lever as the two rods E–C (l2) and E–D
//! (l5) of one rigid straight body: the rod formula on each part is that body's kinetic energy
//! about its own centre of mass, so no separate combination "about E" is needed; the rotors,
//! ½ J g² θ̇², on each motor joint (the motors sit on the base, so nothing else of them moves).
//!
//! Every point velocity comes from the kernel's joint-rate maps of each leg
//! ([`crate::kernel`]: θ̇_upper = [G_θ^c]⁻¹ Ċ, θ̇_lower = [G_{l,θ}^D]⁻¹ Ḋ, eq 22 and 25) and the
//! influence columns of eq (21) and (24) ([`crate::kernel`]), the same ones that give [G_u^A]; so the
//! rotor term is exactly [G_u^A]ᵀ diag(J g²) [G_u^A].
//!
//! Effective masses: the extremes of m_eff(d) over unit d are the eigenvalues of S_t, found
//! without inverting Λ. Λ may be singular (massless bodies): S_t is then the limit of
//! ((Λ + εI)⁻¹_tt)⁻¹ as ε → 0 (the shorted operator), with Λ_rr⁺ the pseudo-inverse over the
//! eigenvalues above [`RANK_TOLERANCE`] × its largest (Cholesky when Λ_rr is clearly positive
//! definite); a direction a pure force accelerates without kinetic energy has effective mass 0. `dynamic_isotropy` = mass_min / mass_max, 1 for
//! the massless device (mass_max = 0).

use crate::error::Error;
use crate::error::Result;
use crate::kernel::IkSolution;
use crate::kernel::LegRates;
use crate::kernel::LegState;
use crate::lane::V3;
use crate::model::Device;
use crate::model::LegConst;
use crate::model::Masses;
use crate::model::Motors;
use crate::model::Pose;
use nalgebra::{Matrix3, Matrix6, Vector3};

/// An eigenvalue of Λ_rr (Λ_tt) below this × its largest counts as a free direction of the
/// pseudo-inverse (a Cholesky pivot below this × its trace sends it there), and an eigenvalue
/// of S_t (S_r) below this × the trace of Λ_tt (Λ_rr) as a zero effective mass (inertia):
/// rounding, not mass. The kinetic energy is formed to ~1e-15
/// relative, so 1e-12 leaves a factor of 1000.
pub const RANK_TOLERANCE: f64 = 1e-12;

/// The apparent mass at the handle at one pose (model.md §11).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ApparentMass {
    /// Λ(u): T = ½ u̇ᵀ Λ u̇ with u̇ = (v of the plate centre, ω in {B}); symmetric positive
    /// semi-definite; blocks kg (tt), kg·m (tr), kg·m² (rr).
    pub lambda: Matrix6<f64>,
    /// Largest effective mass over force directions, kg (largest eigenvalue of S_t).
    pub mass_max: f64,
    /// Smallest effective mass over force directions, kg (0 along a massless direction).
    pub mass_min: f64,
    /// Largest effective inertia over moment directions, kg·m² (largest eigenvalue of S_r).
    pub inertia_max: f64,
    /// Smallest effective inertia over moment directions, kg·m².
    pub inertia_min: f64,
    /// mass_min / mass_max in [0, 1]; 1 when mass_max = 0 (the massless device).
    pub dynamic_isotropy: f64,
}

impl ApparentMass {
    /// Names of the scalar measures, in [`ApparentMass::values`] order.
    pub const NAMES: [&'static str; 5] = [
        "mass_max",
        "mass_min",
        "inertia_max",
        "inertia_min",
        "dynamic_isotropy",
    ];

    /// The scalar measures in [`ApparentMass::NAMES`] order.
    pub fn values(&self) -> [f64; 5] {
        [
            self.mass_max,
            self.mass_min,
            self.inertia_max,
            self.inertia_min,
            self.dynamic_isotropy,
        ]
    }

    /// The measures of a kinetic-energy matrix Λ (module doc): the eigenvalues of the shorted
    /// blocks S_t and S_r. NaN throughout for a non-finite Λ.
    pub fn from_lambda(lambda: Matrix6<f64>) -> ApparentMass {
        let tt: Matrix3<f64> = lambda.fixed_view::<3, 3>(0, 0).into();
        let tr: Matrix3<f64> = lambda.fixed_view::<3, 3>(0, 3).into();
        let rr: Matrix3<f64> = lambda.fixed_view::<3, 3>(3, 3).into();
        let (mass_min, mass_max) = extremes(&shorted(&tt, &tr, &rr), &tt);
        let (inertia_min, inertia_max) = extremes(&shorted(&rr, &tr.transpose(), &tt), &rr);
        let dynamic_isotropy = if mass_max == 0.0 {
            1.0
        } else {
            mass_min / mass_max
        };
        ApparentMass {
            lambda,
            mass_max,
            mass_min,
            inertia_max,
            inertia_min,
            dynamic_isotropy,
        }
    }
}

/// a − b c⁺ bᵀ for the symmetric PSD blocks a, c of a PSD matrix [[a, b], [bᵀ, c]]: the
/// Schur complement of c, ((Λ⁻¹)_aa)⁻¹ when Λ is invertible and its limit otherwise. By
/// Cholesky when every pivot of c exceeds [`RANK_TOLERANCE`] × its trace (the common case:
/// the pivots of a PD matrix lie within its spectrum); otherwise by the pseudo-inverse over the
/// eigenvalues above [`RANK_TOLERANCE`] × the largest.
fn shorted(a: &Matrix3<f64>, b: &Matrix3<f64>, c: &Matrix3<f64>) -> Matrix3<f64> {
    let floor = RANK_TOLERANCE * c.trace();
    let out = match c.cholesky() {
        Some(ch) if (0..3).all(|i| ch.l_dirty()[(i, i)].powi(2) > floor) => {
            // b c⁻¹ bᵀ = (L⁻¹ bᵀ)ᵀ (L⁻¹ bᵀ).
            let mut y = b.transpose();
            ch.l_dirty().solve_lower_triangular_mut(&mut y);
            a - y.transpose() * y
        }
        _ => {
            let e = c.symmetric_eigen();
            let top = e.eigenvalues.max();
            let mut out = *a;
            for i in 0..3 {
                let mu = e.eigenvalues[i];
                if mu > RANK_TOLERANCE * top {
                    let bv = b * e.eigenvectors.column(i);
                    out -= bv * bv.transpose() / mu;
                }
            }
            out
        }
    };
    0.5 * (out + out.transpose())
}

/// (λ_min, λ_max) of the symmetric PSD `s`, each snapped to 0 below [`RANK_TOLERANCE`] × the
/// trace of `scale` (rounding of a zero); NaN for non-finite input.
fn extremes(s: &Matrix3<f64>, scale: &Matrix3<f64>) -> (f64, f64) {
    if !s.iter().chain(scale.iter()).all(|x| x.is_finite()) {
        return (f64::NAN, f64::NAN);
    }
    let floor = RANK_TOLERANCE * scale.trace();
    let ev = s.symmetric_eigenvalues();
    let snap = |x: f64| if x <= floor { 0.0 } else { x };
    (snap(ev.min()), snap(ev.max()))
}

/// ½ Ċᵀ K Ċ of a uniform slender rod P–Q of mass m whose ends move with Ṗ = M_P Ċ, Q̇ = M_Q Ċ:
/// T = (m/6)(\|Ṗ\|² + Ṗ·Q̇ + \|Q̇\|²) = ½ m \|v_mid\|² + ½ (m L²/12) \|ω_⊥\|² (axial spin ignored).
fn rod(m: f64, p: &Matrix3<f64>, q: &Matrix3<f64>) -> Matrix3<f64> {
    if m == 0.0 {
        return Matrix3::zeros();
    }
    // PᵀP + ½(PᵀQ + QᵀP) + QᵀQ = (P + ½Q)ᵀ(P + ½Q) + ¾ QᵀQ.
    let s = p + q * 0.5;
    (s.transpose() * s + q.transpose() * q * 0.75) * (m / 3.0)
}

/// The column a times the row b.
fn outer(a: V3<f64>, b: V3<f64>) -> Matrix3<f64> {
    a.to_vector() * b.to_vector().transpose()
}

/// K_m: the kinetic energy of one leg's links and rotors as ½ Ċ_mᵀ K_m Ċ_m (module doc), from
/// the leg's joint-rate maps.
fn leg_energy(
    g: &LegConst<f64>,
    leg: &LegState<f64>,
    r: &LegRates<f64>,
    masses: &Masses,
    motors: &Motors,
) -> Matrix3<f64> {
    let [q0, q1, q2] = r.q;
    let [u0, u1, u2] = r.cols.upper_d;
    // Ė = ∂E/∂θ1 θ̇1; Ḋ = [G_{u,θ}^D] θ̇_upper (eq 24); Ċ = I Ċ.
    let m_e = outer(r.cols.de, q0);
    let m_d = outer(u0, q0) + outer(u1, q1) + outer(u2, q2);
    // θ̇4 = x4·Ċ, θ̇5 = row θ5 of [G_{l,θ}^D]⁻¹ applied to Ḋ (eq 25).
    let row5 = r.lower_inv[1];
    let x5 = q0
        .scale(row5.dot(u0))
        .add(q1.scale(row5.dot(u1)))
        .add(q2.scale(row5.dot(u2)));
    // F − B = l3 (cos θ5 h + sin θ5 n): ∂F/∂θ4 = ((F − B)·h) ∂h/∂θ4 (a turn about M2's axis),
    // ∂F/∂θ5 the 90° turn of F − B in the arm plane.
    let (h, n) = (leg.h, g.n);
    let fb = leg.f.sub(g.b);
    let f4 = r.cols.dh.scale(fb.dot(h));
    let f5 = n.scale(fb.dot(h)).sub(h.scale(fb.dot(n)));
    let m_f = outer(f4, r.x4) + outer(f5, x5);
    let (zero, id) = (Matrix3::zeros(), Matrix3::identity());
    let [j_upper, j_lower] = motors.rotor_inertia;
    let [g_upper, g_lower] = motors.gear_ratio;
    rod(masses.l1, &zero, &m_e)
        + rod(masses.l2, &m_e, &id)
        + rod(masses.l5, &m_e, &m_d)
        + rod(masses.l3, &zero, &m_f)
        + rod(masses.l4, &m_f, &m_d)
        + outer(q0, q0) * (j_upper * g_upper * g_upper)
        + outer(r.x4, r.x4) * (j_lower * g_lower * g_lower)
}

/// Adds \[ᵐG_u^c\]ᵀ K \[ᵐG_u^c\] to Λ with \[ᵐG_u^c\] = \[I, −X\], X = \[ᵐr\]× (eq 16-17):
/// the blocks K, −K X, X K and −X K X (Xᵀ = −X).
fn add_leg(lambda: &mut Matrix6<f64>, k: &Matrix3<f64>, rc: &Vector3<f64>) {
    let x = rc.cross_matrix();
    let kx = k * x;
    let mut tt = lambda.fixed_view_mut::<3, 3>(0, 0);
    tt += k;
    let mut tr = lambda.fixed_view_mut::<3, 3>(0, 3);
    tr -= kx;
    let mut rt = lambda.fixed_view_mut::<3, 3>(3, 0);
    rt -= kx.transpose();
    let mut rr = lambda.fixed_view_mut::<3, 3>(3, 3);
    rr -= x * kx;
}

/// Λ(u) of the device at a solved pose for given masses and motors (module doc).
///
/// Errors at a serial singularity (a chain's joint rates are unbounded), naming the chain.
pub fn kinetic_energy_matrix(
    dev: &Device,
    pose: &Pose,
    ik: &IkSolution,
    masses: &Masses,
    motors: &Motors,
) -> Result<Matrix6<f64>> {
    let states = ik.legs.map(|l| LegState::from_leg_ik(&l));
    let (_, rates) = dev.g_u_a_rows(&pose.p, &states)?;
    let mut lambda = Matrix6::zeros();
    // Plate and handle: diag(m_p I, R I_T Rᵀ).
    let m_p = masses.plate + masses.handle;
    let i_t = Vector3::from(masses.plate_inertia) + Vector3::from(masses.handle_inertia);
    let rot = pose.rotation();
    let i_b = rot * Matrix3::from_diagonal(&i_t) * rot.transpose();
    lambda
        .fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&(Matrix3::identity() * m_p));
    lambda.fixed_view_mut::<3, 3>(3, 3).copy_from(&i_b);
    for (i, (leg, r)) in states.iter().zip(&rates).enumerate() {
        let k = leg_energy(&dev.kernel.legs[i], leg, r, masses, motors);
        add_leg(&mut lambda, &k, &(leg.c.to_vector() - pose.p));
    }
    let lambda = 0.5 * (lambda + lambda.transpose());
    if lambda.iter().all(|x| x.is_finite()) {
        Ok(lambda)
    } else {
        Err(Error::Singular { det: f64::NAN })
    }
}

/// The apparent mass (model.md §11) for the given masses and motors at a solved pose: Λ(u) and
/// its effective mass and inertia extremes ([`ApparentMass::from_lambda`]).
pub fn apparent_mass_with(
    dev: &Device,
    pose: &Pose,
    ik: &IkSolution,
    masses: &Masses,
    motors: &Motors,
) -> Result<ApparentMass> {
    let m = ApparentMass::from_lambda(kinetic_energy_matrix(dev, pose, ik, masses, motors)?);
    // A NaN measure is invalid, never a value.
    match m.values().iter().position(|v| v.is_nan()) {
        Some(k) => Err(Error::not_a_number(ApparentMass::NAMES[k])),
        None => Ok(m),
    }
}

/// The apparent mass of the device's own physical data ([`Device::physical`]) at a solved pose
/// (model.md §11): [`apparent_mass_with`] of its masses and motors. The feel measures call this.
///
/// Errors at a serial singularity, naming the chain.
pub fn apparent_mass(dev: &Device, pose: &Pose, ik: &IkSolution) -> Result<ApparentMass> {
    let ph = dev.physical();
    apparent_mass_with(dev, pose, ik, &ph.masses, &ph.motors)
}

impl Device {
    /// The apparent mass at a pose (model.md §11): IK, then Λ(u) of the device's physical data
    /// and its effective mass and inertia extremes. Errors name the unreachable or serially
    /// singular chain.
    pub fn apparent_mass(&self, pose: &Pose) -> Result<ApparentMass> {
        apparent_mass(self, pose, &self.ik(pose)?)
    }

    /// Λ(u) of the device's physical data at a solved pose (T = ½ u̇ᵀ Λ u̇).
    pub fn kinetic_energy_matrix(&self, pose: &Pose, ik: &IkSolution) -> Result<Matrix6<f64>> {
        let ph = self.physical();
        kinetic_energy_matrix(self, pose, ik, &ph.masses, &ph.motors)
    }

    /// The mass matrix in the motor rates, M_A = [G_A^u]ᵀ Λ [G_A^u] (T = ½ q̇_Aᵀ M_A q̇_A, q_A in
    /// the paper's order, eq 26-27, 33): what the motors feel, and what a simulator's joint-space
    /// inertia reduces to. Errors at a serial or parallel singularity.
    pub fn motor_mass_matrix(&self, pose: &Pose, ik: &IkSolution) -> Result<Matrix6<f64>> {
        let g_a_u = Device::g_a_u(&self.g_u_a(pose, ik)?)?;
        let m = g_a_u.transpose() * self.kinetic_energy_matrix(pose, ik)? * g_a_u;
        Ok(0.5 * (m + m.transpose()))
    }
}
