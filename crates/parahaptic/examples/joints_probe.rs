use parahaptic::{Device, OrientationBox, Pose, WorkspaceSettings};
use std::time::Instant;
fn main() {
    let dev = Device::paper();
    let ws = dev
        .dexterous_workspace(&WorkspaceSettings::default())
        .unwrap();
    for samples in [
        vec![nalgebra::Vector3::zeros()],
        OrientationBox::default().samples(),
    ] {
        let poses: Vec<Pose> = ws
            .points
            .iter()
            .flat_map(|p| {
                samples
                    .iter()
                    .map(move |a| Pose::new(p[0], p[1], p[2], a.x, a.y, a.z))
            })
            .collect();
        let t = Instant::now();
        let r = dev.joint_requirements(&poses).unwrap();
        eprintln!(
            "{} poses: {:?}; cone C {:.2} deg {:?}",
            poses.len(),
            t.elapsed(),
            r.legs[0].cones[0].half_angle.to_degrees(),
            r.legs[0].cones[0].method
        );
    }
}
