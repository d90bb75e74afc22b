//! Prints the PVHK descriptor of an unorganized partial view (PLY vertices or PCD points in the
//! sensor frame, +z forward) as JSON, with the diagnostics the CLI would report.
//! Run: `cargo run --release -p objloc-pvhk --example describe_cloud -- view.pcd [config.json]`.

use objloc_pvhk::cloud_io::{read_pcd_cloud, read_ply_cloud};
use objloc_pvhk::{PvhkConfig, describe};
use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let Some(path) = args.next().map(PathBuf::from) else {
        eprintln!("usage: describe_cloud VIEW.{{ply,pcd}} [PVHK_CONFIG.json]");
        std::process::exit(2);
    };
    let cfg: PvhkConfig = match args.next() {
        Some(c) => serde_json::from_str(&std::fs::read_to_string(c)?)?,
        None => PvhkConfig::default(),
    };
    let cloud = match path.extension().and_then(|e| e.to_str()) {
        Some("pcd") => read_pcd_cloud(&path)?,
        _ => read_ply_cloud(&path)?,
    };
    let view = describe(&cloud.to_organized(None)?, &cfg)?;
    let out = serde_json::json!({
        "descriptor": view.descriptor,
        "vertices": view.mesh.vertices.len(),
        "stride": view.mesh.stride,
        "reference_vertex": view.reference,
        "diffusion_time_m2": view.heat.t,
        "solves": view.heat.steps,
        "threshold_reached": view.heat.reached,
        "boundary_vertices": view.boundary.vertices.len(),
    });
    println!("{}", serde_json::to_string_pretty(&out)?);
    Ok(())
}
