//! Times each PVHK stage on one synthetic chair view (release build):
//! `cargo run --release -p objloc-pvhk --example stage_timing -- [width height]`.

use objloc_pvhk::boundary::{anchor_below, outer_boundary, sample_along};
use objloc_pvhk::heat::{HeatOperator, diffuse};
use objloc_pvhk::synthetic::{SyntheticCamera, SyntheticObject};
use objloc_pvhk::{
    LaplaceBeltrami, PartialViewMesh, PvhkConfig, compute_descriptor, descriptor::reference_vertex,
};
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<usize> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let (w, h, max_v) = (
        args.first().copied().unwrap_or(640),
        args.get(1).copied().unwrap_or(480),
        args.get(2).copied(),
    );
    let cam = SyntheticCamera {
        width: w,
        height: h,
        focal: 525.0 * w as f64 / 640.0,
        ..Default::default()
    };
    let cloud = cam.render(&SyntheticObject::chair(), 0.6);
    let mut cfg = PvhkConfig::default();
    cfg.mesh.max_vertices = max_v;
    let reps = 20;
    let time = |label: &str, f: &mut dyn FnMut()| {
        let t0 = Instant::now();
        for _ in 0..reps {
            f();
        }
        println!(
            "{label:>12}: {:8.3} ms",
            t0.elapsed().as_secs_f64() * 1e3 / reps as f64
        );
    };
    let mesh = PartialViewMesh::from_cloud(&cloud, &cfg.mesh)?;
    println!(
        "{} vertices, {} triangles, stride {}",
        mesh.vertices.len(),
        mesh.triangles.len(),
        mesh.stride
    );
    time("mesh", &mut || {
        drop(PartialViewMesh::from_cloud(&cloud, &cfg.mesh))
    });
    time("boundary", &mut || drop(outer_boundary(&mesh)));
    time("laplacian", &mut || {
        drop(LaplaceBeltrami::assemble(&mesh, cfg.heat.mass))
    });
    let ops = LaplaceBeltrami::assemble(&mesh, cfg.heat.mass)?;
    time("factorize", &mut || drop(HeatOperator::new(&ops, 1e-3)));
    let mut op = HeatOperator::new(&ops, 1e-3)?;
    let mut u = vec![1.0; mesh.vertices.len()];
    time("one solve", &mut || op.step(&mut u).expect("solve"));
    let r = reference_vertex(&mesh);
    let heat = diffuse(&ops, mesh.area(), r, &cfg.heat)?;
    println!("{} solves to reach θ", heat.steps);
    time("diffuse", &mut || {
        drop(diffuse(&ops, mesh.area(), r, &cfg.heat))
    });
    let b = outer_boundary(&mesh)?;
    time("sample", &mut || {
        drop(sample_along(
            &mesh,
            &b,
            &heat.u,
            anchor_below(&mesh, &b, mesh.pixels[r]),
            80,
        ))
    });
    time("descriptor", &mut || drop(compute_descriptor(&cloud, &cfg)));
    Ok(())
}
