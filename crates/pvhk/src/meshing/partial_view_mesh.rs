//! Partial view → triangle mesh: triangulate the (optionally decimated) pixel grid, drop the
//! triangles that bridge depth discontinuities, keep the largest connected piece.
//!
//! The discontinuity test is the **incidence angle** between a triangle's normal and the ray
//! through its centroid. A grid triangle spans one pixel footprint `s = z·δ` (δ the pixel
//! angle) laterally, so a depth jump `Δz` across it tilts it by `atan(Δz / s)`: rejecting
//! incidence above θ_max cuts jumps larger than `tan(θ_max)` footprints, a bound that scales
//! with depth and pixel size by construction (a fixed 5 cm cut shatters chairs and tables, see
//! DESIGN.md) and needs no intrinsics. The default θ_max = 88° keeps jumps ≤ 29 footprints
//! (at 2 m and 320×240, 22 cm). On the real furniture meshes (examples/real_mesh_recognition.rs,
//! 5 classes, 200 noisy test views, camera at 0.8 / 1.0 / 1.3 m) 88° classified 91.0 / 96.0 /
//! 95.5 % against 84.5 / 91.5 / 94.0 % at 85°, and 80° gave 85 % at 1.0 m: over-cutting splits
//! thin parts seen at grazing angles off the largest piece, so the outline jumps between
//! neighbouring views. (The response is not smooth in θ_max: 86°–87° were also worse.)

use crate::vec3::{cross, dot, norm, sub};
use crate::{OrganizedCloud, PvhkError};
use serde::{Deserialize, Serialize};

/// How a partial view is meshed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct MeshConfig {
    /// Largest angle (degrees) between a kept triangle's normal and the viewing ray.
    pub max_incidence_deg: f64,
    /// Optional absolute bound on a triangle's 3D edge length (metres); `None` = no bound.
    pub max_edge_m: Option<f64>,
    /// Take every `stride`-th pixel in both directions (1 = full resolution).
    pub stride: usize,
    /// If set, raise the stride until the view has at most about this many vertices
    /// (320×240 recognises as well as 640×480 at a fraction of the cost, DESIGN.md).
    pub max_vertices: Option<usize>,
}

impl Default for MeshConfig {
    fn default() -> Self {
        Self {
            max_incidence_deg: 88.0,
            max_edge_m: None,
            stride: 1,
            max_vertices: Some(6000),
        }
    }
}

/// A triangulated partial view. Triangles are counter-clockwise as seen from the sensor, so
/// their normals face it and the outer boundary runs counter-clockwise in the image.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PartialViewMesh {
    /// Vertex positions, camera frame (metres).
    pub vertices: Vec<[f64; 3]>,
    /// Each vertex's image position `(u, v)` in pixels of the input cloud.
    pub pixels: Vec<[f64; 2]>,
    /// Triangles (vertex indices).
    pub triangles: Vec<[usize; 3]>,
    /// The grid stride that was used.
    pub stride: usize,
}

impl PartialViewMesh {
    /// Meshes `cloud`: grid triangulation, discontinuity rejection, largest connected component.
    pub fn from_cloud(cloud: &OrganizedCloud, cfg: &MeshConfig) -> Result<Self, PvhkError> {
        cloud.validate()?;
        if !(cfg.max_incidence_deg > 0.0 && cfg.max_incidence_deg <= 90.0) || cfg.stride == 0 {
            return Err(PvhkError::InvalidConfig(format!(
                "max_incidence_deg = {} (must be in (0, 90]), stride = {} (must be ≥ 1)",
                cfg.max_incidence_deg, cfg.stride
            )));
        }
        let valid = cloud.valid_count();
        if valid == 0 {
            return Err(PvhkError::EmptyView);
        }
        let stride = choose_stride(valid, cfg);
        let grid = Grid::sample(cloud, stride);
        let triangles = triangulate(&grid, cfg);
        Ok(largest_component(&grid, &triangles, stride))
    }

    /// Total surface area (m²).
    #[must_use]
    pub fn area(&self) -> f64 {
        self.triangles
            .iter()
            .map(|t| triangle_area(&self.vertices, t))
            .sum()
    }

    /// Wavefront OBJ text of the mesh (used by the libigl cross-check).
    #[must_use]
    pub fn to_obj(&self) -> String {
        use std::fmt::Write;
        let mut s = String::new();
        for p in &self.vertices {
            let _ = writeln!(s, "v {:.17e} {:.17e} {:.17e}", p[0], p[1], p[2]);
        }
        for t in &self.triangles {
            let _ = writeln!(s, "f {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1);
        }
        s
    }
}

/// Area of triangle `t`.
#[must_use]
pub fn triangle_area(v: &[[f64; 3]], t: &[usize; 3]) -> f64 {
    0.5 * norm(cross(sub(v[t[1]], v[t[0]]), sub(v[t[2]], v[t[0]])))
}

fn choose_stride(valid: usize, cfg: &MeshConfig) -> usize {
    let auto = cfg
        .max_vertices
        .filter(|&m| m > 0)
        .map_or(1, |m| (valid as f64 / m as f64).sqrt().ceil() as usize);
    cfg.stride.max(auto).max(1)
}

/// The sub-sampled pixel grid, a view into the cloud.
struct Grid<'a> {
    w: usize,
    h: usize,
    stride: usize,
    cloud: &'a OrganizedCloud,
}

