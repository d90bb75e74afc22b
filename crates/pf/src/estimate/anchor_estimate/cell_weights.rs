//! The weight held by each cell of a uniform grid over the particles, for scoring the anchors
//! of the estimate: an anchor's discretized τ-disc then costs ~50 cell reads however dense the
//! cloud is.
//!
//! Cells are stored densely while the cloud's bounding box holds at most a few cells per
//! particle; a sparse cloud (few particles spread over a large map) keeps only its occupied
//! cells, sorted by key, so memory and time stay O(J) either way. The grid holds no member
//! lists: the estimate gathers its neighbourhoods by streaming over the particles instead,
//! which reads memory in order rather than hopping between cells.

use crate::global_initialization::CHUNK;
use crate::particles::Particles;
use rayon::prelude::*;

/// Per-cell weights over the particles' bounding box (see the module documentation).
pub(super) struct CellWeights {
    origin: [f64; 2],
    cell: f64,
    dims: [usize; 2],
    /// Occupied cell keys (`j·dims[0] + i`), sorted; empty when the grid is dense.
    sparse_keys: Vec<u64>,
    weight: Vec<f64>,
}

impl CellWeights {
    /// The grid of side `cell` over `p` (coarsened for absurd extents) and its cell weights.
    ///
    /// Cell indices are computed in parallel; the weights are then added in particle order,
    /// so every cell's weight is the same sum, rounded the same way, on any number of threads.
    pub(super) fn new(p: &Particles, cell: f64) -> Self {
        let (lo, hi) = bounding_box(p);
        let mut cell = cell;
        let dims_for = |c: f64| {
            [
                ((hi[0] - lo[0]) / c) as usize + 1,
                ((hi[1] - lo[1]) / c) as usize + 1,
            ]
        };
        // Keys must fit in u64 and cell indices in i64: coarsen absurdly large extents.
        while dims_for(cell)[0].saturating_mul(dims_for(cell)[1]) > (1usize << 40) {
            cell *= 2.0;
        }
        let dims = dims_for(cell);
        let mut g = CellWeights {
            origin: lo,
            cell,
            dims,
            sparse_keys: Vec::new(),
            weight: Vec::new(),
        };
        let cells = dims[0] * dims[1];
        let mut slots = vec![0u32; p.len()];
        if cells <= 4 * p.len() + 65_536 {
            // Dense: the slot is the key (below 4J + 65 536, so it fits u32 for J < 2^30).
            fill_chunks(&mut slots, p, |x, y| g.key(x, y) as u32);
            g.weight = vec![0.0; cells];
        } else {
            let mut keys = vec![0u64; p.len()];
            fill_chunks(&mut keys, p, |x, y| g.key(x, y));
            let mut sorted = keys.clone();
            sorted.par_sort_unstable();
            sorted.dedup();
            g.sparse_keys = sorted;
            slots
                .par_chunks_mut(CHUNK)
                .zip(keys.par_chunks(CHUNK))
                .for_each(|(s, k)| {
                    for (s, k) in s.iter_mut().zip(k) {
                        *s = g.sparse_keys.binary_search(k).unwrap_or(0) as u32;
                    }
                });
            g.weight = vec![0.0; g.sparse_keys.len()];
        }
        for (&s, &w) in slots.iter().zip(&p.weight) {
            g.weight[s as usize] += w;
        }
        g
    }

    #[inline]
    fn cell_of(&self, x: f64, y: f64) -> (i64, i64) {
        (
            ((x - self.origin[0]) / self.cell) as i64,
            ((y - self.origin[1]) / self.cell) as i64,
        )
    }

    #[inline]
    fn key(&self, x: f64, y: f64) -> u64 {
        let (i, j) = self.cell_of(x, y);
        (j.clamp(0, self.dims[1] as i64 - 1) as u64) * self.dims[0] as u64
            + i.clamp(0, self.dims[0] as i64 - 1) as u64
    }

    /// The storage slot of cell `(i, j)`, if it holds particles.
    fn slot(&self, i: i64, j: i64) -> Option<usize> {
        let key = j as u64 * self.dims[0] as u64 + i as u64;
        if self.sparse_keys.is_empty() {
            Some(key as usize)
        } else {
            self.sparse_keys.binary_search(&key).ok()
        }
    }

    /// The weight in the cells whose centres are within `r` of the centre of `(x, y)`'s cell.
    pub(super) fn disc_weight(&self, x: f64, y: f64, r: f64) -> f64 {
        let reach = (r / self.cell).floor() as i64;
        let r2 = (r / self.cell).powi(2);
        let (ci, cj) = self.cell_of(x, y);
        let mut w = 0.0;
        for j in (cj - reach).max(0)..=(cj + reach).min(self.dims[1] as i64 - 1) {
            for i in (ci - reach).max(0)..=(ci + reach).min(self.dims[0] as i64 - 1) {
                let (di, dj) = (i - ci, j - cj);
                if ((di * di + dj * dj) as f64) <= r2
                    && let Some(c) = self.slot(i, j)
                {
                    w += self.weight[c];
                }
            }
        }
        w
    }

    /// True when the occupied cells are stored sparsely.
    #[cfg(test)]
    pub(super) fn is_sparse(&self) -> bool {
        !self.sparse_keys.is_empty()
    }
}

