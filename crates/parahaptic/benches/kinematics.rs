//! Criterion benches of the kinematics core: single-pose IK, FK with the θ5 sensors,
//! G_u^A + local indices, and a parallel batch.
use criterion::{black_box, criterion_group, criterion_main, Criterion, Throughput};
use parahaptic::{batch, Device, Pose};

fn general_pose() -> Pose {
    Pose::new(
        0.020,
        -0.010,
        0.160,
        10f64.to_radians(),
        (-5f64).to_radians(),
        20f64.to_radians(),
    )
}

fn kinematics(c: &mut Criterion) {
    let dev = Device::paper();
    let pose = general_pose();
    let ik = dev.ik(&pose).unwrap();
    let (q, t5) = (ik.q_a(), ik.theta5());
    c.bench_function("ik_single_pose", |b| b.iter(|| dev.ik(black_box(&pose))));
    c.bench_function("fk_with_sensors", |b| {
        b.iter(|| dev.fk(black_box(&q), black_box(&t5)))
    });
    c.bench_function("g_u_a_paper_route", |b| {
        b.iter(|| dev.g_u_a(black_box(&pose), black_box(&ik)))
    });
    let g = dev.g_u_a(&pose, &ik).unwrap();
    c.bench_function("local_indices", |b| {
        b.iter(|| parahaptic::local_indices(black_box(&g), 0.15))
    });
    c.bench_function("ik_jacobian_indices", |b| {
        b.iter(|| dev.evaluate(black_box(&pose), 0.15))
    });
    let poses: Vec<Pose> = (0..200_000)
        .map(|k| {
            let s = (k as f64 * 0.618_033_988_7).fract() - 0.5;
            let r = (k as f64 * 0.414_213_562_4).fract() - 0.5;
            Pose::new(0.1 * s, 0.1 * r, 0.15 + 0.05 * s * r, 0.5 * r, 0.5 * s, s)
        })
        .collect();
    // One thread, the same 1024 poses: the one-pose reference against the SIMD lanes.
    let mut one = c.benchmark_group("one_thread_1024_poses");
    one.throughput(Throughput::Elements(1024));
    one.bench_function("reference_evaluate", |b| {
        b.iter(|| {
            black_box(&poses[..1024])
                .iter()
                .map(|p| dev.evaluate(p, 0.15).map(|e| e.det).unwrap_or(0.0))
                .sum::<f64>()
        })
    });
    one.bench_function("lanes_evaluate", |b| {
        b.iter(|| {
            let mut sum = 0.0;
            parahaptic::lanes::evaluate_each(&dev, black_box(&poses[..1024]), 0.15, |_, r| {
                sum += r.map(|e| e.det).unwrap_or(0.0)
            });
            sum
        })
    });
    one.bench_function("lanes_summarize", |b| {
        b.iter(|| {
            let mut sum = 0.0;
            parahaptic::lanes::summarize_each(&dev, black_box(&poses[..1024]), 0.15, |_, r| {
                sum += r.map(|e| e.det).unwrap_or(0.0)
            });
            sum
        })
    });
    one.finish();
    let mut g = c.benchmark_group("batch");
    g.throughput(Throughput::Elements(poses.len() as u64));
    g.sample_size(10);
    g.bench_function("evaluate_200k_poses", |b| {
        b.iter(|| batch::evaluate(&dev, black_box(&poses), 0.15))
    });
    // The Python table's work without its fresh pages: rows into a reused buffer.
    let mut rows = vec![0.0f64; 49 * poses.len()];
    g.bench_function("summarize_200k_rows", |b| {
        b.iter(|| {
            batch::summarize_into(&dev, black_box(&poses), 0.15, &mut rows, 49, |r, row| {
                if let Ok(s) = r {
                    row[..6].copy_from_slice(&s.q_a);
                    row[6..42].copy_from_slice(s.g_u_a.as_slice());
                    row[42] = s.det;
                    row[43..].copy_from_slice(&s.indices.to_array());
                } else {
                    row.fill(f64::NAN);
                }
            })
        })
    });
    g.finish();
}

criterion_group!(benches, kinematics);
criterion_main!(benches);
