//! The joint points of the whole mechanism at a pose, for drawing it (model.md §3, Fig 7).
//!
//! | symbol | index | meaning |
//! |--------|-------|---------|
//! | A | 0 | θ1 joint centre, R_B1 r (fixed) |
//! | B | 1 | θ4 joint centre, R_B2 r − H_B z (fixed) |
//! | C | 2 | plate contact point (spherical joint) |
//! | D | 3 | lower contact point on the lever (spherical joint) |
//! | E | 4 | universal joint at the end of l1 |
//! | F | 5 | elbow θ6 between l3 and l4 |
//!
//! The links are A–E (l1), E–C (l2), E–D (l5), B–F (l3), F–D (l4); the plate is the triangle of
//! the three C points.

use super::ik::IkSolution;
use crate::model::Device;
use nalgebra::Vector3;

/// Points A, B, C, D, E, F of each leg in {B}, m.
pub type LegPoints = [[Vector3<f64>; 6]; 3];

impl Device {
    /// The joint points A, B, C, D, E, F of every leg at a solved pose, in {B}, m.
    pub fn leg_points(&self, ik: &IkSolution) -> LegPoints {
        [0, 1, 2].map(|i| {
            let (g, l) = (&self.kernel.legs[i], &ik.legs[i]);
            [g.a.to_vector(), g.b.to_vector(), l.c, l.d, l.e, l.f]
        })
    }
}

#[cfg(test)]
mod tests {
    use crate::Device;
    use crate::Pose;

    #[test]
    fn link_lengths_hold_at_home() {
        let dev = Device::paper();
        let ik = dev.ik(&Pose::home()).unwrap();
        let d = dev.design();
        for [a, b, c, dd, e, f] in dev.leg_points(&ik) {
            for (p, q, l) in [
                (a, e, d.l1),
                (e, c, d.l2()),
                (e, dd, d.l5),
                (b, f, d.l3),
                (f, dd, d.l4),
            ] {
                assert!(((p - q).norm() - l).abs() < 1e-12);
            }
        }
    }
}
