//! Dexterous workspace of the paper's design at the default settings (model.md §7).
//! `cargo run --release -p parahaptic --example workspace_paper`
use parahaptic::{Criterion, Device, WorkspaceSettings};

fn main() -> Result<(), parahaptic::Error> {
    let dev = Device::paper();
    for criterion in [Criterion::Paper, Criterion::Strict] {
        let settings = WorkspaceSettings {
            criterion,
            ..Default::default()
        };
        let t = std::time::Instant::now();
        let ws = dev.dexterous_workspace(&settings)?;
        let dt = t.elapsed();
        if ws.points.is_empty() {
            println!(
                "{criterion:?}: no dexterous node ({:.3} s)",
                dt.as_secs_f64()
            );
            continue;
        }
        let (mut lo, mut hi) = ([f64::MAX; 3], [f64::MIN; 3]);
        for p in &ws.points {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        println!(
            "{criterion:?}: {} nodes, V = {:.3e} m^3, Σ_i = {:.4}, Σ_F = {:.4} m, x [{:.3}, {:.3}] y [{:.3}, {:.3}] z [{:.3}, {:.3}] m, touches box: {}, {:.3} s",
            ws.points.len(), ws.volume, ws.global.isotropy, ws.global.force_ratio,
            lo[0], hi[0], lo[1], hi[1], lo[2], hi[2], ws.touches_box, dt.as_secs_f64()
        );
    }
    Ok(())
}
