//! An object's footprint on the floor and which side is its back, from its mesh alone.
//!
//! The footprint is the mesh's bounding rectangle in its own frame (x, y), turned by the
//! object's heading where it is placed. The back is where the tall parts are — a bed's
//! headboard, a sofa's or a chair's backrest: the direction, in the mesh frame, of the mean of
//! the vertices in the top quarter of the mesh's height, when it lies off-centre by more than a
//! tenth of the footprint; otherwise (a cabinet, a night stand) the negative side of the
//! shorter horizontal axis. Furniture that stands against a wall turns its back to it.

use objloc_core::Se2;
use objloc_mesh::TriMesh;

/// What furniture a mesh is, recognized by its file name (case-insensitive).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Kind {
    /// `bed` (not `nightstand`).
    Bed,
    /// `nightstand`, `night_stand`.
    NightStand,
    /// `table`, `desk`.
    Table,
    /// `chair`, `stool`.
    Chair,
    /// `sofa`, `couch`.
    Sofa,
    /// `cabinet`, `wardrobe`, `shelf`, `dresser`, `refrigerator`, `fridge`.
    Cabinet,
    /// `trash`, `bin`.
    Bin,
}

impl Kind {
    /// The kind a mesh file stem names, if any.
    #[must_use]
    pub fn of_name(stem: &str) -> Option<Kind> {
        let s = stem.to_lowercase().replace(['_', '-', ' '], "");
        let has = |w: &[&str]| w.iter().any(|w| s.contains(w));
        Some(if has(&["nightstand"]) {
            Kind::NightStand
        } else if has(&["bed"]) {
            Kind::Bed
        } else if has(&["table", "desk"]) {
            Kind::Table
        } else if has(&["chair", "stool"]) {
            Kind::Chair
        } else if has(&["sofa", "couch"]) {
            Kind::Sofa
        } else if has(&[
            "cabinet",
            "wardrobe",
            "shelf",
            "dresser",
            "refrigerator",
            "fridge",
        ]) {
            Kind::Cabinet
        } else if has(&["trash", "bin"]) {
            Kind::Bin
        } else {
            return None;
        })
    }
}

/// A mesh's footprint rectangle and back direction, in the mesh frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Footprint {
    /// Lower-left corner `[x, y]` (metres).
    pub min: [f64; 2],
    /// Upper-right corner.
    pub max: [f64; 2],
    /// Direction of the back (radians, mesh frame).
    pub back: f64,
    /// Height (metres).
    pub height: f64,
}

impl Footprint {
    /// The footprint of `mesh` (see the module docs).
    #[must_use]
    pub fn of_mesh(mesh: &TriMesh) -> Footprint {
        let b = mesh.bounding_box();
        let (min, max) = ([b.min[0], b.min[1]], [b.max[0], b.max[1]]);
        let centre = [(min[0] + max[0]) / 2.0, (min[1] + max[1]) / 2.0];
        let top = b.max[2] - 0.25 * (b.max[2] - b.min[2]);
        let (mut sx, mut sy, mut n) = (0.0, 0.0, 0usize);
        for v in &mesh.vertices {
            if v[2] >= top {
                sx += v[0] - centre[0];
                sy += v[1] - centre[1];
                n += 1;
            }
        }
        let (ex, ey) = (max[0] - min[0], max[1] - min[1]);
        let (mx, my) = if n > 0 {
            (sx / n as f64, sy / n as f64)
        } else {
            (0.0, 0.0)
        };
        let back = if (mx / ex).abs().max((my / ey).abs()) > 0.1 {
            if (mx / ex).abs() >= (my / ey).abs() {
                if mx > 0.0 { 0.0 } else { std::f64::consts::PI }
            } else if my > 0.0 {
                std::f64::consts::FRAC_PI_2
            } else {
                -std::f64::consts::FRAC_PI_2
            }
        } else if ex <= ey {
            std::f64::consts::PI
        } else {
            -std::f64::consts::FRAC_PI_2
        };
        Footprint {
            min,
            max,
            back,
            height: b.max[2] - b.min[2],
        }
    }

