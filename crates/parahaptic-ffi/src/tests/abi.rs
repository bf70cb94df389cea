//! The C ABI, called through its extern functions: null pointers, invalid designs, and proptest
//! fuzzing with NaN, huge and random inputs. Each call returns a status; no crash, no panic, and
//! the step never writes a non-finite or over-limit torque.

#![allow(clippy::needless_range_loop)] // index loops mirror the C arrays

use crate::*;
use parahaptic_core::{Device, Pose};
use proptest::prelude::*;
use std::ptr::{null, null_mut};

fn code(s: PhStatus) -> i32 {
    s as i32
}

fn paper_servo() -> *mut PhServo {
    let mut d = std::mem::MaybeUninit::<PhDesign>::uninit();
    let mut out = null_mut();
    unsafe {
        assert_eq!(ph_design_paper(d.as_mut_ptr()), PhStatus::Ok);
        assert_eq!(
            ph_servo_create(d.as_ptr(), null(), null(), &mut out),
            PhStatus::Ok
        );
    }
    assert!(!out.is_null());
    out
}

fn settings() -> PhServoSettings {
    let mut s = std::mem::MaybeUninit::<PhServoSettings>::uninit();
    unsafe {
        assert_eq!(ph_servo_settings_default(s.as_mut_ptr()), PhStatus::Ok);
        s.assume_init()
    }
}

#[test]
fn null_pointers_give_a_status() {
    let servo = paper_servo();
    let input = PhStepInput::default();
    let mut out = std::mem::MaybeUninit::<PhStepOutput>::uninit();
    let q = [0.0; 6];
    unsafe {
        assert_eq!(ph_design_paper(null_mut()), PhStatus::NullPointer);
        assert_eq!(ph_servo_settings_default(null_mut()), PhStatus::NullPointer);
        assert_eq!(
            ph_servo_create(null(), null(), null(), null_mut()),
            PhStatus::NullPointer
        );
        let mut h = 1usize as *mut PhServo;
        assert_eq!(
            ph_servo_create(null(), null(), null(), &mut h),
            PhStatus::NullPointer
        );
        assert!(h.is_null(), "*out is cleared on error");
        assert_eq!(
            ph_servo_step(null_mut(), &input, out.as_mut_ptr()),
            PhStatus::NullPointer
        );
        assert_eq!(
            ph_servo_step(servo, null(), out.as_mut_ptr()),
            PhStatus::NullPointer
        );
        assert_eq!(
            ph_servo_step(servo, &input, null_mut()),
            PhStatus::NullPointer
        );
        assert_eq!(
            ph_servo_sense(servo, null(), q.as_ptr(), out.as_mut_ptr()),
            PhStatus::NullPointer
        );
        assert_eq!(
            ph_servo_actuate(servo, null(), out.as_mut_ptr()),
            PhStatus::NullPointer
        );
        assert_eq!(ph_servo_reset(null_mut()), PhStatus::NullPointer);
        assert_eq!(
            ph_ik(servo, q.as_ptr(), null_mut(), null_mut()),
            PhStatus::NullPointer
        );
        assert_eq!(
            ph_fk_sensors(servo, q.as_ptr(), q.as_ptr(), null_mut(), null_mut()),
            PhStatus::NullPointer
        );
        assert_eq!(
            ph_fk_motors(null(), q.as_ptr(), null(), null_mut()),
            PhStatus::NullPointer
        );
        // Misaligned pointers are refused, not dereferenced.
        let bytes = [0u8; 64];
        let odd = bytes.as_ptr().add(1) as *const f64;
        assert_eq!(
            ph_servo_sense(servo, odd, odd, out.as_mut_ptr()),
            PhStatus::NullPointer
        );
        assert_eq!(ph_servo_destroy(null_mut()), PhStatus::Ok);
        assert_eq!(ph_servo_destroy(servo), PhStatus::Ok);
    }
}