/// The bounding box `(lo, hi)` of the finite particle coordinates, chunk by chunk. NaN
/// coordinates are skipped by the comparisons; ±∞ ones (which would blow the grid up) send
/// the box to a slow path that skips them too, so such a particle is clamped into an edge cell.
fn bounding_box(p: &Particles) -> ([f64; 2], [f64; 2]) {
    let box_of = |extent: fn(&[f64]) -> (f64, f64)| {
        p.x.par_chunks(CHUNK)
            .zip(p.y.par_chunks(CHUNK))
            .map(|(xs, ys)| {
                let ((xl, xh), (yl, yh)) = (extent(xs), extent(ys));
                ([xl, yl], [xh, yh])
            })
            // min and max are exact, so the grouping does not matter.
            .reduce(
                || ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]),
                |(a, b), (c, d)| {
                    (
                        [a[0].min(c[0]), a[1].min(c[1])],
                        [b[0].max(d[0]), b[1].max(d[1])],
                    )
                },
            )
    };
    let finite = |(lo, hi): &([f64; 2], [f64; 2])| lo.iter().chain(hi).all(|v| v.is_finite());
    let mut b = box_of(extent);
    if !finite(&b) {
        b = box_of(finite_extent);
    }
    if finite(&b) { b } else { ([0.0; 2], [0.0; 2]) }
}

/// `(min, max)` of `v` ignoring NaN, in four lanes of comparisons and selections that compile
/// to packed min/max instructions.
fn extent(v: &[f64]) -> (f64, f64) {
    let (mut lo, mut hi) = ([f64::INFINITY; 4], [f64::NEG_INFINITY; 4]);
    let mut lanes = v.chunks_exact(4);
    for q in lanes.by_ref() {
        for k in 0..4 {
            lo[k] = if q[k] < lo[k] { q[k] } else { lo[k] };
            hi[k] = if q[k] > hi[k] { q[k] } else { hi[k] };
        }
    }
    for &x in lanes.remainder() {
        (lo[0], hi[0]) = (lo[0].min(x), hi[0].max(x));
    }
    (
        lo.iter().copied().fold(f64::INFINITY, f64::min),
        hi.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    )
}

/// `(min, max)` of the finite values of `v`.
fn finite_extent(v: &[f64]) -> (f64, f64) {
    v.iter()
        .filter(|x| x.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &x| {
            (lo.min(x), hi.max(x))
        })
}

/// `out[j] = f(x_j, y_j)`, in parallel over fixed chunks.
fn fill_chunks<T: Send>(out: &mut [T], p: &Particles, f: impl Fn(f64, f64) -> T + Sync) {
    out.par_chunks_mut(CHUNK)
        .zip(p.x.par_chunks(CHUNK).zip(p.y.par_chunks(CHUNK)))
        .for_each(|(o, (xs, ys))| {
            for (o, (&x, &y)) in o.iter_mut().zip(xs.iter().zip(ys)) {
                *o = f(x, y);
            }
        });
}

#[cfg(test)]
mod tests {
    use super::*;
    use objloc_core::Se2;

    /// The weight of the cells within `r` cells of `(x, y)`'s cell, by brute force.
    fn brute_disc_weight(g: &CellWeights, p: &Particles, x: f64, y: f64, r: f64) -> f64 {
        let (ci, cj) = g.cell_of(x, y);
        let r2 = (r / g.cell).powi(2);
        (0..p.len())
            .filter(|&m| {
                let k = g.key(p.x[m], p.y[m]);
                let (i, j) = ((k % g.dims[0] as u64) as i64, (k / g.dims[0] as u64) as i64);
                (((i - ci).pow(2) + (j - cj).pow(2)) as f64) <= r2
            })
            .map(|m| p.weight[m])
            .sum()
    }

    #[test]
    fn infinite_and_nan_coordinates_land_in_edge_cells() {
        let mut p = Particles::with_len(5);
        for (j, x) in [0.0, 1.0, f64::INFINITY, f64::NAN, f64::NEG_INFINITY]
            .into_iter()
            .enumerate()
        {
            p.set_pose(j, Se2::new(x, 0.5, 0.0));
        }
        assert_eq!(bounding_box(&p), ([0.0, 0.5], [1.0, 0.5]));
        let g = CellWeights::new(&p, 0.075);
        assert_eq!(g.dims, [14, 1]);
        // Every particle's weight is in some cell.
        assert!((g.weight.iter().sum::<f64>() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn sparse_and_dense_grids_weigh_the_same_discs() {
        // Two tight clusters 500 m apart force the sparse layout; one cluster alone is dense.
        for spread in [500.0, 0.0] {
            let mut p = Particles::with_len(400);
            for j in 0..400 {
                let f = j as f64;
                let base = if j % 2 == 0 { 0.0 } else { spread };
                p.set_pose(
                    j,
                    Se2::new(
                        base + 0.3 * (f * 0.37).sin(),
                        base + 0.3 * (f * 0.71).cos(),
                        0.0,
                    ),
                );
                p.weight[j] = 1.0 + (f * 0.13).sin();
            }
            let g = CellWeights::new(&p, 0.075);
            assert_eq!(g.is_sparse(), spread > 0.0);
            for j in 0..400 {
                let (got, want) = (
                    g.disc_weight(p.x[j], p.y[j], 0.3),
                    brute_disc_weight(&g, &p, p.x[j], p.y[j], 0.3),
                );
                assert!((got - want).abs() < 1e-9, "{got} vs {want}");
                assert!(got >= p.weight[j] - 1e-12);
            }
        }
    }
}
