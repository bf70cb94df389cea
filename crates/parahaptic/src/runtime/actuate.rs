//! Second half of a step: the torques for the wanted wrench, with the payload and torque limits.

use super::safety::fault;
use super::servo::Servo;
use super::settings::{StepFlags, StepOutput, StepStatus};
use nalgebra::Vector6;

impl Servo {
    /// Second half of a step: the torques for the wanted plate wrench at the pose of the last
    /// [`Servo::sense`], T_A = [G_A^u]ᵀ (s T_u + T_u^G) (eq 34), with the payload limits, the
    /// singularity scale s and the per-motor torque limits. Zero torque with the sense's fault
    /// status when that sense failed, or `NonFiniteInput` for a non-finite wrench.
    pub fn actuate(&mut self, wrench: &[f64; 6]) -> StepOutput {
        let (mut out, sensed) = self.last;
        let Some(sensed) = sensed else {
            return out;
        };
        let st = &self.settings;
        if wrench.iter().any(|v| !v.is_finite()) {
            return fault(out, StepStatus::NonFiniteInput);
        }
        // 7. Wanted wrench: payload limits, then the singularity scale.
        let mut w = Vector6::from_column_slice(wrench);
        let (f, m) = (w.fixed_rows::<3>(0).norm(), w.fixed_rows::<3>(3).norm());
        if f > st.max_force {
            w.fixed_rows_mut::<3>(0).scale_mut(st.max_force / f);
            out.flags.0 |= StepFlags::WRENCH_LIMITED;
        }
        if m > st.max_moment {
            w.fixed_rows_mut::<3>(3).scale_mut(st.max_moment / m);
            out.flags.0 |= StepFlags::WRENCH_LIMITED;
        }
        w *= out.wrench_scale;
        // 8. eq (34) and the torque limits: scale the whole vector, keeping its direction.
        let mut t = sensed.g_a_u_t * (w + sensed.w_g);
        let mut scale = 1.0f64;
        for k in 0..6 {
            let lim = st.torque_limits[k];
            let a = t[k].abs();
            if a > lim {
                scale = scale.min(lim / a);
            }
        }
        if !scale.is_finite() || t.iter().any(|x| !x.is_finite()) {
            return fault(out, StepStatus::Singular);
        }
        if scale < 1.0 {
            out.flags.0 |= StepFlags::TORQUE_LIMITED;
            t *= scale;
        }
        out.torque_scale = scale;
        // Final guard: every torque finite and within its limit.
        for k in 0..6 {
            let lim = st.torque_limits[k];
            out.torques[k] = t[k].clamp(-lim, lim);
        }
        let rendered =
            sensed.g_u_a.transpose() * Vector6::from_column_slice(&out.torques) - sensed.w_g;
        out.wrench = rendered.into();
        out
    }
}
