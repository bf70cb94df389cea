//! Actuator sizing (§V, eq 48-51, model.md §9, Table 4).
//!
//! | symbol | here | meaning |
//! |--------|------|---------|
//! | T_u | — | plate wrench (force N, moment N·m about the plate centre, in {B}) |
//! | ‖T_u‖_W = (T_uᵀ W T_u)^½ ≤ (T_u)_max | [`Payload`], [`SizingSettings`] | the payload set (eq 48) |
//! | W⁻¹ | [`Payload::w_inv`] | diag(F², F², F², M², M², M²) with (T_u)_max = 1; a zero entry removes that wrench component |
//! | [G_A^u] | `g_a_u` | forward Jacobian (eq 33): u̇ = [G_A^u] q̇_A, so T_A = [G_A^u]ᵀ T_u (eq 34) |
//! | (T_An)_ext | [`ActuatorTorques::external`] | (T_u)_max √(([G_A^u]ᵀ W⁻¹ [G_A^u])_nn) (eq 50), N·m |
//! | T_An^G | [`ActuatorTorques::gravity`] | gravity torque of a [`MassModel`] ([`Device::gravity_torques`]), N·m |
//! | T_An^M | [`ActuatorTorques::required`] | max(\|T^G + T_ext\|, \|T^G − T_ext\|) (eq 51), N·m |
//! | n | motor index | paper order (θ1¹, θ4¹, θ1², θ4², θ1³, θ4³): upper motors 0, 2, 4, lower 1, 3, 5 |
//!
//! Index convention of eq (50): motor n's torque is T_An = Σ_k (G_A^u)_kn (T_u)_k, the n-th
//! *column* of [G_A^u] dotted with the wrench. Over the ellipsoid T_uᵀ W T_u ≤ (T_u)_max² its
//! largest value is (T_u)_max √(g_nᵀ W⁻¹ g_n) with g_n that column, which is the (n, n) entry of
//! [G_A^u]ᵀ W⁻¹ [G_A^u]. The three payloads of Table 4 use (T_u)_max = 1 and
//! W⁻¹ = diag(F², F², F², 0, 0, 0) ("force"), diag(0, 0, 0, M², M², M²) ("moment") and
//! diag(F², F², F², M², M², M²) ("both", W = diag(1/20², …, 1/1², …) for F = 20 N, M = 1 N·m).
//!
//! The joint limits of eq (49) are those of the dexterous workspace: the sizing is maximised over
//! its nodes at the nominal orientation ([`Over::Nominal`]) or at every orientation sample
//! ([`Over::All`]).

use super::workspace::Workspace;
use crate::error::Error;
use crate::error::Result;
use crate::model::Device;
use crate::model::MassModel;
use crate::model::Pose;
use nalgebra::{Matrix6, Vector3, Vector6};

/// The payload cases of Table 4.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Payload {
    /// Force only, |F| ≤ F (20 N).
    Force,
    /// Moment only, |M| ≤ M (1 N·m).
    Moment,
    /// Both: |F|²/F² + |M|²/M² ≤ 1.
    Both,
}

impl Payload {
    /// The three cases in Table 4's order.
    pub const ALL: [Payload; 3] = [Payload::Force, Payload::Moment, Payload::Both];

    /// "force", "moment" or "both".
    pub fn name(&self) -> &'static str {
        match self {
            Payload::Force => "force",
            Payload::Moment => "moment",
            Payload::Both => "both",
        }
    }

    /// Diagonal of W⁻¹ for (T_u)_max = 1 (eq 48), with F in N and M in N·m.
    pub fn w_inv(&self, force: f64, moment: f64) -> Vector6<f64> {
        let (f2, m2) = match self {
            Payload::Force => (force * force, 0.0),
            Payload::Moment => (0.0, moment * moment),
            Payload::Both => (force * force, moment * moment),
        };
        Vector6::new(f2, f2, f2, m2, m2, m2)
    }
}

/// Over which orientations of the workspace the torques are maximised.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Over {
    /// Every dexterous node at the nominal orientation (0, 0, 0) (Table 4's reading).
    #[default]
    Nominal,
    /// Every dexterous node at every orientation sample of the workspace's box.
    All,
}

impl Over {
    /// The name [`Over::from_str`](std::str::FromStr) reads: "nominal" or "all".
    pub fn name(self) -> &'static str {
        match self {
            Over::Nominal => "nominal",
            Over::All => "all",
        }
    }
}

impl std::str::FromStr for Over {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "nominal" => Ok(Over::Nominal),
            "all" => Ok(Over::All),
            other => Err(Error::InvalidOption {
                name: "over",
                value: other.to_string(),
                expected: "\"nominal\" or \"all\"",
            }),
        }
    }
}