impl<'a> Grid<'a> {
    fn sample(cloud: &'a OrganizedCloud, stride: usize) -> Self {
        Self {
            w: cloud.width.div_ceil(stride),
            h: cloud.height.div_ceil(stride),
            stride,
            cloud,
        }
    }

    fn len(&self) -> usize {
        self.w * self.h
    }

    fn at(&self, i: usize, j: usize) -> Option<[f64; 3]> {
        self.cloud.points[j * self.stride * self.cloud.width + i * self.stride]
    }

    fn at_index(&self, k: usize) -> Option<[f64; 3]> {
        self.at(k % self.w, k / self.w)
    }
}

/// Candidate triangles per 2×2 block, counter-clockwise in the displayed image (u right, v down).
fn triangulate(g: &Grid<'_>, cfg: &MeshConfig) -> Vec<[usize; 3]> {
    let cos_max = cfg.max_incidence_deg.to_radians().cos();
    let mut out = Vec::new();
    for j in 0..g.h.saturating_sub(1) {
        for i in 0..g.w.saturating_sub(1) {
            let idx = [
                j * g.w + i,
                j * g.w + i + 1,
                (j + 1) * g.w + i,
                (j + 1) * g.w + i + 1,
            ];
            let p = [
                g.at(i, j),
                g.at(i + 1, j),
                g.at(i, j + 1),
                g.at(i + 1, j + 1),
            ];
            let [a, b, c, d] = [0, 1, 2, 3];
            let tris: &[[usize; 3]] = match p.map(|q| q.is_some()) {
                [true, true, true, true] => {
                    let (pa, pb, pc, pd) = (
                        p[0].unwrap_or_default(),
                        p[1].unwrap_or_default(),
                        p[2].unwrap_or_default(),
                        p[3].unwrap_or_default(),
                    );
                    // The shorter 3D diagonal gives the better-shaped pair.
                    if norm(sub(pa, pd)) <= norm(sub(pb, pc)) {
                        &[[a, c, d], [a, d, b]]
                    } else {
                        &[[a, c, b], [b, c, d]]
                    }
                }
                [false, true, true, true] => &[[b, c, d]],
                [true, false, true, true] => &[[a, c, d]],
                [true, true, false, true] => &[[a, d, b]],
                [true, true, true, false] => &[[a, c, b]],
                _ => &[],
            };
            for t in tris {
                let q = t.map(|k| p[k].unwrap_or_default());
                if keeps_triangle(q, cos_max, cfg.max_edge_m) {
                    out.push(t.map(|k| idx[k]));
                }
            }
        }
    }
    out
}

/// The discontinuity test (module docs): incidence angle, then the optional absolute edge bound.
fn keeps_triangle(q: [[f64; 3]; 3], cos_max: f64, max_edge: Option<f64>) -> bool {
    let n = cross(sub(q[1], q[0]), sub(q[2], q[0]));
    let ray = [
        q[0][0] + q[1][0] + q[2][0],
        q[0][1] + q[1][1] + q[2][1],
        q[0][2] + q[1][2] + q[2][2],
    ];
    let denom = norm(n) * norm(ray);
    if denom <= 0.0 || dot(n, ray).abs() < cos_max * denom {
        return false;
    }
    max_edge.is_none_or(|m| (0..3).all(|k| norm(sub(q[k], q[(k + 1) % 3])) <= m))
}

fn largest_component(g: &Grid<'_>, tris: &[[usize; 3]], stride: usize) -> PartialViewMesh {
    let mut parent: Vec<usize> = (0..g.len()).collect();
    for t in tris {
        union(&mut parent, t[0], t[1]);
        union(&mut parent, t[0], t[2]);
    }
    let mut size = vec![0usize; g.len()];
    for t in tris {
        size[find(&mut parent, t[0])] += 1;
    }
    let Some(best) = (0..size.len())
        .max_by_key(|&r| (size[r], std::cmp::Reverse(r)))
        .filter(|&r| size[r] > 0)
    else {
        return PartialViewMesh {
            stride,
            ..Default::default()
        };
    };
    let mut new_index = vec![usize::MAX; g.len()];
    let mut mesh = PartialViewMesh {
        stride,
        ..Default::default()
    };
    for t in tris {
        if find(&mut parent, t[0]) != best {
            continue;
        }
        let tri = t.map(|k| {
            if new_index[k] == usize::MAX {
                new_index[k] = mesh.vertices.len();
                mesh.vertices.push(g.at_index(k).unwrap_or_default());
                mesh.pixels
                    .push([((k % g.w) * stride) as f64, ((k / g.w) * stride) as f64]);
            }
            new_index[k]
        });
        mesh.triangles.push(tri);
    }
    mesh
}

fn find(parent: &mut [usize], mut x: usize) -> usize {
    while parent[x] != x {
        parent[x] = parent[parent[x]];
        x = parent[x];
    }
    x
}

fn union(parent: &mut [usize], a: usize, b: usize) {
    let (ra, rb) = (find(parent, a), find(parent, b));
    if ra != rb {
        parent[ra.max(rb)] = ra.min(rb);
    }
}
