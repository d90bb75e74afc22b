//! [`TriMesh`]: vertices in metres (f64) and counter-clockwise triangles (u32 indices).
//!
//! Triangles are wound counter-clockwise seen from outside, so face normals computed by the
//! right-hand rule point out of the object.

use nalgebra::{Isometry3, Point3, Vector3};
use serde::{Deserialize, Serialize};

/// An axis-aligned bounding box.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Aabb {
    /// The smallest corner.
    pub min: [f64; 3],
    /// The largest corner.
    pub max: [f64; 3],
}

impl Aabb {
    /// The empty box (min = +∞, max = −∞), neutral for [`Aabb::extend`].
    pub const EMPTY: Aabb = Aabb {
        min: [f64::INFINITY; 3],
        max: [f64::NEG_INFINITY; 3],
    };

    /// True when no point was added.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        (0..3).any(|i| self.min[i] > self.max[i])
    }

    /// Grows the box to contain `p`.
    pub fn extend(&mut self, p: [f64; 3]) {
        for (i, c) in p.into_iter().enumerate() {
            self.min[i] = self.min[i].min(c);
            self.max[i] = self.max[i].max(c);
        }
    }

    /// The extent along each axis (zero for an empty box).
    #[must_use]
    pub fn size(&self) -> [f64; 3] {
        if self.is_empty() {
            return [0.0; 3];
        }
        [0, 1, 2].map(|i| self.max[i] - self.min[i])
    }

    /// The centre.
    #[must_use]
    pub fn center(&self) -> [f64; 3] {
        [0, 1, 2].map(|i| 0.5 * (self.min[i] + self.max[i]))
    }

    /// True when `p` lies inside the box grown by `margin` on every side.
    #[must_use]
    pub fn contains(&self, p: [f64; 3], margin: f64) -> bool {
        (0..3).all(|i| p[i] >= self.min[i] - margin && p[i] <= self.max[i] + margin)
    }

    /// The eight corners.
    #[must_use]
    pub fn corners(&self) -> [[f64; 3]; 8] {
        std::array::from_fn(|k| {
            [0, 1, 2].map(|i| {
                if k >> i & 1 == 0 {
                    self.min[i]
                } else {
                    self.max[i]
                }
            })
        })
    }
}

/// An indexed triangle mesh.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct TriMesh {
    /// Vertex positions (metres).
    pub vertices: Vec<[f64; 3]>,
    /// Triangles as indices into `vertices`, counter-clockwise seen from outside.
    pub triangles: Vec<[u32; 3]>,
}

impl TriMesh {
    /// Builds a mesh, checking that every index is in range and every coordinate finite.
    ///
    /// # Errors
    /// A sentence naming the first bad triangle or vertex.
    pub fn new(vertices: Vec<[f64; 3]>, triangles: Vec<[u32; 3]>) -> Result<Self, String> {
        let mesh = TriMesh {
            vertices,
            triangles,
        };
        mesh.validate()?;
        Ok(mesh)
    }

    /// Checks indices and coordinates, as [`TriMesh::new`] does.
    ///
    /// # Errors
    /// A sentence naming the first bad triangle or vertex.
    pub fn validate(&self) -> Result<(), String> {
        if let Some(i) = self
            .vertices
            .iter()
            .position(|v| v.iter().any(|c| !c.is_finite()))
        {
            return Err(format!(
                "vertex {i} has a non-finite coordinate {:?}",
                self.vertices[i]
            ));
        }
        let n = self.vertices.len();
        for (t, tri) in self.triangles.iter().enumerate() {
            if let Some(&i) = tri.iter().find(|&&i| i as usize >= n) {
                return Err(format!(
                    "triangle {t} refers to vertex {i}, but there are {n} vertices"
                ));
            }
        }
        Ok(())
    }

    /// The number of triangles.
    #[must_use]
    pub fn len(&self) -> usize {
        self.triangles.len()
    }

