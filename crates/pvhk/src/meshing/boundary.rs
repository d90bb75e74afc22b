//! The outer boundary of a partial view and the L boundary samples of PVHK (Sec. IV-A of
//! GLSOR-3D): "boundary points equally spaced in terms of length over the boundary".
//!
//! Loops are traced from **oriented boundary half-edges** (a half-edge `a→b` whose twin `b→a`
//! is in no triangle). Triangles are counter-clockwise as seen from the sensor, so the outer
//! loop runs counter-clockwise (positive signed image area) and holes clockwise. At a pinch
//! vertex (several boundary half-edges leave it) the successor of `u→v` is found by turning
//! around `v` through the triangle fan that contains `u→v`, which pairs the half-edges of each
//! fan sector consistently and splits pinched outlines into simple loops. The outer loop is the
//! one with the largest signed image area (not the longest).

use crate::{PartialViewMesh, PvhkError};

/// A closed boundary loop: `vertices[i] → vertices[i+1]` are boundary half-edges.
#[derive(Debug, Clone, PartialEq)]
pub struct BoundaryLoop {
    /// Vertex indices in loop order.
    pub vertices: Vec<usize>,
    /// Signed area in displayed image coordinates (u right, v up on screen), pixels².
    pub signed_area: f64,
}

/// Half-edges leaving each vertex: `(head, next vertex of the same triangle after head)`.
struct HalfEdges {
    start: Vec<usize>,
    out: Vec<(usize, usize)>,
}

impl HalfEdges {
    fn build(mesh: &PartialViewMesh) -> Self {
        let n = mesh.vertices.len();
        let mut start = vec![0usize; n + 1];
        for t in &mesh.triangles {
            t.iter().for_each(|&a| start[a + 1] += 1);
        }
        for i in 0..n {
            start[i + 1] += start[i];
        }
        let mut fill = start.clone();
        let mut out = vec![(0, 0); start[n]];
        for t in &mesh.triangles {
            for k in 0..3 {
                out[fill[t[k]]] = (t[(k + 1) % 3], t[(k + 2) % 3]);
                fill[t[k]] += 1;
            }
        }
        Self { start, out }
    }

    fn leaving(&self, a: usize) -> &[(usize, usize)] {
        &self.out[self.start[a]..self.start[a + 1]]
    }

    /// The vertex after `b` in the triangle holding half-edge `a→b`.
    fn apex(&self, a: usize, b: usize) -> Option<usize> {
        self.leaving(a).iter().find(|e| e.0 == b).map(|e| e.1)
    }

    fn is_boundary(&self, a: usize, b: usize) -> bool {
        self.apex(b, a).is_none()
    }

    /// The boundary half-edge following boundary half-edge `u→v` (turning around v in its fan).
    fn successor(&self, u: usize, v: usize) -> Option<usize> {
        let mut w = self.apex(u, v)?;
        for _ in 0..=self.leaving(v).len() {
            if self.is_boundary(v, w) {
                return Some(w);
            }
            w = self.apex(w, v)?;
        }
        None
    }
}

/// All boundary loops of `mesh`.
#[must_use]
pub fn boundary_loops(mesh: &PartialViewMesh) -> Vec<BoundaryLoop> {
    let n = mesh.vertices.len();
    if mesh.pixels.len() != n || mesh.triangles.iter().flatten().any(|&i| i >= n) {
        return Vec::new();
    }
    let he = HalfEdges::build(mesh);
    let mut used = vec![false; he.out.len()];
    let mut loops = Vec::new();
    for a in 0..mesh.vertices.len() {
        for (slot, &(b, _)) in he.leaving(a).iter().enumerate() {
            if used[he.start[a] + slot] || !he.is_boundary(a, b) {
                continue;
            }
            if let Some(vertices) = trace(&he, &mut used, a, b) {
                let signed_area = signed_image_area(mesh, &vertices);
                loops.push(BoundaryLoop {
                    vertices,
                    signed_area,
                });
            }
        }
    }
    loops
}

fn trace(he: &HalfEdges, used: &mut [bool], a: usize, b: usize) -> Option<Vec<usize>> {
    let mut vertices = Vec::new();
    let (mut u, mut v) = (a, b);
    for _ in 0..used.len() {
        let slot = he.start[u] + he.leaving(u).iter().position(|e| e.0 == v)?;
        if used[slot] {
            return None;
        }
        used[slot] = true;
        vertices.push(u);
        let w = he.successor(u, v)?;
        // A loop may pass a pinch vertex twice: it closes on its first half-edge, not vertex.
        if (v, w) == (a, b) {
            return Some(vertices);
        }
        (u, v) = (v, w);
    }
    None
}

