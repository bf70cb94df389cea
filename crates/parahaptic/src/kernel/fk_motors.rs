//! Forward kinematics from the six motor angles alone (no θ5): Newton-Raphson on the closure
//! residual with [G_u^A] (eq 32), the servo's fallback and the batch `fk_motors_into`.
//!
//! | symbol | here | meaning |
//! |--------|------|---------|
//! | q_A | `q_a` | measured motor angles (θ1¹, θ4¹, θ1², θ4², θ1³, θ4³), rad |
//! | r(u) = q_A^ik(u) - q_A | [`closure_residual`] | closure residual, each entry wrapped to (-π, π], rad |
//! | Δu = -\[G_u^A\]⁻¹ r | — | Newton step (eq 32); p += v, R ← exp(\[ω\]×) R |

use super::ik::IkSolution;
use super::leg::wrap;
use crate::error::Error;
use crate::error::Result;
use crate::model::Device;
use crate::model::Pose;
use nalgebra::{Rotation3, Vector3, Vector6};

// ---------------------------------------------------------------------------------------------
// Forward kinematics from the six motor angles alone
// ---------------------------------------------------------------------------------------------

/// Settings of the Newton-Raphson motor-only forward kinematics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotorFkSettings {
    /// Maximum number of Newton updates.
    pub max_iterations: u32,
    /// Converged when max |r| ≤ this, rad.
    pub tolerance: f64,
    /// Largest position change of one update, m (keeps a cold start on its assembly branch).
    pub max_step_position: f64,
    /// Largest rotation of one update, rad.
    pub max_step_angle: f64,
    /// Step halvings tried when an update leaves the reachable set or does not reduce max |r|.
    pub max_backtracks: u32,
}

impl Default for MotorFkSettings {
    fn default() -> Self {
        MotorFkSettings {
            max_iterations: 30,
            tolerance: 1e-12,
            max_step_position: 0.01,
            max_step_angle: 0.1,
            max_backtracks: 6,
        }
    }
}

impl MotorFkSettings {
    /// Error naming the first setting outside its domain.
    pub fn validate(&self) -> Result<()> {
        for (name, v, max) in [
            ("motor_fk.max_iterations", self.max_iterations, 10_000),
            ("motor_fk.max_backtracks", self.max_backtracks, 60),
        ] {
            if v > max {
                return Err(Error::InvalidOption {
                    name,
                    value: v.to_string(),
                    expected: if max == 60 {
                        "an integer from 0 to 60"
                    } else {
                        "an integer from 0 to 10000"
                    },
                });
            }
        }
        let positive = [
            ("motor_fk.tolerance", self.tolerance),
            ("motor_fk.max_step_position", self.max_step_position),
            ("motor_fk.max_step_angle", self.max_step_angle),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(invalid(name, v, "a finite value > 0"));
            }
        }
        Ok(())
    }
}

pub(crate) fn invalid(name: &'static str, value: f64, expected: &'static str) -> Error {
    Error::InvalidOption {
        name,
        value: value.to_string(),
        expected,
    }
}

/// Result of the motor-only forward kinematics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotorFk {
    /// The last iterate (the solution when `converged`).
    pub pose: Pose,
    /// max |r| ≤ tolerance at `pose`.
    pub converged: bool,
    /// Newton updates applied.
    pub iterations: u32,
    /// max |q_A^ik(pose) - q_A| (wrapped), rad; infinite when the guess is not reachable.
    pub residual: f64,
    /// Inverse kinematics at `pose` (None when not even the guess is reachable).
    pub ik: Option<IkSolution>,
}

/// An angle difference wrapped to (-π, π] whatever multiple of 2π it is off by (an encoder that
/// counts turns): one shift (the kernel's [`wrap`], exact for |a| ≤ 3π), else a full reduction.
#[inline]
pub(crate) fn wrap_any(a: f64) -> f64 {
    let w = wrap(a);
    if w > -std::f64::consts::PI && w <= std::f64::consts::PI {
        return w;
    }
    if !a.is_finite() {
        return f64::NAN;
    }
    let two_pi = 2.0 * std::f64::consts::PI;
    let r = a - two_pi * (a / two_pi).round();
    wrap(r)
}

