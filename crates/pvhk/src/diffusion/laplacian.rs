//! The discrete Laplace–Beltrami operator of a partial-view mesh: the cotangent stiffness
//! matrix `L` and a lumped (diagonal) mass matrix `M`.
//!
//! Sign convention: `L` is **positive semi-definite**, `L_ij = −½(cot α_ij + cot β_ij)` for an
//! edge `ij` with opposite angles α, β, and `L_ii = −Σ_j L_ij` (so `L = −cotmatrix` of libigl),
//! hence `−M⁻¹L` approximates the Laplace–Beltrami operator Δ and heat obeys `M u̇ = −L u`.

use crate::partial_view_mesh::triangle_area;
use crate::vec3::{cross, dot, norm, sub};
use crate::{PartialViewMesh, PvhkError};
use faer::sparse::{SparseColMat, SymbolicSparseColMat};
use serde::{Deserialize, Serialize};

/// How the mass of each triangle is lumped onto its vertices.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MassLumping {
    /// A third of each incident triangle's area (libigl `MASSMATRIX_TYPE_BARYCENTRIC`).
    #[default]
    Barycentric,
    /// Mixed Voronoi areas of Meyer et al. 2003: circumcentric cells in non-obtuse triangles,
    /// `area/2` at an obtuse corner and `area/4` at the others (libigl `MASSMATRIX_TYPE_VORONOI`).
    Voronoi,
}

/// `L` and `M` of one mesh.
#[derive(Debug, Clone)]
pub struct LaplaceBeltrami {
    /// The cotangent stiffness matrix `L` (symmetric, PSD, full storage).
    pub stiffness: SparseColMat<usize, f64>,
    /// The diagonal of the lumped mass matrix `M` (m²).
    pub mass: Vec<f64>,
    /// The elimination order for factorising `M + Δt·L`: nested dissection of the pixel grid
    /// ([`crate::grid_ordering`]) for large views, `None` for faer's approximate minimum degree.
    pub elimination_order: Option<Vec<usize>>,
}

/// Cotangents smaller than this relative area (|e₁×e₂| / (|e₁|²+|e₂|²)) are treated as a
/// degenerate triangle and skipped, so a sliver never injects an infinite weight.
const DEGENERATE: f64 = 1e-12;

/// From this many vertices on, the heat operator is factorised in nested-dissection order
/// (full-resolution views; 640×480 → 20 567 vertices: 52 against 72 ms CPU per descriptor on a
/// loaded machine). Below it, i.e. on the default path decimated to ≤ 6000 vertices, AMD is
/// kept, so that descriptors, and the models built from them, stay the same to the last bit
/// (nested dissection would take 12.5 → 10.5 ms there, with other rounding).
pub const NESTED_DISSECTION_MIN_VERTICES: usize = 10_000;

impl LaplaceBeltrami {
    /// Assembles `L` (cotangent weights) and `M` (lumped as `lumping` says).
    pub fn assemble(mesh: &PartialViewMesh, lumping: MassLumping) -> Result<Self, PvhkError> {
        let n = mesh.vertices.len();
        let v = &mesh.vertices;
        if mesh.triangles.iter().flatten().any(|&i| i >= n) {
            return Err(PvhkError::InvalidConfig(
                "triangle refers to a missing vertex".into(),
            ));
        }
        let (col_ptr, row_idx) = sparsity(n, &mesh.triangles);
        let mut values = vec![0.0; row_idx.len()];
        let mut add = |i: usize, j: usize, w: f64| {
            let (s, e) = (col_ptr[j], col_ptr[j + 1]);
            // Columns hold ~7 sorted rows: a linear scan beats a search.
            if let Some(k) = row_idx[s..e].iter().position(|&r| r == i) {
                values[s + k] += w;
            }
        };
        let mut mass = vec![0.0; n];
        for t in &mesh.triangles {
            let cots = corner_cotangents(v, t);
            for k in 0..3 {
                // The corner k is opposite the edge (i, j).
                let (i, j) = (t[(k + 1) % 3], t[(k + 2) % 3]);
                let w = 0.5 * cots[k];
                add(i, j, -w);
                add(j, i, -w);
                add(i, i, w);
                add(j, j, w);
            }
            lump_mass(v, t, &cots, lumping, &mut mass);
        }
        let symbolic = SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row_idx);
        let elimination_order = (n >= NESTED_DISSECTION_MIN_VERTICES).then(|| {
            let s = mesh.stride.max(1) as f64;
            let cells: Vec<[i64; 2]> = mesh
                .pixels
                .iter()
                .map(|p| [(p[0] / s).round() as i64, (p[1] / s).round() as i64])
                .collect();
            crate::grid_ordering::nested_dissection(&cells)
        });
        Ok(Self {
            stiffness: SparseColMat::new(symbolic, values),
            mass,
            elimination_order,
        })
    }

    /// `y = L·x`.
    #[must_use]
    pub fn apply_stiffness(&self, x: &[f64]) -> Vec<f64> {
        let l = self.stiffness.as_ref();
        let mut y = vec![0.0; x.len()];
        for (j, &xj) in x.iter().enumerate() {
            let rows = l.row_idx_of_col_raw(j);
            for (r, val) in rows.iter().zip(l.val_of_col(j)) {
                y[*r] += val * xj;
            }
        }
        y
    }
}

