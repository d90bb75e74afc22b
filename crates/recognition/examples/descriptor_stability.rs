//! How stable PVHK is on rendered views of each object: the median ρ between two renderings of
//! the same pose with different noise seeds (noise alone), between poses 2.5° apart without
//! noise (angle alone), between ranges 2 m and 3 m (range alone), against the median ρ from
//! the view to the nearest view of any other object (the margin recognition needs).
//! Run: `cargo run --release -p objloc-recognition --example descriptor_stability -- [scale] [meshes]`

use objloc_pvhk::{DistanceConfig, PvhkConfig, rho};
use objloc_recognition::described_views::{ViewRequest, describe_views};
use objloc_recognition::{ObjectSource, PROTOTYPE_MESHES, SensorConfig, ViewPose};
use objloc_render::NoiseModel;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let scale: f64 = args.get(1).map_or(0.5, |s| s.parse().expect("scale"));
    let sources = if args.get(2).is_some_and(|s| s == "meshes") {
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data/meshes");
        ObjectSource::from_mesh_dir(std::path::Path::new(dir), PROTOTYPE_MESHES).expect("meshes")
    } else {
        ObjectSource::all_builtins().expect("built-ins")
    };
    let pvhk = PvhkConfig::default();
    let dist = DistanceConfig::default();
    let noisy = SensorConfig {
        resolution_scale: scale,
        ..SensorConfig::default()
    };
    let clean = SensorConfig {
        noise: NoiseModel::noiseless(),
        ..noisy
    };
    let n = 36;
    let pose = |i: usize, da: f64, r: f64| ViewPose {
        view_angle: (i as f64 * 10.0 + da).to_radians(),
        range_m: r,
        height_m: 0.8,
    };
    let req = |i, da, r, seed| ViewRequest {
        pose: pose(i, da, r),
        seed,
    };
    let mut rings = Vec::new();
    for s in &sources {
        let get = |reqs: Vec<ViewRequest>, sensor: &SensorConfig| {
            describe_views(s, &reqs, sensor, &pvhk)
                .expect("views")
                .into_iter()
                .map(|r| r.ok().map(|v| v.descriptor))
                .collect::<Vec<_>>()
        };
        let a = get((0..n).map(|i| req(i, 0.0, 2.0, 1)).collect(), &noisy);
        let b = get((0..n).map(|i| req(i, 0.0, 2.0, 2)).collect(), &noisy);
        let c0 = get((0..n).map(|i| req(i, 0.0, 2.0, 0)).collect(), &clean);
        let c1 = get((0..n).map(|i| req(i, 2.5, 2.0, 0)).collect(), &clean);
        let r3 = get((0..n).map(|i| req(i, 0.0, 3.0, 0)).collect(), &clean);
        let med = |x: &[Option<objloc_pvhk::Pvhk>], y: &[Option<objloc_pvhk::Pvhk>]| {
            let mut v: Vec<f64> = x
                .iter()
                .zip(y)
                .filter_map(|(p, q)| Some(rho(p.as_ref()?, q.as_ref()?, &dist)))
                .collect();
            v.sort_by(f64::total_cmp);
            v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
        };
        println!(
            "{:>16}: noise {:.4}  angle 2.5° {:.4}  range 2→3 m {:.4}  noise+2.5° {:.4}",
            s.class,
            med(&a, &b),
            med(&c0, &c1),
            med(&c0, &r3),
            med(&a, &c1)
        );
        rings.push(a);
    }
    for (k, ring) in rings.iter().enumerate() {
        let mut nearest: Vec<f64> = ring
            .iter()
            .flatten()
            .map(|d| {
                rings
                    .iter()
                    .enumerate()
                    .filter(|(j, _)| *j != k)
                    .flat_map(|(_, r)| r.iter().flatten())
                    .map(|e| rho(d, e, &dist))
                    .fold(f64::INFINITY, f64::min)
            })
            .collect();
        nearest.sort_by(f64::total_cmp);
        println!(
            "{:>16}: median ρ to the nearest view of another object {:.4}",
            sources[k].class,
            nearest[nearest.len() / 2]
        );
    }
}