    /// The rectangle's corners in the mesh frame, counter-clockwise.
    #[must_use]
    pub fn corners(&self) -> [[f64; 2]; 4] {
        [
            [self.min[0], self.min[1]],
            [self.max[0], self.min[1]],
            [self.max[0], self.max[1]],
            [self.min[0], self.max[1]],
        ]
    }

    /// The footprint polygon of an object at `pose`.
    #[must_use]
    pub fn at(&self, pose: Se2) -> Vec<[f64; 2]> {
        objloc_sim::path_check::place(&self.corners(), pose)
    }

    /// Half the shorter side: the radius of the map object (no particle inside it).
    #[must_use]
    pub fn inner_radius(&self) -> f64 {
        0.5 * (self.max[0] - self.min[0]).min(self.max[1] - self.min[1])
    }
}

/// The gap between two convex polygons along the best separating axis of their edges
/// (positive: apart by at least that much; zero or negative: they touch or overlap).
#[must_use]
pub fn convex_gap(a: &[[f64; 2]], b: &[[f64; 2]]) -> f64 {
    let mut best = f64::NEG_INFINITY;
    for poly in [a, b] {
        let n = poly.len();
        for i in 0..n {
            let (p, q) = (poly[i], poly[(i + 1) % n]);
            let (ex, ey) = (q[0] - p[0], q[1] - p[1]);
            let len = ex.hypot(ey);
            if len == 0.0 {
                continue;
            }
            let axis = [-ey / len, ex / len];
            let proj = |poly: &[[f64; 2]]| {
                poly.iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                        let d = v[0] * axis[0] + v[1] * axis[1];
                        (lo.min(d), hi.max(d))
                    })
            };
            let ((alo, ahi), (blo, bhi)) = (proj(a), proj(b));
            best = best.max((blo - ahi).max(alo - bhi));
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kinds_by_name() {
        assert_eq!(Kind::of_name("NightStand_01"), Some(Kind::NightStand));
        assert_eq!(Kind::of_name("Bed_01"), Some(Kind::Bed));
        assert_eq!(Kind::of_name("KitchenTable_01"), Some(Kind::Table));
        assert_eq!(Kind::of_name("Refrigerator_01"), Some(Kind::Cabinet));
        assert_eq!(Kind::of_name("Trash_01"), Some(Kind::Bin));
        assert_eq!(Kind::of_name("bunny"), None);
    }

    #[test]
    fn gaps_of_squares() {
        let sq = |x: f64| vec![[x, 0.0], [x + 1.0, 0.0], [x + 1.0, 1.0], [x, 1.0]];
        assert!((convex_gap(&sq(0.0), &sq(1.5)) - 0.5).abs() < 1e-12);
        assert!(convex_gap(&sq(0.0), &sq(0.5)) < 0.0);
    }

    #[test]
    fn the_back_is_where_the_tall_part_is() {
        // A 1 × 2 m slab 0.4 m high with a 1 m tall board along x = +0.5.
        let mut v = vec![];
        for &(x, z) in &[(-0.5, 0.0), (0.5, 0.0), (-0.5, 0.4), (0.4, 0.4)] {
            for y in [-1.0, 1.0] {
                v.push([x, y, z]);
            }
        }
        for y in [-1.0, 1.0] {
            v.push([0.5, y, 1.0]);
            v.push([0.4, y, 1.0]);
        }
        let n = v.len() as u32;
        let mesh = TriMesh::new(v, vec![[0, 1, 2], [n - 1, n - 2, n - 3]]).unwrap();
        let f = Footprint::of_mesh(&mesh);
        assert_eq!(f.back, 0.0);
        assert!((f.inner_radius() - 0.5).abs() < 1e-12);
    }
}
