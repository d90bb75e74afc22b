//! Closed, outward-facing solids that the furniture models are assembled from.

use crate::trimesh::TriMesh;
use nalgebra::{Isometry3, Vector3};
use std::f64::consts::TAU;

/// The box `[min, max]`.
#[must_use]
pub fn cuboid(min: [f64; 3], max: [f64; 3]) -> TriMesh {
    let vertices = (0..8)
        .map(|k| [0, 1, 2].map(|i| if k >> i & 1 == 0 { min[i] } else { max[i] }))
        .collect();
    // Corner k has bit i set when it is at max along axis i; each face CCW seen from outside.
    let quads = [
        [0, 2, 3, 1],
        [4, 5, 7, 6],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 4, 6, 2],
        [1, 3, 7, 5],
    ];
    TriMesh {
        vertices,
        triangles: quads.iter().flat_map(|&q| quad(q)).collect(),
    }
}

/// A box of size `size` centred on `(x, y)` from height `z0` to `z0 + size[2]`.
#[must_use]
pub fn block(x: f64, y: f64, z0: f64, size: [f64; 3]) -> TriMesh {
    let [sx, sy, sz] = size;
    cuboid(
        [x - sx / 2.0, y - sy / 2.0, z0],
        [x + sx / 2.0, y + sy / 2.0, z0 + sz],
    )
}

/// The closed solid between two concentric regular polygons (`r_inner` = 0 for a full
/// cylinder) from height `z0` to `z1`, with `segments` sides, axis at `(x, y)`.
#[must_use]
pub fn tube(
    x: f64,
    y: f64,
    z0: f64,
    z1: f64,
    r_inner: f64,
    r_outer: f64,
    segments: u32,
) -> TriMesh {
    if r_inner <= 0.0 {
        return cylinder(x, y, z0, z1, r_outer, segments);
    }
    let n = segments;
    let ring = |r: f64, z: f64| {
        (0..n).map(move |k| {
            let a = TAU * f64::from(k) / f64::from(n);
            [x + r * a.cos(), y + r * a.sin(), z]
        })
    };
    // Rings: 0 outer bottom, 1 outer top, 2 inner bottom, 3 inner top.
    let vertices = ring(r_outer, z0)
        .chain(ring(r_outer, z1))
        .chain(ring(r_inner, z0))
        .chain(ring(r_inner, z1))
        .collect();
    let v = |ring: u32, k: u32| ring * n + k % n;
    let mut triangles = Vec::new();
    for k in 0..n {
        triangles.extend(quad([v(0, k), v(0, k + 1), v(1, k + 1), v(1, k)])); // outside
        triangles.extend(quad([v(2, k), v(3, k), v(3, k + 1), v(2, k + 1)])); // inside
        triangles.extend(quad([v(1, k), v(1, k + 1), v(3, k + 1), v(3, k)])); // top
        triangles.extend(quad([v(0, k), v(2, k), v(2, k + 1), v(0, k + 1)])); // bottom
    }
    TriMesh {
        vertices,
        triangles,
    }
}

/// A closed regular prism (a cylinder with `segments` sides) with axis at `(x, y)`.
#[must_use]
pub fn cylinder(x: f64, y: f64, z0: f64, z1: f64, r: f64, segments: u32) -> TriMesh {
    let n = segments;
    let mut vertices: Vec<[f64; 3]> = Vec::with_capacity(2 * n as usize + 2);
    for z in [z0, z1] {
        vertices.extend((0..n).map(|k| {
            let a = TAU * f64::from(k) / f64::from(n);
            [x + r * a.cos(), y + r * a.sin(), z]
        }));
    }
    let (bottom, top) = (2 * n, 2 * n + 1);
    vertices.push([x, y, z0]);
    vertices.push([x, y, z1]);
    let mut triangles = Vec::new();
    for k in 0..n {
        let k1 = (k + 1) % n;
        triangles.extend(quad([k, k1, n + k1, n + k]));
        triangles.push([bottom, k1, k]);
        triangles.push([top, n + k, n + k1]);
    }
    TriMesh {
        vertices,
        triangles,
    }
}

/// `mesh` turned by `angle` about the vertical axis through the origin.
#[must_use]
pub fn turned(mesh: &TriMesh, angle: f64) -> TriMesh {
    mesh.transformed(&Isometry3::rotation(Vector3::z() * angle))
}

/// `mesh` tilted by `angle` about the horizontal y axis through `(x, z)`.
#[must_use]
pub fn tilted_about_y(mesh: &TriMesh, angle: f64, x: f64, z: f64) -> TriMesh {
    let to = Isometry3::translation(x, 0.0, z);
    mesh.transformed(&(to * Isometry3::rotation(Vector3::y() * angle) * to.inverse()))
}

fn quad([a, b, c, d]: [u32; 4]) -> [[u32; 3]; 2] {
    [[a, b, c], [a, c, d]]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::topology::edge_report;

    #[test]
    fn primitives_are_closed_outward_solids_of_the_right_volume() {
        let b = cuboid([0.0, 0.0, 0.0], [1.0, 2.0, 3.0]);
        assert!(edge_report(&b).is_closed_and_oriented());
        assert!((b.signed_volume() - 6.0).abs() < 1e-12);
        let n = 64;
        let polygon_area = |r: f64| 0.5 * f64::from(n) * r * r * (TAU / f64::from(n)).sin();
        let c = cylinder(1.0, 1.0, 0.0, 2.0, 0.5, n);
        assert!(edge_report(&c).is_closed_and_oriented());
        assert!((c.signed_volume() - 2.0 * polygon_area(0.5)).abs() < 1e-12);
        let t = tube(0.0, 0.0, 0.0, 1.0, 0.4, 0.5, n);
        assert!(edge_report(&t).is_closed_and_oriented());
        assert!((t.signed_volume() - (polygon_area(0.5) - polygon_area(0.4))).abs() < 1e-12);
    }
}