/// max |wrap(q_ik - q)| over the six motors.
#[inline]
pub(crate) fn closure_residual(ik: &IkSolution, q_a: &[f64; 6]) -> (Vector6<f64>, f64) {
    let q = ik.q_a();
    let mut r = Vector6::zeros();
    let mut m = 0.0f64;
    for k in 0..6 {
        r[k] = wrap_any(q[k] - q_a[k]);
        m = m.max(r[k].abs());
    }
    if m.is_nan() {
        m = f64::INFINITY;
    }
    (r, m)
}

/// u ⊕ α Δu: p += α v, R ← exp([α ω]×) R.
#[inline]
fn apply_increment(pose: &Pose, delta: &Vector6<f64>, alpha: f64) -> Pose {
    let v = Vector3::new(delta[0], delta[1], delta[2]) * alpha;
    let w = Vector3::new(delta[3], delta[4], delta[5]) * alpha;
    let r = Rotation3::new(w).matrix() * pose.rotation();
    Pose {
        p: pose.p + v,
        angles: Pose::angles_of(&r),
    }
}

impl Device {
    /// Forward kinematics from the six motor angles alone (no θ5 sensors): Newton-Raphson on the
    /// closure equations q_A^ik(u) = q_A, warm-started from `guess` (the previous pose in a servo
    /// loop). The Jacobian is [G_u^A] (eq 32), so the step is Δu = -[G_u^A]⁻¹ r, applied as a
    /// pose increment; angle differences are wrapped. Never panics: a non-finite input or an
    /// unreachable guess gives `converged = false`.
    ///
    /// The closure equations have up to 16 solutions (§II.2); this finds the one connected to
    /// the guess, so a cold start far from the answer may report no convergence (or, rarely, a
    /// different assembly mode). Per-update limits on the step keep it on its branch.
    pub fn fk_motors(&self, q_a: &[f64; 6], guess: &Pose, settings: &MotorFkSettings) -> MotorFk {
        let out = MotorFk {
            pose: *guess,
            converged: false,
            iterations: 0,
            residual: f64::INFINITY,
            ik: None,
        };
        if q_a.iter().any(|v| !v.is_finite()) {
            return out;
        }
        let Ok(ik) = self.ik(guess) else {
            return out;
        };
        self.fk_motors_from(q_a, guess, ik, settings)
    }

    /// [`Device::fk_motors`] with the inverse kinematics at the guess already known.
    pub(crate) fn fk_motors_from(
        &self,
        q_a: &[f64; 6],
        guess: &Pose,
        mut ik: IkSolution,
        settings: &MotorFkSettings,
    ) -> MotorFk {
        let mut out = MotorFk {
            pose: *guess,
            converged: false,
            iterations: 0,
            residual: f64::INFINITY,
            ik: None,
        };
        let mut pose = *guess;
        let (mut r, mut res) = closure_residual(&ik, q_a);
        out.ik = Some(ik);
        out.residual = res;
        while res > settings.tolerance && out.iterations < settings.max_iterations {
            let Ok(g) = self.g_u_a(&pose, &ik) else {
                break;
            };
            let Some(delta) = g.lu().solve(&r) else {
                break;
            };
            let mut delta = -delta;
            let (nv, nw) = (
                delta.fixed_rows::<3>(0).norm(),
                delta.fixed_rows::<3>(3).norm(),
            );
            let limit = (settings.max_step_position / nv).min(settings.max_step_angle / nw);
            if !(delta.iter().all(|x| x.is_finite())) {
                break;
            }
            if limit < 1.0 {
                delta *= limit;
            }
            let mut alpha = 1.0;
            let mut accepted = false;
            for _ in 0..=settings.max_backtracks {
                let trial = apply_increment(&pose, &delta, alpha);
                if let Ok(trial_ik) = self.ik(&trial) {
                    let (tr, tres) = closure_residual(&trial_ik, q_a);
                    if tres < res {
                        pose = trial;
                        ik = trial_ik;
                        r = tr;
                        res = tres;
                        accepted = true;
                        break;
                    }
                }
                alpha *= 0.5;
            }
            if !accepted {
                break;
            }
            out.iterations += 1;
        }
        out.pose = pose;
        out.ik = Some(ik);
        out.residual = res;
        out.converged = res <= settings.tolerance;
        out
    }
}