#[test]
fn invalid_design_mass_or_settings_are_refused() {
    let mut d = std::mem::MaybeUninit::<PhDesign>::uninit();
    unsafe { ph_design_paper(d.as_mut_ptr()) };
    let good = unsafe { d.assume_init() };
    let mut out = null_mut();
    for bad in [
        PhDesign { l1: -0.1, ..good },
        PhDesign {
            l4: f64::NAN,
            ..good
        },
        PhDesign { l1: 0.3, ..good }, // l2 = l12 - l1 < 0
        PhDesign {
            lower_motor: 7,
            ..good
        },
    ] {
        assert_eq!(
            unsafe { ph_servo_create(&bad, null(), null(), &mut out) },
            PhStatus::InvalidArgument
        );
        assert!(out.is_null());
    }
    let mass = PhMassModel {
        l3: -1.0,
        ..Default::default()
    };
    assert_eq!(
        unsafe { ph_servo_create(&good, &mass, null(), &mut out) },
        PhStatus::InvalidArgument
    );
    let s = PhServoSettings {
        isotropy_full: f64::NAN,
        ..settings()
    };
    assert_eq!(
        unsafe { ph_servo_create(&good, null(), &s, &mut out) },
        PhStatus::InvalidArgument
    );
    // The horizontal variant is a valid design.
    let h = PhDesign {
        lower_motor: 1,
        ..good
    };
    assert_eq!(
        unsafe { ph_servo_create(&h, null(), null(), &mut out) },
        PhStatus::Ok
    );
    unsafe { ph_servo_destroy(out) };
}

#[test]
fn step_through_the_abi_matches_the_core() {
    let servo = paper_servo();
    let dev = Device::paper();
    let pose = Pose::new(0.02, -0.01, 0.16, 0.1, -0.05, 0.2);
    let mut q = [0.0; 6];
    let mut t5 = [0.0; 3];
    unsafe {
        assert_eq!(
            ph_ik(
                servo,
                pose.to_array().as_ptr(),
                q.as_mut_ptr(),
                t5.as_mut_ptr()
            ),
            PhStatus::Ok
        );
    }
    let ik = dev.ik(&pose).unwrap();
    assert_eq!(q, ik.q_a());
    let input = PhStepInput {
        q_a: q,
        theta5: t5,
        wrench: [0.0, 0.0, 5.0, 0.0, 0.0, 0.0],
    };
    let mut out = std::mem::MaybeUninit::<PhStepOutput>::uninit();
    let st = unsafe { ph_servo_step(servo, &input, out.as_mut_ptr()) };
    let out = unsafe { out.assume_init() };
    assert_eq!(st, PhStatus::Ok);
    assert_eq!(out.status, PhStatus::Ok);
    let g = dev.g_u_a(&pose, &ik).unwrap();
    let want = Device::torques(&g, &nalgebra::Vector6::new(0.0, 0.0, 5.0, 0.0, 0.0, 0.0)).unwrap();
    for k in 0..6 {
        assert!((out.torques[k] - want[k]).abs() < 1e-9);
        assert!((out.pose[k] - pose.to_array()[k]).abs() < 1e-9);
    }
    // FK through the ABI.
    let mut p = [0.0; 6];
    let mut res = f64::NAN;
    assert_eq!(
        unsafe { ph_fk_sensors(servo, q.as_ptr(), t5.as_ptr(), p.as_mut_ptr(), &mut res) },
        PhStatus::Ok
    );
    assert!(res < 1e-12 && (p[0] - 0.02).abs() < 1e-9);
    let mut m = std::mem::MaybeUninit::<PhMotorFk>::uninit();
    let guess = Pose::new(0.025, -0.012, 0.158, 0.11, -0.04, 0.19).to_array();
    assert_eq!(
        unsafe { ph_fk_motors(servo, q.as_ptr(), guess.as_ptr(), m.as_mut_ptr()) },
        PhStatus::Ok
    );
    let m = unsafe { m.assume_init() };
    assert!(m.converged == 1 && m.iterations > 0 && (m.pose[2] - 0.16).abs() < 1e-9);
    // A NaN encoder: a status and zero torque.
    let mut bad = input;
    bad.q_a[3] = f64::NAN;
    let mut out = std::mem::MaybeUninit::<PhStepOutput>::uninit();
    assert_eq!(
        unsafe { ph_servo_step(servo, &bad, out.as_mut_ptr()) },
        PhStatus::NonFiniteInput
    );
    assert_eq!(unsafe { out.assume_init() }.torques, [0.0; 6]);
    unsafe { ph_servo_destroy(servo) };
}

#[test]
fn status_strings_are_static_c_strings() {
    for c in [-1, 0, 1, 2, 3, 4, 10, 11, 12, 13, 99, i32::MIN] {
        let s = unsafe { std::ffi::CStr::from_ptr(ph_status_string(c)) };
        assert!(!s.to_bytes().is_empty());
    }
    let v = unsafe { std::ffi::CStr::from_ptr(ph_version()) };
    assert_eq!(v.to_str().unwrap(), env!("CARGO_PKG_VERSION"));
    assert_eq!(code(PhStatus::Panic), 13);
}

