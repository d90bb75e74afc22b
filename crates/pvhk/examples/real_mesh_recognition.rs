//! The prototype's protocol (DESIGN.md) on the real furniture meshes of `../shared/data/meshes`:
//! five classes, a library every 5° at 320×240, 200 test views at random angles and ranges with
//! Kinect-like depth noise, classification by the max over views (λ from held-out views) and
//! the median view error. Depth images come from a small z-buffer rasterizer in this file.
//! Writes Fig. 4(b)-like figures of each model to `target/pvhk-figures/real_*.png`.
//! Run: `cargo run --release -p objloc-pvhk --example real_mesh_recognition -- [camera_height] [key=value…]`.

use objloc_core::angle::angle_diff;
use objloc_pvhk::{
    DistanceConfig, ModelLibrary, OrganizedCloud, PvhkConfig, build_model_calibrated,
    compute_descriptor,
};
use rand::{Rng, RngExt};
use std::path::Path;

struct Mesh {
    v: Vec<[f64; 3]>,
    f: Vec<[usize; 3]>,
}

fn read_mesh(path: &Path) -> Result<Mesh, Box<dyn std::error::Error>> {
    use ply_rs_bw::ply::Property;
    let bytes = std::fs::read(path)?;
    let ply = ply_rs_bw::parser::Parser::<ply_rs_bw::ply::DefaultElement>::new()
        .read_ply(&mut std::io::Cursor::new(bytes))?;
    let num = |p: Option<&Property>| match p {
        Some(Property::Float(x)) => f64::from(*x),
        Some(Property::Double(x)) => *x,
        _ => f64::NAN,
    };
    let v = ply.payload["vertex"]
        .iter()
        .map(|e| [num(e.get("x")), num(e.get("y")), num(e.get("z"))])
        .collect();
    let mut f = Vec::new();
    for e in &ply.payload["face"] {
        let idx: Vec<usize> = match e.get("vertex_indices") {
            Some(Property::ListInt(l)) => l.iter().map(|&i| i as usize).collect(),
            Some(Property::ListUInt(l)) => l.iter().map(|&i| i as usize).collect(),
            _ => continue,
        };
        for k in 1..idx.len().saturating_sub(1) {
            f.push([idx[0], idx[k], idx[k + 1]]);
        }
    }
    Ok(Mesh { v, f })
}