fn signed_image_area(mesh: &PartialViewMesh, loop_: &[usize]) -> f64 {
    let m = loop_.len();
    (0..m)
        .map(|i| {
            let (p, q) = (mesh.pixels[loop_[i]], mesh.pixels[loop_[(i + 1) % m]]);
            // Displayed coordinates (u, −v): counter-clockwise on screen is positive.
            0.5 * (p[0] * -q[1] - q[0] * -p[1])
        })
        .sum()
}

/// The outer boundary: the loop with the largest signed image area.
pub fn outer_boundary(mesh: &PartialViewMesh) -> Result<BoundaryLoop, PvhkError> {
    boundary_loops(mesh)
        .into_iter()
        .filter(|l| l.signed_area > 0.0 && l.vertices.len() >= 3)
        .max_by(|a, b| a.signed_area.total_cmp(&b.signed_area))
        .ok_or(PvhkError::NoBoundary)
}

/// A point on a loop: edge `edge` (from `vertices[edge]` to the next) at fraction `s ∈ [0, 1)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopPoint {
    /// Edge index in the loop.
    pub edge: usize,
    /// Fraction along the edge.
    pub s: f64,
}

/// The anchor where the L samples start: the boundary point **straight below** the reference
/// pixel — of the crossings of the column `u = u_ref` below it, the nearest one, where the
/// downward ray first leaves the outline. (The lowest crossing was tried and rejected: on a
/// chair it jumps to a leg's foot whenever a leg passes under the reference column.)
/// Fallback (no crossing, e.g. a reference on the outline itself): the loop vertex whose
/// direction from the reference is closest to straight down.
#[must_use]
pub fn anchor_below(
    mesh: &PartialViewMesh,
    loop_: &BoundaryLoop,
    reference: [f64; 2],
) -> LoopPoint {
    let px = |i: usize| mesh.pixels[loop_.vertices[i % loop_.vertices.len()]];
    let m = loop_.vertices.len();
    let mut best: Option<(f64, LoopPoint)> = None;
    for e in 0..m {
        let (p, q) = (px(e), px(e + 1));
        // Half-open rule: an edge crosses when its ends lie on different sides of u_ref.
        if (p[0] <= reference[0]) == (q[0] <= reference[0]) {
            continue;
        }
        let s = (reference[0] - p[0]) / (q[0] - p[0]);
        let v = p[1] + s * (q[1] - p[1]);
        if v > reference[1] && best.is_none_or(|(bv, _)| v < bv) {
            best = Some((
                v,
                LoopPoint {
                    edge: e,
                    s: s.clamp(0.0, 1.0 - 1e-12),
                },
            ));
        }
    }
    best.map(|b| b.1).unwrap_or_else(|| {
        let score = |i: usize| {
            let (dx, dy) = (px(i)[0] - reference[0], px(i)[1] - reference[1]);
            let r = dx.hypot(dy);
            if r > 0.0 { dy / r } else { -2.0 }
        };
        let edge = (0..m)
            .max_by(|&a, &b| score(a).total_cmp(&score(b)))
            .unwrap_or(0);
        LoopPoint { edge, s: 0.0 }
    })
}

/// Samples `u` at `count` points equally spaced in 3D arc length along the loop, starting at
/// `start` and running in loop order (counter-clockwise as seen from the sensor); values are
/// interpolated linearly along boundary edges.
#[must_use]
pub fn sample_along(
    mesh: &PartialViewMesh,
    loop_: &BoundaryLoop,
    u: &[f64],
    start: LoopPoint,
    count: usize,
) -> Vec<f64> {
    let m = loop_.vertices.len();
    if m == 0
        || loop_
            .vertices
            .iter()
            .any(|&i| i >= mesh.vertices.len() || i >= u.len())
    {
        return Vec::new();
    }
    let vert = |i: usize| loop_.vertices[i % m];
    let len = |i: usize| {
        crate::vec3::norm(crate::vec3::sub(
            mesh.vertices[vert(i + 1)],
            mesh.vertices[vert(i)],
        ))
    };
    let perimeter: f64 = (0..m).map(len).sum();
    let mut out = Vec::with_capacity(count);
    // Walk edges from the anchor's edge; `offset` is the arc length at the current edge's start.
    let (mut e, mut offset) = (start.edge, -start.s * len(start.edge));
    for k in 0..count {
        let target = perimeter * k as f64 / count as f64;
        let mut steps = 0;
        while offset + len(e) < target && steps < m {
            offset += len(e);
            e += 1;
            steps += 1;
        }
        let l = len(e);
        let s = if l > 0.0 {
            ((target - offset) / l).clamp(0.0, 1.0)
        } else {
            0.0
        };
        out.push((1.0 - s) * u[vert(e)] + s * u[vert(e + 1)]);
    }
    out
}
