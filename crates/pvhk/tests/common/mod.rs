//! Test helpers: flat organized clouds of given outlines and meshes built from them.
#![allow(dead_code)]

use objloc_pvhk::{MeshConfig, OrganizedCloud, PartialViewMesh};

/// A fronto-parallel plane at depth `z`, pixel pitch `h` (metres) on a `w × hgt` grid centred on
/// pixel `(cu, cv)`, holding the pixels whose metric position `(x, y)` satisfies `inside`.
pub fn flat_cloud(
    w: usize,
    hgt: usize,
    h: f64,
    z: f64,
    inside: impl Fn(f64, f64) -> bool,
) -> OrganizedCloud {
    let (cu, cv) = ((w / 2) as f64, (hgt / 2) as f64);
    let mut points = Vec::with_capacity(w * hgt);
    for v in 0..hgt {
        for u in 0..w {
            let (x, y) = ((u as f64 - cu) * h, (v as f64 - cv) * h);
            points.push(inside(x, y).then_some([x, y, z]));
        }
    }
    OrganizedCloud {
        width: w,
        height: hgt,
        points,
    }
}

/// The full-resolution mesh of `cloud` (no decimation).
pub fn full_mesh(cloud: &OrganizedCloud) -> PartialViewMesh {
    let cfg = MeshConfig {
        max_vertices: None,
        ..MeshConfig::default()
    };
    PartialViewMesh::from_cloud(cloud, &cfg).expect("mesh")
}

/// A mesh from explicit pixel positions (on the plane z = 1) and triangles.
pub fn mesh_from(pixels: &[[f64; 2]], triangles: &[[usize; 3]]) -> PartialViewMesh {
    PartialViewMesh {
        vertices: pixels
            .iter()
            .map(|p| [p[0] * 0.01, p[1] * 0.01, 1.0])
            .collect(),
        pixels: pixels.to_vec(),
        triangles: triangles.to_vec(),
        stride: 1,
    }
}
