//! The z-buffer rasterizer: triangles in, nearest surface per pixel out.
//!
//! Triangles are moved into the optical frame, clipped against a near plane, projected, and
//! filled row by row over the exact span where all three edge functions are non-negative
//! (no back-face culling: real meshes are not always consistently oriented). Inverse depth
//! `1/z` is affine in the image, so it is interpolated as a plane and compared per pixel.
//! Pixel centres sit at integer coordinates (see [`objloc_mesh::depth_image`]).

use nalgebra::{Isometry3, Point3, Vector3};
use objloc_mesh::{CameraIntrinsics, TriMesh};

/// Triangle id of pixels that saw nothing.
pub(crate) const NONE: u32 = u32::MAX;

/// Geometry closer than this to the optical centre is clipped away (metres).
const NEAR: f64 = 0.01;

/// The rasterizer's state for one frame.
pub(crate) struct ZBuffer {
    k: CameraIntrinsics,
    /// Depths beyond this are no data, so such triangles need not be drawn.
    far: f64,
    /// Per pixel: `1/z` of the nearest surface so far (0 = none).
    pub inv_depth: Vec<f32>,
    /// Per pixel: the drawn-triangle id of that surface, or [`NONE`].
    pub triangle: Vec<u32>,
    /// Per drawn triangle: its unit normal in the optical frame.
    pub normals: Vec<[f32; 3]>,
    /// Per drawn triangle: its label.
    pub labels: Vec<u16>,
    scratch: Vec<[f64; 3]>,
}

impl ZBuffer {
    /// An empty buffer for camera `k`, drawing nothing farther than `far`.
    pub fn new(k: CameraIntrinsics, far: f64) -> Self {
        let n = k.width as usize * k.height as usize;
        ZBuffer {
            k,
            far,
            inv_depth: vec![0.0; n],
            triangle: vec![NONE; n],
            normals: Vec::new(),
            labels: Vec::new(),
            scratch: Vec::new(),
        }
    }

    /// Forgets everything drawn, keeping the allocations.
    pub fn clear(&mut self) {
        self.inv_depth.fill(0.0);
        self.triangle.fill(NONE);
        self.normals.clear();
        self.labels.clear();
    }

    /// The camera this buffer is for.
    pub fn intrinsics(&self) -> &CameraIntrinsics {
        &self.k
    }

    /// Draws `mesh` placed at `camera_T_mesh`, labelling its pixels `label`.
    pub fn draw_mesh(&mut self, mesh: &TriMesh, camera_from_mesh: &Isometry3<f64>, label: u16) {
        let corners = mesh
            .bounding_box()
            .corners()
            .map(|c| camera_from_mesh * Point3::from(c));
        if mesh.is_empty() || !self.may_be_visible(&corners) {
            return;
        }
        let mut verts = std::mem::take(&mut self.scratch);
        verts.clear();
        verts.extend(
            mesh.vertices
                .iter()
                .map(|&v| -> [f64; 3] { (camera_from_mesh * Point3::from(v)).coords.into() }),
        );
        for t in &mesh.triangles {
            self.draw_triangle(t.map(|i| verts[i as usize]), label);
        }
        self.scratch = verts;
    }

    /// False when the box (in the optical frame) is behind the near plane, beyond range, or
    /// wholly outside one side of the view pyramid.
    fn may_be_visible(&self, corners: &[Point3<f64>; 8]) -> bool {
        let k = &self.k;
        let (w, h) = (f64::from(k.width) - 0.5, f64::from(k.height) - 0.5);
        let outside = |f: &dyn Fn(&Point3<f64>) -> bool| corners.iter().all(f);
        !(outside(&|p| p.z < NEAR)
            || outside(&|p| p.z > self.far)
            || outside(&|p| k.fx * p.x + (k.cx + 0.5) * p.z < 0.0)
            || outside(&|p| k.fx * p.x - (w - k.cx) * p.z > 0.0)
            || outside(&|p| k.fy * p.y + (k.cy + 0.5) * p.z < 0.0)
            || outside(&|p| k.fy * p.y - (h - k.cy) * p.z > 0.0))
    }

    fn draw_triangle(&mut self, tri: [[f64; 3]; 3], label: u16) {
        let in_front = tri.map(|p| p[2] >= NEAR);
        if !in_front.iter().any(|&f| f) || tri.iter().all(|p| p[2] > self.far) {
            return;
        }
        let [a, b, c] = tri.map(Vector3::from);
        let n = (b - a).cross(&(c - a));
        let len = n.norm();
        if len == 0.0 || !len.is_finite() {
            return;
        }
        let id = self.labels.len() as u32;
        let unit = n / len;
        self.normals
            .push([unit.x as f32, unit.y as f32, unit.z as f32]);
        self.labels.push(label);
        if in_front.iter().all(|&f| f) {
            self.fill(tri.map(|p| self.project(p)), id);
            return;
        }
        let poly = clip_near(&tri);
        for k in 1..poly.len() - 1 {
            let piece = [poly[0], poly[k], poly[k + 1]].map(|p| self.project(p));
            self.fill(piece, id);
        }
    }

