//! Issue 23 item 2 through the C ABI: `ph_servo_create_for_physical` gives the core's
//! `Servo::for_device` (limits from the motors, gravity from the masses); bad physical data and
//! a `PhPhysical` of another size are refused with a status and no handle.

use crate::*;
use parahaptic_core::{Design, Device, LowerMotor, Physical};
use std::ptr::null;

fn example() -> PhPhysical {
    let mut p = std::mem::MaybeUninit::<PhPhysical>::uninit();
    unsafe {
        assert_eq!(ph_physical_example(p.as_mut_ptr()), PhStatus::Ok);
        p.assume_init()
    }
}

fn paper_design() -> PhDesign {
    let mut d = std::mem::MaybeUninit::<PhDesign>::uninit();
    unsafe {
        assert_eq!(ph_design_paper(d.as_mut_ptr()), PhStatus::Ok);
        d.assume_init()
    }
}

#[test]
fn servo_for_physical_matches_the_core_for_device() {
    let (design, physical) = (paper_design(), example());
    // Settings: the example's continuous / peak ratings at the joint, by hand.
    let mut st = std::mem::MaybeUninit::<PhServoSettings>::uninit();
    assert_eq!(
        unsafe { ph_servo_settings_for_physical(&physical, st.as_mut_ptr()) },
        PhStatus::Ok
    );
    let st = unsafe { st.assume_init() };
    assert!(
        (st.torque_limits[0] - 0.71).abs() < 1e-12 && (st.torque_limits[1] - 3.0).abs() < 1e-12
    );
    assert!((st.peak_torque_limits[0] - 4.4).abs() < 1e-12);
    assert!((st.peak_torque_limits[1] - 22.0).abs() < 1e-12);
    // A step at home: the same gravity torques and torques as the core's Servo::for_device.
    let mut servo = std::ptr::null_mut();
    assert_eq!(
        unsafe { ph_servo_create_for_physical(&design, &physical, null(), &mut servo) },
        PhStatus::Ok
    );
    let dev =
        Device::with_physical(Design::paper(), LowerMotor::Vertical, Physical::example()).unwrap();
    let mut core = parahaptic_core::Servo::for_device(dev).unwrap();
    let ik = dev.ik(&Pose::home()).unwrap();
    let input = PhStepInput {
        q_a: ik.q_a(),
        theta5: ik.theta5(),
        wrench: [0.0, 0.0, 1.0, 0.0, 0.0, 0.0],
    };
    let mut out = std::mem::MaybeUninit::<PhStepOutput>::uninit();
    assert_eq!(
        unsafe { ph_servo_step(servo, &input, out.as_mut_ptr()) },
        PhStatus::Ok
    );
    let out = unsafe { out.assume_init() };
    let want = core.step(&parahaptic_core::StepInput {
        q_a: input.q_a,
        theta5: input.theta5,
        wrench: input.wrench,
    });
    assert_eq!(out.gravity_torques, want.gravity_torques);
    assert_eq!(out.torques, want.torques);
    assert!(out.gravity_torques.iter().any(|t| t.abs() > 1e-3));
    unsafe { ph_servo_destroy(servo) };
}

#[test]
fn bad_physical_data_is_refused_with_a_status() {
    let design = paper_design();
    let mut servo = 1usize as *mut PhServo; // overwritten with NULL on error
    let bad_size = PhPhysical {
        size: 8,
        ..example()
    };
    assert_eq!(
        unsafe { ph_servo_create_for_physical(&design, &bad_size, null(), &mut servo) },
        PhStatus::AbiMismatch
    );
    assert!(servo.is_null());
    for bad in [
        PhPhysical {
            plate: -1.0,
            ..example()
        },
        PhPhysical {
            continuous_torque: [0.0, 3.0],
            ..example()
        },
        PhPhysical {
            peak_torque: [0.1, 22.0], // below the continuous rating
            ..example()
        },
        PhPhysical {
            l3: f64::NAN,
            ..example()
        },
    ] {
        assert_eq!(
            unsafe { ph_servo_create_for_physical(&design, &bad, null(), &mut servo) },
            PhStatus::InvalidArgument
        );
        assert!(servo.is_null());
        let mut st = std::mem::MaybeUninit::<PhServoSettings>::uninit();
        assert_eq!(
            unsafe { ph_servo_settings_for_physical(&bad, st.as_mut_ptr()) },
            PhStatus::InvalidArgument
        );
    }
    assert_eq!(
        unsafe { ph_servo_create_for_physical(&design, null(), null(), &mut servo) },
        PhStatus::NullPointer
    );
}