/// Settings of the actuator sizing, with Table 3's payload as default.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SizingSettings {
    /// Largest plate force F, N (default 20).
    pub force: f64,
    /// Largest plate moment M, N·m (default 1).
    pub moment: f64,
    /// Mass model giving T^G (default: all zero, no gravity load).
    pub mass: MassModel,
    /// Orientations to maximise over (default [`Over::Nominal`]).
    pub over: Over,
}

impl Default for SizingSettings {
    fn default() -> Self {
        SizingSettings {
            force: 20.0,
            moment: 1.0,
            mass: MassModel::default(),
            over: Over::Nominal,
        }
    }
}

impl SizingSettings {
    /// Check the settings; the error names the first bad one.
    pub fn validate(&self) -> Result<()> {
        for (name, v, unit) in [("force", self.force, "N"), ("moment", self.moment, "N·m")] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::InvalidOption {
                    name,
                    value: format!("{v} {unit}"),
                    expected: "a finite value >= 0",
                });
            }
        }
        self.mass.validate()
    }
}

/// Motor torques at one pose, per payload case in [`Payload::ALL`] order (paper motor order).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActuatorTorques {
    /// (T_An)_ext of eq (50), N·m, ≥ 0.
    pub external: [Vector6<f64>; 3],
    /// T_An^G, N·m (zero for a zero mass model).
    pub gravity: Vector6<f64>,
    /// T_An^M of eq (51), N·m.
    pub required: [Vector6<f64>; 3],
}

/// eq (50): (T_An)_ext = (T_u)_max √(([G_A^u]ᵀ W⁻¹ [G_A^u])_nn) for every motor n, with W⁻¹
/// diagonal (`w_inv`).
pub fn external_torques(g_a_u: &Matrix6<f64>, w_inv: &Vector6<f64>, t_u_max: f64) -> Vector6<f64> {
    Vector6::from_fn(|n, _| {
        let col = g_a_u.column(n);
        let q: f64 = (0..6).map(|k| w_inv[k] * col[k] * col[k]).sum();
        t_u_max * q.sqrt()
    })
}

/// eq (51): T_An^M = max(|T_An^G + (T_An)_ext|, |T_An^G − (T_An)_ext|).
pub fn required_torques(gravity: &Vector6<f64>, external: &Vector6<f64>) -> Vector6<f64> {
    gravity.zip_map(external, |g, e| (g + e).abs().max((g - e).abs()))
}

/// The largest torque of one motor group for one payload and where it occurs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotorMax {
    /// T^M, N·m.
    pub torque: f64,
    /// The pose where it occurs.
    pub pose: Pose,
    /// Leg number (1..=3) of the motor.
    pub leg: usize,
}

/// Sizing of one payload case: the upper (θ1) and lower (θ4) motors, as Table 4 reports them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CaseSizing {
    pub payload: Payload,
    /// Largest T^M over the θ1 motors (rows 0, 2, 4).
    pub upper: MotorMax,
    /// Largest T^M over the θ4 motors (rows 1, 3, 5).
    pub lower: MotorMax,
}

/// The actuator sizing over a set of poses.
#[derive(Debug, Clone, PartialEq)]
pub struct Sizing {
    /// One entry per case of [`Payload::ALL`].
    pub cases: [CaseSizing; 3],
    /// Number of poses evaluated.
    pub poses: usize,
    /// Poses skipped because they are unreachable or singular (none for a dexterous workspace).
    pub skipped: usize,
    pub settings: SizingSettings,
}

impl Sizing {
    /// The sizing of one payload case.
    pub fn case(&self, payload: Payload) -> &CaseSizing {
        &self.cases[Payload::ALL.iter().position(|p| *p == payload).unwrap_or(0)]
    }
}

impl Device {
    /// eq (50-51) at one pose: the torques each motor must supply for every payload case.
    pub fn actuator_torques(
        &self,
        pose: &Pose,
        settings: &SizingSettings,
    ) -> Result<ActuatorTorques> {
        let ik = self.ik(pose)?;
        let g_u_a = self.g_u_a(pose, &ik)?;
        let g_a_u = Device::g_a_u(&g_u_a)?;
        let gravity = if settings.mass.is_zero() {
            Vector6::zeros()
        } else {
            self.gravity_torques(pose, &ik, &settings.mass)?
        };
        let external = Payload::ALL
            .map(|p| external_torques(&g_a_u, &p.w_inv(settings.force, settings.moment), 1.0));
        let required = external.map(|e| required_torques(&gravity, &e));
        Ok(ActuatorTorques {
            external,
            gravity,
            required,
        })
    }