fn wild() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -3.5f64..3.5,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(-1e308),
        1 => Just(0.0),
        2 => any::<f64>(),
    ]
}

const VALID: [i32; 11] = [0, 1, 2, 3, 4, 5, 10, 11, 12, 13, 14];

/// Cases of the proptest fuzzers: `default`, or `FUZZ_CASES` (the `make fuzz` campaign).
fn fuzz_cases(default: u32) -> u32 {
    std::env::var("FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(fuzz_cases(1500)))]

    #[test]
    fn fuzz_step_sense_actuate(
        q in prop::array::uniform6(wild()),
        t5 in prop::array::uniform3(wild()),
        w in prop::array::uniform6(wild()),
        near in any::<bool>(),
        limits in prop::array::uniform6(0.0f64..20.0),
    ) {
        let mut d = std::mem::MaybeUninit::<PhDesign>::uninit();
        let mut servo = null_mut();
        let s = PhServoSettings { torque_limits: limits, ..settings() };
        let mass = PhMassModel { plate: 0.2, l1: 0.05, l2: 0.08, l3: 0.06, l4: 0.03, l5: 0.04 };
        unsafe {
            ph_design_paper(d.as_mut_ptr());
            prop_assert_eq!(ph_servo_create(d.as_ptr(), &mass, &s, &mut servo), PhStatus::Ok);
        }
        let mut input = PhStepInput { q_a: q, theta5: t5, wrench: w };
        if near {
            let ik = Device::paper().ik(&Pose::home()).unwrap();
            for k in 0..6 { input.q_a[k] = ik.q_a()[k] + 0.02 * q[k].clamp(-1.0, 1.0); }
            for k in 0..3 { input.theta5[k] = ik.theta5()[k] + 0.02 * t5[k].clamp(-1.0, 1.0); }
        }
        for _ in 0..2 {
            let mut out = std::mem::MaybeUninit::<PhStepOutput>::uninit();
            let st = unsafe { ph_servo_step(servo, &input, out.as_mut_ptr()) };
            prop_assert!(VALID.contains(&(st as i32)));
            let out = unsafe { out.assume_init() };
            prop_assert_eq!(out.status, st);
            for k in 0..6 {
                prop_assert!(out.torques[k].is_finite() && out.torques[k].abs() <= limits[k]);
            }
            if st != PhStatus::Ok {
                prop_assert_eq!(out.torques, [0.0; 6]);
            }
            let mut o2 = std::mem::MaybeUninit::<PhStepOutput>::uninit();
            let s1 = unsafe { ph_servo_sense(servo, input.q_a.as_ptr(), input.theta5.as_ptr(), o2.as_mut_ptr()) };
            let s2 = unsafe { ph_servo_actuate(servo, input.wrench.as_ptr(), o2.as_mut_ptr()) };
            prop_assert!(VALID.contains(&(s1 as i32)) && VALID.contains(&(s2 as i32)));
            let o2 = unsafe { o2.assume_init() };
            prop_assert!(o2.torques.iter().zip(limits).all(|(t, l)| t.is_finite() && t.abs() <= l));
        }
        // Kinematics entry points with the same wild data.
        let mut p = [0.0; 6];
        let mut t = [0.0; 3];
        let mut qa = [0.0; 6];
        let mut m = std::mem::MaybeUninit::<PhMotorFk>::uninit();
        unsafe {
            prop_assert!(VALID.contains(&(ph_ik(servo, w.as_ptr(), qa.as_mut_ptr(), t.as_mut_ptr()) as i32)));
            prop_assert!(VALID.contains(&(ph_fk_sensors(servo, q.as_ptr(), t5.as_ptr(), p.as_mut_ptr(), null_mut()) as i32)));
            prop_assert!(VALID.contains(&(ph_fk_motors(servo, q.as_ptr(), w.as_ptr(), m.as_mut_ptr()) as i32)));
            prop_assert_eq!(ph_servo_destroy(servo), PhStatus::Ok);
        }
    }

    #[test]
    fn fuzz_create_with_random_designs_and_settings(
        len in prop::array::uniform9(wild()),
        lower in any::<u32>(),
        m in prop::array::uniform6(wild()),
        knobs in prop::array::uniform6(wild()),
        iters in any::<u32>(),
    ) {
        let d = PhDesign { l1: len[0], l3: len[1], l4: len[2], l5: len[3], r_t: len[4], r_b2: len[5],
            h_b: len[6], r_b1: len[7], l12: len[8], lower_motor: lower % 3 };
        let mass = PhMassModel { plate: m[0], l1: m[1], l2: m[2], l3: m[3], l4: m[4], l5: m[5] };
        let s = PhServoSettings {
            fk_max_iterations: iters, fk_max_backtracks: iters, fk_tolerance: knobs[0],
            max_force: knobs[1], isotropy_stop: knobs[2], isotropy_full: knobs[3],
            max_fit_residual: knobs[4], nominal_length: knobs[5], ..settings()
        };
        let mut servo = null_mut();
        let st = unsafe { ph_servo_create(&d, &mass, &s, &mut servo) };
        prop_assert!(st == PhStatus::Ok || st == PhStatus::InvalidArgument);
        prop_assert_eq!(st == PhStatus::Ok, !servo.is_null());
        if st == PhStatus::Ok {
            let input = PhStepInput { q_a: [0.3, 0.0, 0.3, 0.0, 0.3, 0.0], theta5: [-0.4; 3], wrench: [0.0, 0.0, 1.0, 0.0, 0.0, 0.0] };
            let mut out = std::mem::MaybeUninit::<PhStepOutput>::uninit();
            let st = unsafe { ph_servo_step(servo, &input, out.as_mut_ptr()) };
            prop_assert!(VALID.contains(&(st as i32)));
            let out = unsafe { out.assume_init() };
            prop_assert!(out.torques.iter().all(|t| t.is_finite()));
            unsafe { ph_servo_destroy(servo) };
        }
    }
}

/// Issue 11: an error leaves every output untouched (each pointer checked before the first
/// write), and a misaligned optional output is an error, not silently skipped.
#[test]
fn outputs_are_checked_before_any_write() {
    let servo = paper_servo();
    let dev = Device::paper();
    let pose = Pose::new(0.01, 0.0, 0.15, 0.02, 0.0, 0.0);
    let ik = dev.ik(&pose).unwrap();
    let (u, q, t5) = (pose.to_array(), ik.q_a(), ik.theta5());
    let mut bytes = [0u64; 16];
    let odd = unsafe { (bytes.as_mut_ptr() as *mut u8).add(1) as *mut f64 };
    unsafe {
        // ph_fk_sensors: a misaligned residual was skipped with status 0.
        let mut p = [7.0; 6];
        assert_eq!(
            ph_fk_sensors(servo, q.as_ptr(), t5.as_ptr(), p.as_mut_ptr(), odd),
            PhStatus::NullPointer
        );
        assert_eq!(p, [7.0; 6], "pose written although the call failed");
        let mut r = 0.0;
        assert_eq!(
            ph_fk_sensors(servo, q.as_ptr(), t5.as_ptr(), p.as_mut_ptr(), &mut r),
            PhStatus::Ok
        );
        assert!((p[0] - u[0]).abs() < 1e-9 && r < 1e-9);
        // ph_ik: a misaligned theta5 was refused after q_a was written.
        let mut qa = [7.0; 6];
        assert_eq!(
            ph_ik(servo, u.as_ptr(), qa.as_mut_ptr(), odd),
            PhStatus::NullPointer
        );
        assert_eq!(qa, [7.0; 6], "q_a written although the call failed");
    }
    assert!(bytes.iter().all(|b| *b == 0));
    unsafe { ph_servo_destroy(servo) };
}

/// Without θ5 sensors `theta5` may be NULL in ph_servo_sense (the header says it is ignored).
#[test]
fn sense_without_theta5_sensors_accepts_a_null_theta5() {
    let mut d = std::mem::MaybeUninit::<PhDesign>::uninit();
    let s = PhServoSettings {
        use_theta5: 0,
        ..settings()
    };
    let mut servo = null_mut();
    let q = Device::paper().ik(&Pose::home()).unwrap().q_a();
    let mut out = std::mem::MaybeUninit::<PhStepOutput>::uninit();
    unsafe {
        ph_design_paper(d.as_mut_ptr());
        assert_eq!(
            ph_servo_create(d.as_ptr(), null(), &s, &mut servo),
            PhStatus::Ok
        );
        assert_eq!(
            ph_servo_sense(servo, q.as_ptr(), null(), out.as_mut_ptr()),
            PhStatus::Ok
        );
        ph_servo_destroy(servo);
        // With θ5 sensors NULL stays an error, and *out says so (zero torques).
        let servo = paper_servo();
        let mut o = std::mem::MaybeUninit::<PhStepOutput>::uninit();
        assert_eq!(
            ph_servo_sense(servo, q.as_ptr(), null(), o.as_mut_ptr()),
            PhStatus::NullPointer
        );
        let o = o.assume_init();
        assert_eq!(o.status, PhStatus::NullPointer);
        assert_eq!(o.torques, [0.0; 6]);
        ph_servo_destroy(servo);
    }
}

/// A caught panic still writes `*out`: a fault with zero torques.
#[test]
fn a_caught_panic_writes_a_zero_torque_fault() {
    let mut o = PhStepOutput {
        torques: [9.0; 6],
        ..fault_output(PhStatus::Ok)
    };
    let status = unsafe { guard_step(&mut o, |_| panic!("a bug in the step")) };
    assert_eq!(status, PhStatus::Panic);
    assert_eq!(o.status, PhStatus::Panic);
    assert_eq!(o.torques, [0.0; 6]);
}

/// ABI version and the settings struct's size field.
#[test]
fn abi_version_and_settings_size_are_checked() {
    assert_eq!(ph_abi_version(), PH_ABI_VERSION);
    let s = settings();
    assert_eq!(s.size as usize, std::mem::size_of::<PhServoSettings>());
    let mut d = std::mem::MaybeUninit::<PhDesign>::uninit();
    let mut servo = null_mut();
    for size in [0, s.size - 8, s.size + 8] {
        let bad = PhServoSettings { size, ..s };
        unsafe {
            ph_design_paper(d.as_mut_ptr());
            assert_eq!(
                ph_servo_create(d.as_ptr(), null(), &bad, &mut servo),
                PhStatus::AbiMismatch
            );
        }
        assert!(servo.is_null());
    }
}

/// The assembly-mode guarantee through the C ABI: a 60 mm jump in one step without θ5 sensors
/// is PH_STATUS_POSE_LOST with zero torque, latched until ph_servo_set_pose or ph_servo_reset.
#[test]
fn pose_lost_is_latched_until_reseeded() {
    let dev = Device::paper();
    let s = PhServoSettings {
        use_theta5: 0,
        ..settings()
    };
    let mut d = std::mem::MaybeUninit::<PhDesign>::uninit();
    let mut servo = null_mut();
    let a = Pose::new(0.0, 0.0, 0.15, 0.0, 0.0, 0.0);
    let b = Pose::new(0.06, 0.0, 0.15, 0.0, 0.0, 0.0);
    let input = |p: &Pose| PhStepInput {
        q_a: dev.ik(p).unwrap().q_a(),
        theta5: [f64::NAN; 3],
        wrench: [0.0, 0.0, 2.0, 0.0, 0.0, 0.0],
    };
    let mut out = std::mem::MaybeUninit::<PhStepOutput>::uninit();
    unsafe {
        ph_design_paper(d.as_mut_ptr());
        assert_eq!(
            ph_servo_create(d.as_ptr(), null(), &s, &mut servo),
            PhStatus::Ok
        );
        assert_eq!(
            ph_servo_step(servo, &input(&a), out.as_mut_ptr()),
            PhStatus::Ok
        );
        assert_eq!(
            ph_servo_step(servo, &input(&b), out.as_mut_ptr()),
            PhStatus::PoseLost
        );
        assert_eq!(out.assume_init().torques, [0.0; 6]);
        assert_eq!(
            ph_servo_step(servo, &input(&a), out.as_mut_ptr()),
            PhStatus::PoseLost
        );
        let nan = [f64::NAN; 6];
        assert_eq!(
            ph_servo_set_pose(servo, nan.as_ptr()),
            PhStatus::NonFiniteInput
        );
        assert_eq!(
            ph_servo_set_pose(servo, b.to_array().as_ptr()),
            PhStatus::Ok
        );
        assert_eq!(
            ph_servo_step(servo, &input(&b), out.as_mut_ptr()),
            PhStatus::Ok
        );
        let c = std::ffi::CStr::from_ptr(ph_status_string(PhStatus::PoseLost as i32));
        assert!(c.to_str().unwrap().contains("ph_servo_reset"));
        ph_servo_destroy(servo);
    }
}
