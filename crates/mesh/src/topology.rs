//! Edge topology: is a mesh closed (watertight) and consistently oriented?
//!
//! A closed, consistently oriented mesh uses every directed edge `a → b` exactly once and its
//! reverse `b → a` exactly once. Unions of such components (furniture made of boxes and
//! cylinders) still pass; that is all a z-buffer or a plane slice needs.

use crate::trimesh::TriMesh;
use std::collections::HashMap;

/// Counts of the edges that break closedness or orientation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct EdgeReport {
    /// Undirected edges used by exactly one triangle (holes).
    pub boundary: usize,
    /// Directed edges used by more than one triangle (flipped neighbours or non-manifold fans).
    pub repeated: usize,
    /// Triangles with a repeated vertex index.
    pub degenerate: usize,
}

impl EdgeReport {
    /// True when the mesh is closed and consistently oriented.
    #[must_use]
    pub fn is_closed_and_oriented(&self) -> bool {
        *self == EdgeReport::default()
    }
}

/// Counts boundary and repeated edges of `mesh` (by index, not by position).
#[must_use]
pub fn edge_report(mesh: &TriMesh) -> EdgeReport {
    let mut directed: HashMap<(u32, u32), u32> = HashMap::with_capacity(3 * mesh.len());
    let mut report = EdgeReport::default();
    for t in &mesh.triangles {
        if t[0] == t[1] || t[1] == t[2] || t[0] == t[2] {
            report.degenerate += 1;
            continue;
        }
        for k in 0..3 {
            *directed.entry((t[k], t[(k + 1) % 3])).or_default() += 1;
        }
    }
    for (&(a, b), &n) in &directed {
        if n > 1 {
            report.repeated += 1;
        }
        if !directed.contains_key(&(b, a)) {
            report.boundary += 1;
        }
    }
    report
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_tetrahedron_is_closed_and_an_open_one_is_not() {
        let v = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
        ];
        let mut m = TriMesh::new(v, vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]]).unwrap();
        assert!(edge_report(&m).is_closed_and_oriented());
        m.triangles[3].swap(1, 2);
        assert_eq!(edge_report(&m).repeated, 3);
        m.triangles.pop();
        assert_eq!(edge_report(&m).boundary, 3);
    }
}