    /// Image position and inverse depth `(u, v, 1/z)`.
    fn project(&self, p: [f64; 3]) -> [f64; 3] {
        let w = 1.0 / p[2];
        [
            self.k.fx * p[0] * w + self.k.cx,
            self.k.fy * p[1] * w + self.k.cy,
            w,
        ]
    }

    /// Fills a projected triangle, keeping the nearest surface per pixel.
    fn fill(&mut self, mut p: [[f64; 3]; 3], id: u32) {
        let area = edge(p[0], p[1], p[2]);
        if area == 0.0 || !area.is_finite() {
            return;
        }
        if area < 0.0 {
            p.swap(1, 2);
        }
        let area = area.abs();
        let (umin, umax) = pixel_range(p.map(|q| q[0]), self.k.width);
        let (vmin, vmax) = pixel_range(p.map(|q| q[1]), self.k.height);
        if vmin > vmax || umin > umax {
            return;
        }
        // Edge functions E(u, v) = A·u + B·v + C, non-negative inside; 1/z = a·u + b·v + c.
        let edges = [(p[1], p[2]), (p[2], p[0]), (p[0], p[1])].map(|(s, e)| {
            let (ea, eb) = (-(e[1] - s[1]), e[0] - s[0]);
            (ea, eb, -(ea * s[0] + eb * s[1]))
        });
        let [l0, l1, l2] = edges.map(|(ea, eb, ec)| (ea / area, eb / area, ec / area));
        let ia = l0.0 * p[0][2] + l1.0 * p[1][2] + l2.0 * p[2][2];
        let ib = l0.1 * p[0][2] + l1.1 * p[1][2] + l2.1 * p[2][2];
        let ic = l0.2 * p[0][2] + l1.2 * p[1][2] + l2.2 * p[2][2];
        let width = self.k.width as usize;
        for v in vmin as usize..=vmax as usize {
            let vf = v as f64;
            let (mut lo, mut hi) = (umin, umax);
            for &(ea, eb, ec) in &edges {
                let row = eb * vf + ec;
                if ea > 0.0 {
                    lo = lo.max(ceil(-row / ea));
                } else if ea < 0.0 {
                    hi = hi.min(floor(-row / ea));
                } else if row < 0.0 {
                    hi = -1.0;
                }
            }
            if lo > hi {
                continue;
            }
            let row_base = v * width;
            let row_iz = ib * vf + ic;
            for u in lo as usize..=hi as usize {
                let iz = (ia * u as f64 + row_iz) as f32;
                let i = row_base + u;
                if iz > self.inv_depth[i] {
                    self.inv_depth[i] = iz;
                    self.triangle[i] = id;
                }
            }
        }
    }
}

/// Twice the signed area of `(a, b, c)` in the image (positive when counter-clockwise in
/// `(u, v)` with v down, i.e. clockwise as displayed).
fn edge(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> f64 {
    (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
}

/// The pixel centres (integers) between the smallest and largest of `x`, clamped to
/// `[0, size − 1]`; empty when the first exceeds the second.
fn pixel_range(x: [f64; 3], size: u32) -> (f64, f64) {
    let lo = ceil(x[0].min(x[1]).min(x[2]).max(-1.0));
    let hi = floor(x[0].max(x[1]).max(x[2]).min(f64::from(size)));
    (lo.max(0.0), hi.min(f64::from(size) - 1.0))
}

/// `x.ceil()` without a libm call (baseline x86-64 has no rounding instruction), exact
/// within ±2⁶², saturating beyond (callers clamp to the image anyway).
fn ceil(x: f64) -> f64 {
    let t = x as i64 as f64;
    if t < x { t + 1.0 } else { t }
}

/// `x.floor()`, as [`ceil`].
fn floor(x: f64) -> f64 {
    let t = x as i64 as f64;
    if t > x { t - 1.0 } else { t }
}

/// The part of a triangle in front of the near plane: a triangle or a quadrilateral.
fn clip_near(tri: &[[f64; 3]; 3]) -> Vec<[f64; 3]> {
    let mut out = Vec::with_capacity(4);
    for i in 0..3 {
        let (a, b) = (tri[i], tri[(i + 1) % 3]);
        let (ina, inb) = (a[2] >= NEAR, b[2] >= NEAR);
        if ina {
            out.push(a);
        }
        if ina != inb {
            let t = (NEAR - a[2]) / (b[2] - a[2]);
            out.push([0, 1, 2].map(|k| a[k] + t * (b[k] - a[k])));
        }
    }
    out
}
