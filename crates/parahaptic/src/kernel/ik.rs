//! Inverse kinematics of the whole device (§II.2, eq 10-11, model.md §4).
//!
//! | symbol | here | meaning |
//! |--------|------|---------|
//! | ᵐC = u_t + \[R\] ᵐc | `contact_points` | plate contact points in {B} (eq 10-11) |
//! | q_A | `IkSolution::q_a` | (θ1¹, θ4¹, θ1², θ4², θ1³, θ4³) (eq 26-27) |

use super::leg::leg_ik;
use super::leg::LegIk;
use super::leg::LegState;
use crate::error::Result;
use crate::lane::V3;
use crate::model::plate_point;
use crate::model::rotation;
use crate::model::Device;
use crate::model::Pose;
use nalgebra::Vector3;

/// The inverse-kinematics solution at one pose: every leg reached.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkSolution {
    pub legs: [LegIk; 3],
}

impl IkSolution {
    /// Actuated joints in the paper's order (θ1¹, θ4¹, θ1², θ4², θ1³, θ4³).
    pub fn q_a(&self) -> [f64; 6] {
        let l = &self.legs;
        [
            l[0].theta1,
            l[0].theta4,
            l[1].theta1,
            l[1].theta4,
            l[2].theta1,
            l[2].theta4,
        ]
    }

    /// Passive joints per leg: (θ2, θ3, θ5, θ6).
    pub fn passive(&self) -> [[f64; 4]; 3] {
        self.legs.map(|l| [l.theta2, l.theta3, l.theta5, l.theta6])
    }

    /// The θ5 sensor readings of the three legs.
    pub fn theta5(&self) -> [f64; 3] {
        self.legs.map(|l| l.theta5)
    }
}

/// Which chains of each leg reach a pose: `[leg][0]` upper, `[leg][1]` lower.
/// A chain after an unreachable upper chain of the same leg is reported unreachable too.
pub type Reach = [[bool; 2]; 3];

impl Device {
    /// eq (10-11): plate contact points ᵐC = u_t + \[R\] ᵐc in {B}.
    pub fn contact_points(&self, pose: &Pose) -> [Vector3<f64>; 3] {
        let rot = rotation(pose.angles.into());
        let p = V3::from_vector(&pose.p);
        self.kernel
            .legs
            .map(|g| plate_point(p, &rot, g.c_local).to_vector())
    }

    /// The kernel's IK of the three legs at a pose ([`super::leg::leg_ik`] at `f64`), with the
    /// passive angles if `PASSIVE`.
    #[inline]
    pub(crate) fn leg_states<const PASSIVE: bool>(&self, pose: &Pose) -> [LegState<f64>; 3] {
        let k = &self.kernel;
        let rot = rotation(pose.angles.into());
        let p = V3::from_vector(&pose.p);
        std::array::from_fn(|i| {
            let g = &k.legs[i];
            leg_ik::<f64, PASSIVE>(k, g, plate_point(p, &rot, g.c_local))
        })
    }

    /// Closed-form inverse kinematics. The error names the first leg and chain that does not reach
    /// (or the non-finite pose component).
    pub fn ik(&self, pose: &Pose) -> Result<IkSolution> {
        pose.check_finite()?;
        self.solution(&self.leg_states::<true>(pose))
    }

    /// The [`IkSolution`] of the kernel's leg states, or the error naming the first leg and
    /// chain that does not reach.
    #[inline]
    pub(crate) fn solution(&self, s: &[LegState<f64>; 3]) -> Result<IkSolution> {
        let legs = &self.kernel.legs;
        Ok(IkSolution {
            legs: [
                s[0].solution(0, &legs[0])?,
                s[1].solution(1, &legs[1])?,
                s[2].solution(2, &legs[2])?,
            ],
        })
    }

    /// Per-leg, per-chain reachability of a pose (all false for a non-finite pose).
    pub fn reach(&self, pose: &Pose) -> Reach {
        if pose.check_finite().is_err() {
            return [[false; 2]; 3];
        }
        self.leg_states::<false>(pose)
            .map(|s| [s.upper_ok, s.upper_ok && s.lower_ok])
    }
}
