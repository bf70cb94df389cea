// Shared helpers of the integration tests (included with `mod common;`).
#![allow(dead_code)]

use parahaptic::{Device, Pose};
use rand::{rngs::StdRng, Rng, SeedableRng};

/// Random poses in the box of Table 3 around the home pose: |x|, |y| <= 0.1 m,
/// z in [0.10, 0.20] m, |θx|, |θy| <= 45°, |θz| <= 90°, kept where the device reaches.
pub fn random_reachable_poses(dev: &Device, n: usize, seed: u64, scale: f64) -> Vec<Pose> {
    let mut rng = StdRng::seed_from_u64(seed);
    let mut out = Vec::with_capacity(n);
    while out.len() < n {
        let p = Pose::new(
            rng.gen_range(-0.1..0.1) * scale,
            rng.gen_range(-0.1..0.1) * scale,
            0.15 + rng.gen_range(-0.05..0.05) * scale,
            rng.gen_range(-45f64..45.0).to_radians() * scale,
            rng.gen_range(-45f64..45.0).to_radians() * scale,
            rng.gen_range(-90f64..90.0).to_radians() * scale,
        );
        if dev.ik(&p).is_ok() {
            out.push(p);
        }
    }
    out
}