/// A pinhole camera at `(r cos v, r sin v, h)` looking at `(0, 0, target_z)`; z-buffered depth.
fn render(
    mesh: &Mesh,
    v: f64,
    r: f64,
    h: f64,
    target_z: f64,
    noise: &mut impl Rng,
) -> OrganizedCloud {
    let (w, hh, f) = (320usize, 240usize, 262.5);
    let (cx, cy) = ((w as f64 - 1.0) / 2.0, (hh as f64 - 1.0) / 2.0);
    let eye = [r * v.cos(), r * v.sin(), h];
    let fwd = unit([-eye[0], -eye[1], target_z - eye[2]]);
    let right = unit(cross(fwd, [0.0, 0.0, 1.0]));
    let down = cross(fwd, right);
    let cam: Vec<[f64; 3]> = mesh
        .v
        .iter()
        .map(|p| {
            let d = [p[0] - eye[0], p[1] - eye[1], p[2] - eye[2]];
            [dot(d, right), dot(d, down), dot(d, fwd)]
        })
        .collect();
    let mut zbuf = vec![f64::INFINITY; w * hh];
    for t in &mesh.f {
        let q = t.map(|i| cam[i]);
        if q.iter().any(|p| p[2] < 0.05) {
            continue;
        }
        let s = q.map(|p| [f * p[0] / p[2] + cx, f * p[1] / p[2] + cy]);
        let area =
            (s[1][0] - s[0][0]) * (s[2][1] - s[0][1]) - (s[2][0] - s[0][0]) * (s[1][1] - s[0][1]);
        if area.abs() < 1e-12 {
            continue;
        }
        let (u0, u1) = (
            s.iter()
                .map(|p| p[0])
                .fold(f64::INFINITY, f64::min)
                .ceil()
                .max(0.0) as usize,
            s.iter()
                .map(|p| p[0])
                .fold(f64::NEG_INFINITY, f64::max)
                .floor()
                .min(w as f64 - 1.0),
        );
        let (v0, v1) = (
            s.iter()
                .map(|p| p[1])
                .fold(f64::INFINITY, f64::min)
                .ceil()
                .max(0.0) as usize,
            s.iter()
                .map(|p| p[1])
                .fold(f64::NEG_INFINITY, f64::max)
                .floor()
                .min(hh as f64 - 1.0),
        );
        if u1 < 0.0 || v1 < 0.0 {
            continue;
        }
        for py in v0..=v1 as usize {
            for px in u0..=u1 as usize {
                let (x, y) = (px as f64, py as f64);
                let b1 = ((x - s[0][0]) * (s[2][1] - s[0][1])
                    - (s[2][0] - s[0][0]) * (y - s[0][1]))
                    / area;
                let b2 = ((s[1][0] - s[0][0]) * (y - s[0][1])
                    - (x - s[0][0]) * (s[1][1] - s[0][1]))
                    / area;
                let b0 = 1.0 - b1 - b2;
                if b0 < 0.0 || b1 < 0.0 || b2 < 0.0 {
                    continue;
                }
                // Perspective-correct depth: 1/z is affine in the image.
                let z = 1.0 / (b0 / q[0][2] + b1 / q[1][2] + b2 / q[2][2]);
                let slot = &mut zbuf[py * w + px];
                *slot = slot.min(z);
            }
        }
    }
    let mut depth = vec![0.0f32; w * hh];
    for (d, &z) in depth.iter_mut().zip(&zbuf) {
        if z.is_finite() {
            // Kinect-like axial noise σ = 1.43 mm · z² (Box–Muller from the seeded stream).
            let (a, b): (f64, f64) = (noise.random::<f64>().max(1e-12), noise.random::<f64>());
            let n = (-2.0 * a.ln()).sqrt() * (std::f64::consts::TAU * b).cos();
            *d = (z + 1.43e-3 * z * z * n) as f32;
        }
    }
    OrganizedCloud::from_depth(&depth, w, hh, f, f, cx, cy).expect("finite depth")
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn unit(a: [f64; 3]) -> [f64; 3] {
    let n = dot(a, a).sqrt();
    [a[0] / n, a[1] / n, a[2] / n]
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/meshes"
    ));
    if !dir.exists() {
        println!("skipped: ../shared/data not present");
        return Ok(());
    }
    let h: f64 = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(1.0);
    // (file, symmetry order used for the view error, library range)
    let classes = [
        ("ChairA_01", 1u32, 2.0),
        ("Sofa_01", 1, 3.6),
        ("Trash_01", 0, 1.6),
        ("KitchenTable_01", 2, 2.6),
        ("NightStand_01", 1, 2.0),
    ];
    let (mut cfg, mut dist) = (PvhkConfig::default(), DistanceConfig::default());
    // Optional `key=value` overrides, for ablations: theta, dt, cyclic, min_of_means, voronoi, log, max_vertices, incidence.
    for kv in std::env::args().skip(2) {
        let (k, val) = kv.split_once('=').unwrap_or((kv.as_str(), "1"));
        let x: f64 = val.parse().unwrap_or(1.0);
        match k {
            "theta" => cfg.heat.stop = objloc_pvhk::StopRule::MinOverMean { theta: x },
            "dt" => cfg.heat.dt_area_fraction = x,
            "cyclic" => dist.cyclic = x != 0.0,
            "min_of_means" => dist.variant = objloc_pvhk::MhdVariant::MinOfMeans,
            "voronoi" => cfg.heat.mass = objloc_pvhk::MassLumping::Voronoi,
            "log" => cfg.normalisation = objloc_pvhk::Normalisation::LogMax { floor: x },
            "max_vertices" => cfg.mesh.max_vertices = Some(x as usize),
            "incidence" => cfg.mesh.max_incidence_deg = x,
            "neighbour" => {}
            other => eprintln!("ignored option {other}"),
        }
    }
    let mut rng = objloc_core::rng::stream(7, &[4]);
    let mut models = Vec::new();
    let mut meshes = Vec::new();
    for (name, order, r) in classes {
        let mesh = read_mesh(&dir.join(format!("{name}.ply")))?;
        let top = mesh.v.iter().map(|p| p[2]).fold(0.0, f64::max);
        let lib: Vec<(f64, _)> = (0..72)
            .map(|k| {
                let v = (k as f64 * 5.0).to_radians();
                (v, render(&mesh, v, r, h, top / 2.0, &mut rng))
            })
            .collect();
        let held: Vec<(f64, _)> = (0..24)
            .map(|k| {
                let v = (k as f64 * 15.0 + 7.0).to_radians();
                (
                    v,
                    render(
                        &mesh,
                        v,
                        r + 0.2 * ((k % 3) as f64 - 1.0),
                        h,
                        top / 2.0,
                        &mut rng,
                    ),
                )
            })
            .collect();
        // Library order 1 everywhere (views over the full circle); `order` only scores view errors.
        models.push(build_model_calibrated(
            name,
            if order == 0 { 0 } else { 1 },
            &lib,
            &held,
            &cfg,
            &dist,
        )?);
        meshes.push((mesh, order, r, top));
    }
    let figures = Path::new("target/pvhk-figures");
    std::fs::create_dir_all(figures)?;
    for m in &models {
        objloc_pvhk::write_model_image(
            m,
            &figures.join(format!("real_{}_descriptors.png", m.class)),
        )?;
        objloc_pvhk::write_distance_matrix_image(
            m,
            &figures.join(format!("real_{}_distances.png", m.class)),
        )?;
    }
    let neighbour: Vec<_> = models
        .iter()
        .map(|m| {
            let mut m = m.clone();
            m.lambda = m.neighbour_lambda().expect("λ");
            m
        })
        .collect();
    let library = ModelLibrary::new(if std::env::args().any(|a| a == "neighbour") {
        neighbour
    } else {
        models
    })?;
    println!(
        "λ: {:?}",
        library
            .models()
            .iter()
            .map(|m| (m.class.as_str(), (m.lambda * 1e4).round() / 1e4))
            .collect::<Vec<_>>()
    );
    let (mut correct, mut total) = (0, 0);
    let mut errs: Vec<Vec<f64>> = vec![Vec::new(); meshes.len()];
    let mut errs180: Vec<Vec<f64>> = vec![Vec::new(); meshes.len()];
    let mut confusion = vec![vec![0usize; meshes.len()]; meshes.len()];
    for i in 0..200 {
        let c = i % meshes.len();
        let (mesh, order, r, top) = &meshes[c];
        let v = rng.random::<f64>() * std::f64::consts::TAU;
        let range = r + 0.6 * (rng.random::<f64>() - 0.5);
        let Ok(d) = compute_descriptor(&render(mesh, v, range, h, top / 2.0, &mut rng), &cfg)
        else {
            continue;
        };
        let table = library.likelihoods(&d)?;
        let post = table.class_posterior(None);
        let best = (0..post.len())
            .max_by(|&a, &b| post[a].total_cmp(&post[b]))
            .unwrap_or(0);
        total += 1;
        correct += usize::from(best == c);
        confusion[c][best] += 1;
        if *order != 0 {
            let p = std::f64::consts::TAU / f64::from(*order);
            let e = angle_diff(table.most_likely_views(c, 1)[0].0, v).abs() % p;
            errs[c].push(e.min(p - e).to_degrees());
            let e = angle_diff(table.most_likely_views(c, 1)[0].0, v).abs() % std::f64::consts::PI;
            errs180[c].push(e.min(std::f64::consts::PI - e).to_degrees());
        }
    }
    println!(
        "camera height {h} m: class accuracy {correct}/{total} = {:.1} %",
        100.0 * correct as f64 / total.max(1) as f64
    );
    for (k, (e, e2)) in errs.iter_mut().zip(errs180.iter_mut()).enumerate() {
        e.sort_by(f64::total_cmp);
        e2.sort_by(f64::total_cmp);
        if !e.is_empty() {
            println!(
                "  {:>16}: median view error {:.1}° (mod {}°), {:.1}° mod 180°, over {} views; classified as {:?}",
                classes[k].0,
                e[e.len() / 2],
                360 / classes[k].1,
                e2[e2.len() / 2],
                e.len(),
                confusion[k]
            );
        } else {
            println!("  {:>16}: classified as {:?}", classes[k].0, confusion[k]);
        }
    }
    Ok(())
}