    /// Maximise T^M (eq 51) over every (position, orientation) pair, in parallel. Poses that are
    /// unreachable or singular are skipped and counted; none usable is an error.
    pub fn size_actuators_at(
        &self,
        positions: &[[f64; 3]],
        orientations: &[Vector3<f64>],
        settings: &SizingSettings,
    ) -> Result<Sizing> {
        settings.validate()?;
        let poses: Vec<Pose> = positions
            .iter()
            .flat_map(|p| {
                orientations.iter().map(move |a| Pose {
                    p: Vector3::from(*p),
                    angles: *a,
                })
            })
            .collect();
        let torques = crate::par::map(&poses, |p| self.actuator_torques(p, settings).ok());
        let empty = MotorMax {
            torque: f64::NEG_INFINITY,
            pose: Pose::home(),
            leg: 0,
        };
        let mut best = [[empty; 2]; 3];
        let mut skipped = 0;
        for (pose, t) in poses.iter().zip(&torques) {
            let Some(t) = t else {
                skipped += 1;
                continue;
            };
            for (case, req) in t.required.iter().enumerate() {
                for (n, &v) in req.iter().enumerate() {
                    let slot = &mut best[case][n % 2];
                    if v > slot.torque {
                        *slot = MotorMax {
                            torque: v,
                            pose: *pose,
                            leg: n / 2 + 1,
                        };
                    }
                }
            }
        }
        if skipped == poses.len() {
            return Err(Error::InvalidOption {
                name: "positions",
                value: format!("{} poses, none reachable and non-singular", poses.len()),
                expected: "at least one dexterous pose",
            });
        }
        let cases = [0, 1, 2].map(|c| CaseSizing {
            payload: Payload::ALL[c],
            upper: best[c][0],
            lower: best[c][1],
        });
        Ok(Sizing {
            cases,
            poses: poses.len(),
            skipped,
            settings: *settings,
        })
    }

    /// Table 4 for a dexterous workspace: T^M maximised over its nodes at the nominal orientation
    /// or at every orientation sample of its box (`settings.over`).
    pub fn size_actuators(
        &self,
        workspace: &Workspace,
        settings: &SizingSettings,
    ) -> Result<Sizing> {
        let orientations = match settings.over {
            Over::Nominal => vec![Vector3::zeros()],
            Over::All => workspace.settings.orientations.samples(),
        };
        self.size_actuators_at(&workspace.points, &orientations, settings)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::WorkspaceSettings;

    #[test]
    fn external_torque_is_the_max_over_the_ellipsoid() {
        // A fixed G_A^u; sample wrench directions on the W-ellipsoid and compare.
        let g = Matrix6::from_fn(|i, j| ((i * 5 + j * 3) % 7) as f64 * 0.01 - 0.02);
        let w_inv = Payload::Both.w_inv(20.0, 1.0);
        let ext = external_torques(&g, &w_inv, 1.0);
        let mut state = 7u64;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let mut brute = Vector6::<f64>::zeros();
        for _ in 0..20000 {
            let y = Vector6::from_fn(|_, _| next()).normalize();
            let t_u = y.component_mul(&w_inv.map(f64::sqrt));
            let t_a = g.transpose() * t_u;
            brute = brute.zip_map(&t_a, |b, t| b.max(t.abs()));
        }
        for n in 0..6 {
            assert!(brute[n] <= ext[n] * (1.0 + 1e-12));
            assert!(
                brute[n] > 0.9 * ext[n],
                "motor {n}: {} vs {}",
                brute[n],
                ext[n]
            );
        }
    }

    #[test]
    fn gravity_adds_to_the_external_torque() {
        let g = Vector6::new(1.0, -2.0, 0.0, 0.5, 0.0, 0.0);
        let e = Vector6::new(3.0, 1.0, 2.0, 0.0, 0.0, 0.25);
        let m = required_torques(&g, &e);
        assert_eq!(m, Vector6::new(4.0, 3.0, 2.0, 0.5, 0.0, 0.25));
    }

    #[test]
    fn paper_design_sizing_is_of_table_4_order() {
        let dev = Device::paper();
        let ws = dev
            .dexterous_workspace(&WorkspaceSettings {
                step: 0.02,
                ..Default::default()
            })
            .unwrap();
        let s = dev.size_actuators(&ws, &SizingSettings::default()).unwrap();
        assert_eq!(s.skipped, 0);
        assert_eq!(s.poses, ws.points.len());
        let both = s.case(Payload::Both);
        let (force, moment) = (s.case(Payload::Force), s.case(Payload::Moment));
        // "both" dominates each single case and is bounded by their root sum of squares.
        for (b, f, m) in [
            (both.upper.torque, force.upper.torque, moment.upper.torque),
            (both.lower.torque, force.lower.torque, moment.lower.torque),
        ] {
            assert!(b >= f.max(m) - 1e-12);
            assert!(b <= f.hypot(m) + 1e-12);
            assert!(b > 0.5 && b < 50.0, "{b}");
        }
    }

    #[test]
    fn bad_settings_name_the_value() {
        let s = SizingSettings {
            force: -1.0,
            ..Default::default()
        };
        let e = s.validate().unwrap_err().to_string();
        assert!(e.contains("force") && e.contains("-1"), "{e}");
        assert!("sometimes".parse::<Over>().is_err());
    }
}