/// The pattern of `L`: every vertex with itself and its edge neighbours, rows sorted per column.
fn sparsity(n: usize, triangles: &[[usize; 3]]) -> (Vec<usize>, Vec<usize>) {
    let mut count = vec![1usize; n];
    triangles.iter().flatten().for_each(|&i| count[i] += 2);
    let mut start = vec![0usize; n + 1];
    for i in 0..n {
        start[i + 1] = start[i] + count[i];
    }
    let mut rows = vec![0usize; start[n]];
    let mut fill = start.clone();
    for (i, f) in fill.iter_mut().enumerate().take(n) {
        rows[*f] = i;
        *f += 1;
    }
    for t in triangles {
        for k in 0..3 {
            let (i, j) = (t[k], t[(k + 1) % 3]);
            rows[fill[i]] = j;
            fill[i] += 1;
            rows[fill[j]] = i;
            fill[j] += 1;
        }
    }
    let mut col_ptr = Vec::with_capacity(n + 1);
    let mut row_idx = Vec::with_capacity(rows.len() / 2 + n);
    col_ptr.push(0);
    for j in 0..n {
        let col = &mut rows[start[j]..start[j + 1]];
        col.sort_unstable();
        let before = row_idx.len();
        for &r in col.iter() {
            if row_idx.len() == before || row_idx.last() != Some(&r) {
                row_idx.push(r);
            }
        }
        col_ptr.push(row_idx.len());
    }
    (col_ptr, row_idx)
}

/// Cotangent of the angle at each corner of triangle `t` (0 for a degenerate triangle).
fn corner_cotangents(v: &[[f64; 3]], t: &[usize; 3]) -> [f64; 3] {
    let mut cots = [0.0; 3];
    for (k, c) in cots.iter_mut().enumerate() {
        let a = sub(v[t[(k + 1) % 3]], v[t[k]]);
        let b = sub(v[t[(k + 2) % 3]], v[t[k]]);
        let s = norm(cross(a, b));
        if s > DEGENERATE * (dot(a, a) + dot(b, b)) {
            *c = dot(a, b) / s;
        }
    }
    cots
}

fn lump_mass(
    v: &[[f64; 3]],
    t: &[usize; 3],
    cots: &[f64; 3],
    lumping: MassLumping,
    mass: &mut [f64],
) {
    let area = triangle_area(v, t);
    match lumping {
        MassLumping::Barycentric => t.iter().for_each(|&i| mass[i] += area / 3.0),
        MassLumping::Voronoi => {
            let obtuse = (0..3).find(|&k| cots[k] < 0.0);
            for k in 0..3 {
                mass[t[k]] += match obtuse {
                    Some(o) if o == k => area / 2.0,
                    Some(_) => area / 4.0,
                    None => {
                        // Meyer et al. 2003: (|e_kj|² cot γ_l + |e_kl|² cot γ_j) / 8, γ the corner angles.
                        let (j, l) = ((k + 1) % 3, (k + 2) % 3);
                        let e_kj = sub(v[t[j]], v[t[k]]);
                        let e_kl = sub(v[t[l]], v[t[k]]);
                        (dot(e_kj, e_kj) * cots[l] + dot(e_kl, e_kl) * cots[j]) / 8.0
                    }
                };
            }
        }
    }
}
