//! Table 2 at the default box: full grid vs adaptive refinement (time, nodes, V), one run each.
//! `cargo run --release -p parahaptic --example adaptive_timing`
use parahaptic::{Device, WorkspaceMethod, WorkspaceSettings};
use std::time::Instant;

fn main() {
    let dev = Device::paper();
    let rows = [
        (WorkspaceMethod::Grid, 0.010),
        (WorkspaceMethod::Grid, 0.005),
        (WorkspaceMethod::Grid, 0.0025),
        (WorkspaceMethod::Adaptive, 0.010),
        (WorkspaceMethod::Adaptive, 0.005),
        (WorkspaceMethod::Adaptive, 0.0025),
        (WorkspaceMethod::Adaptive, 0.001),
    ];
    println!(
        "| method | step (mm) | time (ms) | nodes evaluated | dexterous nodes | V (cm³) | Σ_i |"
    );
    println!("|---|---|---|---|---|---|---|");
    for (method, step) in rows {
        let s = WorkspaceSettings {
            step,
            method,
            ..WorkspaceSettings::default()
        };
        let t = Instant::now();
        let ws = dev.dexterous_workspace(&s).unwrap();
        let ms = t.elapsed().as_secs_f64() * 1e3;
        println!(
            "| {} | {} | {ms:.0} | {} | {} | {:.1} | {:.5} |",
            method.name(),
            step * 1e3,
            ws.evaluated_nodes,
            ws.points.len(),
            ws.volume * 1e6,
            ws.global.isotropy
        );
    }
}
