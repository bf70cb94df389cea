//! Criterion benches of the runtime (issue targets: FK with sensors ≤ 0.5 µs, motor-only FK
//! ≤ 5 µs warm-started, full servo step ≤ 2 µs at p99), plus a per-step latency distribution of
//! the servo step over a scripted trajectory (printed p50 / p99 / max, equal step counts per rate).

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use parahaptic::{Device, MassModel, MotorFkSettings, Pose, Servo, ServoSettings, StepInput};
use std::time::Instant;

/// A smooth scripted trajectory sampled at `rate` Hz.
fn trajectory(t: f64) -> Pose {
    use std::f64::consts::TAU;
    Pose::new(
        0.02 * (TAU * 0.5 * t).sin(),
        0.015 * (TAU * 0.3 * t + 0.4).sin(),
        0.15 + 0.01 * (TAU * 0.7 * t).sin(),
        0.1 * (TAU * 0.4 * t).sin(),
        -0.08 * (TAU * 0.25 * t).sin(),
        0.15 * (TAU * 0.2 * t).sin(),
    )
}

fn inputs(dev: &Device, rate: f64, n: usize) -> Vec<StepInput> {
    (0..n)
        .map(|k| {
            let ik = dev.ik(&trajectory(k as f64 / rate)).unwrap();
            StepInput {
                q_a: ik.q_a(),
                theta5: ik.theta5(),
                wrench: [1.0, -0.5, 5.0, 0.02, 0.0, -0.03],
            }
        })
        .collect()
}

fn mass() -> MassModel {
    MassModel::new(0.2, 0.05, 0.08, 0.06, 0.03, 0.04).unwrap()
}

fn bench(c: &mut Criterion) {
    let dev = Device::paper();
    let pose = trajectory(0.3);
    let ik = dev.ik(&pose).unwrap();
    let (q, t5) = (ik.q_a(), ik.theta5());
    c.bench_function("ik", |b| b.iter(|| dev.ik(black_box(&pose))));
    c.bench_function("g_u_a", |b| {
        b.iter(|| dev.g_u_a(black_box(&pose), black_box(&ik)))
    });
    c.bench_function("fk_sensors", |b| {
        b.iter(|| dev.fk(black_box(&q), black_box(&t5)))
    });
    let st = MotorFkSettings::default();
    for (name, dt) in [
        ("fk_motors_warm_1khz", 1e-3),
        ("fk_motors_warm_10khz", 1e-4),
    ] {
        let previous = trajectory(0.3 - dt);
        c.bench_function(name, |b| {
            b.iter(|| dev.fk_motors(black_box(&q), black_box(&previous), &st))
        });
    }
    c.bench_function("gravity_torques", |b| {
        b.iter(|| dev.gravity_torques(black_box(&pose), black_box(&ik), &mass()))
    });
    for (name, rate) in [("servo_step_1khz", 1e3), ("servo_step_10khz", 1e4)] {
        let ins = inputs(&dev, rate, 2000);
        let mut servo = Servo::new(dev, mass(), ServoSettings::default()).unwrap();
        let mut k = 0;
        c.bench_function(name, |b| {
            b.iter(|| {
                let out = servo.step(black_box(&ins[k]));
                k = (k + 1) % ins.len();
                if k == 0 {
                    servo.reset();
                }
                out
            })
        });
    }
}

/// Steps per pass at every rate: the trajectory has a 10 s period, so this is 100 s at 1 kHz
/// and 10 s at 10 kHz. Equal counts give both tails the same exposure to scheduler and host
/// interference (a 10 000-step pass lasts ~18 ms and often falls between interruptions; a
/// 100 000-step pass almost never does).
const LATENCY_STEPS: usize = 100_000;
/// Passes per rate, interleaved between the rates so an episode of interference does not land on
/// one rate only. Every step of every pass is kept.
const LATENCY_PASSES: usize = 5;

fn percentile(sorted: &[f64], q: f64) -> f64 {
    sorted[((sorted.len() - 1) as f64 * q) as usize]
}

/// Per-step latency of the full servo step over a scripted trajectory, printed as p50/p99/max
/// of all passes pooled, with the spread of the per-pass p99. Each pass starts from a reset servo
/// (its first step is a cold start, counted). The timed region includes one `Instant` pair,
/// whose own cost is printed first.
fn latency_distribution(_: &mut Criterion) {
    let mut timer: Vec<f64> = Vec::with_capacity(LATENCY_STEPS);
    for _ in 0..LATENCY_STEPS {
        let t0 = Instant::now();
        timer.push(black_box(t0.elapsed()).as_nanos() as f64);
    }
    timer.sort_by(|a, b| a.total_cmp(b));
    println!(
        "timer latency (empty timed region, included below): p50 {:.0} ns, p99 {:.0} ns",
        percentile(&timer, 0.5),
        percentile(&timer, 0.99)
    );
    let dev = Device::paper();
    let rates = [1e3, 1e4];
    let ins: Vec<Vec<StepInput>> = rates
        .iter()
        .map(|&rate| inputs(&dev, rate, LATENCY_STEPS))
        .collect();
    let mut servos: Vec<Servo> = ins
        .iter()
        .zip(rates)
        .map(|(ins, rate)| {
            let mut servo = Servo::new(dev, mass(), ServoSettings::default()).unwrap();
            // Warm up caches and the branch predictor on the first second.
            for i in ins.iter().take(rate as usize) {
                black_box(servo.step(i));
            }
            servo
        })
        .collect();
    let mut all: Vec<Vec<f64>> = rates
        .iter()
        .map(|_| Vec::with_capacity(LATENCY_PASSES * LATENCY_STEPS))
        .collect();
    let mut pass_p99: Vec<Vec<f64>> = rates
        .iter()
        .map(|_| Vec::with_capacity(LATENCY_PASSES))
        .collect();
    let mut ns: Vec<f64> = Vec::with_capacity(LATENCY_STEPS);
    for _ in 0..LATENCY_PASSES {
        for (r, servo) in servos.iter_mut().enumerate() {
            servo.reset();
            ns.clear();
            for i in &ins[r] {
                let t0 = Instant::now();
                black_box(servo.step(black_box(i)));
                ns.push(t0.elapsed().as_nanos() as f64);
            }
            all[r].extend_from_slice(&ns);
            ns.sort_by(|a, b| a.total_cmp(b));
            pass_p99[r].push(percentile(&ns, 0.99));
        }
    }
    for (r, rate) in rates.iter().enumerate() {
        let ns = &mut all[r];
        ns.sort_by(|a, b| a.total_cmp(b));
        let p99s = &mut pass_p99[r];
        p99s.sort_by(|a, b| a.total_cmp(b));
        let p = |q: f64| percentile(ns, q) / 1e3;
        println!(
            "servo_step latency at {} Hz trajectory: p50 {:.3} us, p99 {:.3} us, max {:.3} us ({} steps = {} passes of {}; per-pass p99 {:.3} / {:.3} / {:.3} us min / median / max)",
            rate,
            p(0.5),
            p(0.99),
            p(1.0),
            ns.len(),
            LATENCY_PASSES,
            LATENCY_STEPS,
            p99s[0] / 1e3,
            percentile(p99s, 0.5) / 1e3,
            p99s[p99s.len() - 1] / 1e3,
        );
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().warm_up_time(std::time::Duration::from_millis(500)).measurement_time(std::time::Duration::from_secs(2));
    targets = bench, latency_distribution
}
criterion_main!(benches);
