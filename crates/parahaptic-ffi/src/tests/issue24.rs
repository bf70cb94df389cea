//! Issue 24 through the C ABI: a huge wanted wrench is rendered at the payload limit along its
//! direction (not zero); `ph_servo_set_pose` refuses a pose the device cannot take and forgets
//! the last sense; `ph_servo_actuate` without a sense says so (`PH_STATUS_NOT_SENSED`).

use crate::*;
use parahaptic_core::{Device, Pose};
use std::ptr::{null, null_mut};

fn servo_with(s: &PhServoSettings) -> *mut PhServo {
    let mut d = std::mem::MaybeUninit::<PhDesign>::uninit();
    let mut servo = null_mut();
    unsafe {
        assert_eq!(ph_design_paper(d.as_mut_ptr()), PhStatus::Ok);
        assert_eq!(
            ph_servo_create(d.as_ptr(), null(), s, &mut servo),
            PhStatus::Ok
        );
    }
    servo
}

fn default_settings() -> PhServoSettings {
    let mut s = std::mem::MaybeUninit::<PhServoSettings>::uninit();
    unsafe {
        assert_eq!(ph_servo_settings_default(s.as_mut_ptr()), PhStatus::Ok);
        s.assume_init()
    }
}

fn norm3(v: &[f64]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// Reproducer: components of 1e154 and more overflow the norm (inf) and the old cap 20/inf = 0
/// rendered no force with status ok. Now the force is 20 N (the moment 1 N·m) along the wanted
/// direction, as the same wrench scaled down to a moderate size gives.
#[test]
fn a_huge_wanted_wrench_is_capped_along_its_direction() {
    let st = default_settings();
    let servo = servo_with(&st);
    let pose = Pose::new(0.01, 0.0, 0.16, 0.0, 0.0, 0.0);
    let ik = Device::paper().ik(&pose).unwrap();
    let (q, t5) = (ik.q_a(), ik.theta5());
    let mut out = std::mem::MaybeUninit::<PhStepOutput>::uninit();
    for (huge, dir_f, dir_m) in [
        (1e154, [0.6, -0.8, 0.0], [0.0, 0.0, 1.0]),
        (1e200, [0.0, 0.0, -1.0], [0.6, 0.0, 0.8]),
        (f64::MAX, [0.6, 0.8, 0.0], [0.0, -1.0, 0.0]),
    ] {
        let wanted: [f64; 6] =
            std::array::from_fn(|k| huge * if k < 3 { dir_f[k] } else { dir_m[k - 3] });
        unsafe {
            assert_eq!(
                ph_servo_sense(servo, q.as_ptr(), t5.as_ptr(), out.as_mut_ptr()),
                PhStatus::Ok
            );
            assert_eq!(
                ph_servo_actuate(servo, wanted.as_ptr(), out.as_mut_ptr()),
                PhStatus::Ok
            );
            let o = out.assume_init();
            assert!(o.flags & PH_FLAG_WRENCH_LIMITED != 0);
            let (f, m) = (&o.wrench[..3], &o.wrench[3..]);
            // The torque limits may scale the whole wrench further (torque_scale).
            let s = o.torque_scale;
            assert!(s > 0.1, "{o:?}");
            assert!(
                (norm3(f) - st.max_force * s).abs() < 1e-9 * st.max_force,
                "{huge}: {f:?}"
            );
            assert!((norm3(m) - st.max_moment * s).abs() < 1e-9, "{huge}: {m:?}");
            for k in 0..3 {
                assert!((f[k] / norm3(f) - dir_f[k]).abs() < 1e-9, "{huge}: {f:?}");
                assert!((m[k] / norm3(m) - dir_m[k]).abs() < 1e-9, "{huge}: {m:?}");
            }
            // The same direction at a size whose norm does not overflow renders the same.
            let moderate: [f64; 6] = std::array::from_fn(|k| wanted[k] / huge * 1e3);
            assert_eq!(
                ph_servo_sense(servo, q.as_ptr(), t5.as_ptr(), out.as_mut_ptr()),
                PhStatus::Ok
            );
            ph_servo_actuate(servo, moderate.as_ptr(), out.as_mut_ptr());
            let o2 = out.assume_init();
            for k in 0..6 {
                assert!((o2.torques[k] - o.torques[k]).abs() < 1e-9, "{huge}");
            }
        }
    }
    unsafe { ph_servo_destroy(servo) };
}

/// Reproducers: z = 1e6 m was accepted (then the motor-only FK latched pose_lost); after
/// set_pose the old sense gave ok torques for the old pose; actuate before any sense said
/// MOTOR_FK_NOT_CONVERGED.
#[test]
fn set_pose_refuses_what_the_device_cannot_take_and_forgets_the_last_sense() {
    let dev = Device::paper();
    let st = PhServoSettings {
        use_theta5: 0,
        ..default_settings()
    };
    let servo = servo_with(&st);
    let w = [0.0, 0.0, 2.0, 0.0, 0.0, 0.0];
    let mut out = std::mem::MaybeUninit::<PhStepOutput>::uninit();
    let a = Pose::home();
    let b = Pose::new(0.02, 0.0, 0.15, 0.0, 0.0, 0.0);
    unsafe {
        // Before any sense.
        assert_eq!(
            ph_servo_actuate(servo, w.as_ptr(), out.as_mut_ptr()),
            PhStatus::NotSensed
        );
        assert_eq!(out.assume_init().torques, [0.0; 6]);
        let msg = std::ffi::CStr::from_ptr(ph_status_string(PhStatus::NotSensed as i32));
        assert!(msg.to_str().unwrap().contains("ph_servo_sense"));
        // Unreachable: refused, the servo unchanged (its trusted start is still home).
        let far = [0.0, 0.0, 1e6, 0.0, 0.0, 0.0];
        assert_eq!(
            ph_servo_set_pose(servo, far.as_ptr()),
            PhStatus::Unreachable
        );
        let qa = dev.ik(&a).unwrap().q_a();
        assert_eq!(
            ph_servo_sense(servo, qa.as_ptr(), null(), out.as_mut_ptr()),
            PhStatus::Ok
        );
        assert_eq!(
            ph_servo_actuate(servo, w.as_ptr(), out.as_mut_ptr()),
            PhStatus::Ok
        );
        // set_pose forgets the sense of the old pose.
        assert_eq!(
            ph_servo_set_pose(servo, b.to_array().as_ptr()),
            PhStatus::Ok
        );
        assert_eq!(
            ph_servo_actuate(servo, w.as_ptr(), out.as_mut_ptr()),
            PhStatus::NotSensed
        );
        let o = out.assume_init();
        assert_eq!((o.torques, o.wrench), ([0.0; 6], [0.0; 6]));
        let qb = dev.ik(&b).unwrap().q_a();
        assert_eq!(
            ph_servo_sense(servo, qb.as_ptr(), null(), out.as_mut_ptr()),
            PhStatus::Ok
        );
        assert!((Pose::from_array(&out.assume_init().pose).p - b.p).norm() < 1e-9);
        assert_eq!(
            ph_servo_actuate(servo, w.as_ptr(), out.as_mut_ptr()),
            PhStatus::Ok
        );
        // So does reset.
        assert_eq!(ph_servo_reset(servo), PhStatus::Ok);
        assert_eq!(
            ph_servo_actuate(servo, w.as_ptr(), out.as_mut_ptr()),
            PhStatus::NotSensed
        );
        ph_servo_destroy(servo);
    }
}

/// A non-finite pose keeps its own status.
#[test]
fn set_pose_refuses_a_non_finite_pose() {
    let servo = servo_with(&default_settings());
    let nan = [0.0, 0.0, f64::NAN, 0.0, 0.0, 0.0];
    unsafe {
        assert_eq!(
            ph_servo_set_pose(servo, nan.as_ptr()),
            PhStatus::NonFiniteInput
        );
        ph_servo_destroy(servo);
    }
}

#[test]
fn status_codes_follow_the_core_table() {
    for (k, s) in parahaptic_core::StepStatus::ALL.iter().enumerate() {
        assert_eq!(PhStatus::from(*s) as usize, k);
        let c = unsafe { std::ffi::CStr::from_ptr(ph_status_string(k as i32)) };
        assert_ne!(c.to_str().unwrap(), "unknown status", "{}", s.name());
    }
}
