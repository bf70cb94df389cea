//! The safety measures of the step: the singularity scale, the pose-jump check and the fault.

use super::settings::{StepOutput, StepStatus};
use crate::model::Pose;
use nalgebra::{Matrix6, Vector3};

/// C¹ smoothstep from 0 at `lo` to 1 at `hi`.
#[inline]
pub(super) fn smoothstep(lo: f64, hi: f64, x: f64) -> f64 {
    let t = ((x - lo) / (hi - lo)).clamp(0.0, 1.0);
    if t.is_nan() {
        return 0.0;
    }
    t * t * (3.0 - 2.0 * t)
}

/// Rotation angle of R_a R_bᵀ, rad.
#[inline]
pub(super) fn rotation_distance(a: &Pose, b: &Pose) -> f64 {
    let m = a.rotation() * b.rotation().transpose();
    // atan2(sin, cos) of the rotation angle: accurate near zero, unlike acos of the trace.
    let s = 0.5
        * Vector3::new(
            m[(2, 1)] - m[(1, 2)],
            m[(0, 2)] - m[(2, 0)],
            m[(1, 0)] - m[(0, 1)],
        )
        .norm();
    s.atan2(0.5 * (m.trace() - 1.0))
}

/// Frobenius isotropy estimate 1/(‖M‖_F ‖M⁻¹‖_F), M = [G_u^A][S]⁻¹, M⁻¹ = [S][G_A^u].
#[inline]
pub(super) fn frobenius_isotropy(g_u_a: &Matrix6<f64>, g_a_u: &Matrix6<f64>, l_nl: f64) -> f64 {
    let mut m2 = 0.0;
    let mut inv2 = 0.0;
    for j in 0..6 {
        let s = if j < 3 { 1.0 } else { 1.0 / l_nl };
        for i in 0..6 {
            m2 += (g_u_a[(i, j)] * s).powi(2);
            // Row j of [S][G_A^u]: scaled like column j of M.
            inv2 += (g_a_u[(j, i)] / s).powi(2);
        }
    }
    let v = 1.0 / (m2 * inv2).sqrt();
    if v.is_finite() {
        v
    } else {
        0.0
    }
}

/// Zero torque and a fault status.
#[inline]
pub(super) fn fault(mut out: StepOutput, status: StepStatus) -> StepOutput {
    out.status = status;
    out.torques = [0.0; 6];
    out.wrench = [0.0; 6];
    out
}
