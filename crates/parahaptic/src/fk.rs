//! Forward kinematics with the three θ5 sensors (§II.2, eq 3-7, Fig 8, model.md §5).
//!
//! | symbol | here | meaning |
//! |--------|------|---------|
//! | E | `e` | from θ1 (upper chain) |
//! | F | `f` | from θ4, θ5 (sensor) |
//! | eq (3) | sphere | \|D - E\| = l5 |
//! | eq (4) | circle | \|D - F\| = l4 in the lower arm plane |
//! | C = E + (l2/l5)(E - D) | — | the straight lever through E |
//! | eq (5) | `pose.p` | mean of the three C |
//! | eq (6-7) | `pose.angles` | R = [X Y Z] from the plate points |
//!
//! The paper keeps "the outer" circle-sphere intersection; in this model that rule is wrong for a
//! part of the workspace, so (model.md §5, **choice**) all 2³ combinations are tried and the one
//! whose plate points best fit the rigid plate (|C_i - C_j| = √3 R_t) is kept. Its fit residual is
//! returned as the sensors' consistency figure.

use crate::design::Device;
use crate::error::{Error, Result};
use crate::pose::Pose;
use nalgebra::{Matrix3, Vector3};

/// Result of the forward kinematics with sensors.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FkSolution {
    pub pose: Pose,
    /// RMS of the three plate side-length errors |C_i - C_j| - √3 R_t, m.
    pub residual: f64,
    /// Which of the two intersections each leg took: `true` for α = atan2 + acos.
    pub branch: [bool; 3],
    /// The plate contact points found, {B}.
    pub c: [Vector3<f64>; 3],
}

impl Device {
    /// Both candidate plate points of leg index `i` from its sensors (θ1, θ4, θ5).
    pub fn leg_fk_candidates(
        &self,
        i: usize,
        theta1: f64,
        theta4: f64,
        theta5: f64,
    ) -> Result<[Vector3<f64>; 2]> {
        let dz = self.design();
        let g = &self.legs[i];
        let (s1, c1) = theta1.sin_cos();
        let e = g.a + dz.l1 * (c1 * g.frame.r + s1 * Vector3::z());
        let (h, n, _) = self.arm_axes(i, theta4);
        let (s5, c5) = theta5.sin_cos();
        let f = g.b + dz.l3 * (c5 * h + s5 * n);
        // eq (3)-(4): D = F + l4 (cos α h + sin α n) with |D - E| = l5.
        let gv = e - f;
        let (gh, gn) = (gv.dot(&h), gv.dot(&n));
        let k = (dz.l4 * dz.l4 + gv.norm_squared() - dz.l5 * dz.l5) / (2.0 * dz.l4);
        let rho = gh.hypot(gn);
        let ratio = k / rho;
        if !(ratio.abs() <= 1.0) {
            return Err(Error::NoAssembly {
                leg: i + 1,
                gap: if ratio.is_finite() {
                    (ratio.abs() - 1.0) * rho
                } else {
                    f64::INFINITY
                },
            });
        }
        let base = gn.atan2(gh);
        let spread = ratio.acos();
        let scale = dz.l2() / dz.l5;
        Ok([base + spread, base - spread].map(|alpha| {
            let (sa, ca) = alpha.sin_cos();
            let d = f + dz.l4 * (ca * h + sa * n);
            e + scale * (e - d)
        }))
    }

    /// Forward kinematics from the motor angles q_A (paper order) and the θ5 sensors.
    pub fn fk(&self, q_a: &[f64; 6], theta5: &[f64; 3]) -> Result<FkSolution> {
        for (k, v) in q_a.iter().enumerate() {
            if !v.is_finite() {
                return Err(Error::NonFinite {
                    name: if k % 2 == 0 { "theta1" } else { "theta4" },
                    value: *v,
                });
            }
        }
        if let Some(v) = theta5.iter().find(|v| !v.is_finite()) {
            return Err(Error::NonFinite {
                name: "theta5",
                value: *v,
            });
        }
        let cand = [
            self.leg_fk_candidates(0, q_a[0], q_a[1], theta5[0])?,
            self.leg_fk_candidates(1, q_a[2], q_a[3], theta5[1])?,
            self.leg_fk_candidates(2, q_a[4], q_a[5], theta5[2])?,
        ];
        let side2 = 3.0 * self.design().r_t * self.design().r_t;
        let side = side2.sqrt();
        let mut best = (f64::INFINITY, [0usize; 3]);
        for combo in 0..8usize {
            let pick = [combo & 1, (combo >> 1) & 1, (combo >> 2) & 1];
            let c = [cand[0][pick[0]], cand[1][pick[1]], cand[2][pick[2]]];
            let err = |a: &Vector3<f64>, b: &Vector3<f64>| (a - b).norm() - side;
            let r2 =
                err(&c[0], &c[1]).powi(2) + err(&c[1], &c[2]).powi(2) + err(&c[2], &c[0]).powi(2);
            if r2 < best.0 {
                best = (r2, pick);
            }
        }
        let pick = best.1;
        let c = [cand[0][pick[0]], cand[1][pick[1]], cand[2][pick[2]]];
        // eq (5): the plate centre.
        let p = (c[0] + c[1] + c[2]) / 3.0;
        // eq (6)-(7): plate axes.
        let o1 = c[0] - p;
        let o2 = c[1] - p;
        let x = o1.normalize();
        let zax = o1.cross(&o2).normalize();
        let y = zax.cross(&x);
        let rot = Matrix3::from_columns(&[x, y, zax]);
        Ok(FkSolution {
            pose: Pose {
                p,
                angles: Pose::angles_of(&rot),
            },
            residual: (best.0 / 3.0).sqrt(),
            branch: pick.map(|b| b == 0),
            c,
        })
    }
}