    /// True when there is no triangle.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.triangles.is_empty()
    }

    /// The box around all vertices.
    #[must_use]
    pub fn bounding_box(&self) -> Aabb {
        let mut b = Aabb::EMPTY;
        self.vertices.iter().for_each(|&v| b.extend(v));
        b
    }

    /// The three corners of triangle `t`.
    #[must_use]
    pub fn corners(&self, t: usize) -> [[f64; 3]; 3] {
        self.triangles[t].map(|i| self.vertices[i as usize])
    }

    /// The unnormalised normal of triangle `t`: (b − a) × (c − a), twice the area in length.
    #[must_use]
    pub fn area_normal(&self, t: usize) -> Vector3<f64> {
        let [a, b, c] = self.corners(t).map(Vector3::from);
        (b - a).cross(&(c - a))
    }

    /// Unit face normals (zero for degenerate triangles).
    #[must_use]
    pub fn face_normals(&self) -> Vec<[f64; 3]> {
        (0..self.len())
            .map(|t| unit_or_zero(self.area_normal(t)).into())
            .collect()
    }

    /// Area-weighted unit vertex normals (zero for unreferenced vertices).
    #[must_use]
    pub fn vertex_normals(&self) -> Vec<[f64; 3]> {
        let mut acc = vec![Vector3::zeros(); self.vertices.len()];
        for t in 0..self.len() {
            let n = self.area_normal(t);
            self.triangles[t].iter().for_each(|&i| acc[i as usize] += n);
        }
        acc.into_iter().map(|n| unit_or_zero(n).into()).collect()
    }

    /// The total surface area.
    #[must_use]
    pub fn area(&self) -> f64 {
        (0..self.len())
            .map(|t| 0.5 * self.area_normal(t).norm())
            .sum()
    }

    /// The signed enclosed volume (divergence theorem); positive for a closed mesh whose
    /// triangles face outwards.
    #[must_use]
    pub fn signed_volume(&self) -> f64 {
        (0..self.len())
            .map(|t| {
                let [a, b, c] = self.corners(t).map(Vector3::from);
                a.dot(&b.cross(&c)) / 6.0
            })
            .sum()
    }

    /// The mesh moved by the rigid motion `pose` (new = pose · old).
    #[must_use]
    pub fn transformed(&self, pose: &Isometry3<f64>) -> TriMesh {
        let vertices = self
            .vertices
            .iter()
            .map(|&v| (pose * Point3::from(v)).coords.into())
            .collect();
        TriMesh {
            vertices,
            triangles: self.triangles.clone(),
        }
    }

    /// The mesh translated by `t`.
    #[must_use]
    pub fn translated(&self, t: [f64; 3]) -> TriMesh {
        self.transformed(&Isometry3::translation(t[0], t[1], t[2]))
    }

    /// The mesh scaled uniformly about the origin (e.g. a model in centimetres by 0.01).
    #[must_use]
    pub fn scaled(&self, s: f64) -> TriMesh {
        let vertices = self.vertices.iter().map(|v| v.map(|c| c * s)).collect();
        TriMesh {
            vertices,
            triangles: self.triangles.clone(),
        }
    }

    /// Appends `other`'s vertices and triangles (indices shifted).
    pub fn merge(&mut self, other: &TriMesh) {
        let base =
            u32::try_from(self.vertices.len()).expect("mesh has more than u32::MAX vertices");
        self.vertices.extend_from_slice(&other.vertices);
        self.triangles
            .extend(other.triangles.iter().map(|t| t.map(|i| i + base)));
    }

    /// All `parts` in one mesh.
    #[must_use]
    pub fn merged<'a>(parts: impl IntoIterator<Item = &'a TriMesh>) -> TriMesh {
        let mut m = TriMesh::default();
        parts.into_iter().for_each(|p| m.merge(p));
        m
    }

    /// Reverses every triangle's winding (normals point the other way).
    pub fn flip_orientation(&mut self) {
        self.triangles.iter_mut().for_each(|t| t.swap(1, 2));
    }

    /// The mesh moved so that its bounding box is centred on x = y = 0 with its bottom at
    /// z = 0: the "origin at the bottom centre" convention of objloc's models.
    #[must_use]
    pub fn bottom_centred(&self) -> TriMesh {
        let b = self.bounding_box();
        if b.is_empty() {
            return self.clone();
        }
        let c = b.center();
        self.translated([-c[0], -c[1], -b.min[2]])
    }
}

fn unit_or_zero(n: Vector3<f64>) -> Vector3<f64> {
    let len = n.norm();
    if len > 0.0 { n / len } else { Vector3::zeros() }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tetra() -> TriMesh {
        let v = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
        ];
        TriMesh::new(v, vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]]).unwrap()
    }

    #[test]
    fn tetrahedron_volume_area_and_normals() {
        let m = tetra();
        assert!((m.signed_volume() - 1.0 / 6.0).abs() < 1e-12);
        let expected_area = 1.5 + 3f64.sqrt() / 2.0;
        assert!((m.area() - expected_area).abs() < 1e-12);
        assert_eq!(m.face_normals()[0], [0.0, 0.0, -1.0]);
    }

    #[test]
    fn rejects_out_of_range_indices_and_nan() {
        assert!(
            TriMesh::new(vec![[0.0; 3]; 3], vec![[0, 1, 3]])
                .unwrap_err()
                .contains("vertex 3")
        );
        assert!(TriMesh::new(vec![[f64::NAN, 0.0, 0.0]], vec![]).is_err());
    }

    #[test]
    fn transform_keeps_volume_and_moves_the_box() {
        let m = tetra();
        let pose = Isometry3::new(Vector3::new(1.0, 2.0, 3.0), Vector3::new(0.3, -0.2, 1.0));
        let t = m.transformed(&pose);
        assert!((t.signed_volume() - m.signed_volume()).abs() < 1e-12);
        let back = t.transformed(&pose.inverse());
        for (a, b) in back.vertices.iter().zip(&m.vertices) {
            assert!((0..3).all(|i| (a[i] - b[i]).abs() < 1e-12));
        }
        let moved = m.translated([1.0, 0.0, 0.0]).bounding_box();
        assert_eq!(moved.min, [1.0, 0.0, 0.0]);
    }

    #[test]
    fn merge_shifts_indices_and_flip_negates_volume() {
        let mut m = tetra();
        m.merge(&tetra().translated([5.0, 0.0, 0.0]));
        assert_eq!(m.vertices.len(), 8);
        assert_eq!(m.triangles[4], [4, 6, 5]);
        assert!((m.signed_volume() - 2.0 / 6.0).abs() < 1e-12);
        m.flip_orientation();
        assert!((m.signed_volume() + 2.0 / 6.0).abs() < 1e-12);
        let c = m.bottom_centred().bounding_box();
        assert!((c.min[2]).abs() < 1e-12 && (c.center()[0]).abs() < 1e-12);
    }
}
