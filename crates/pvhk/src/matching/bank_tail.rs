//! The finish of the library scan ([`crate::bank_scan`]): once most points of a block have
//! settled, the band search goes on over the open points only, diagonal by diagonal, with the
//! cells of the pairwise path.

use crate::lane_ops::{LaneOps, Lanes};

/// The cell of point `i` and partner `j` (a row or a column): a struct, not a closure, since
/// a closure would be compiled, and called, outside the AVX2 context.
#[derive(Clone, Copy)]
struct Cell<'a, O> {
    ops: O,
    g: f64,
    ys2: f64,
    a: &'a [f64],
    b: &'a [Lanes],
    i: usize,
    rows: bool,
}

impl<O: LaneOps> Cell<'_, O> {
    #[inline(always)]
    fn at(self, j: usize) -> Lanes {
        if self.rows {
            self.ops.cells(self.g, self.ys2, self.a[self.i], self.b[j])
        } else {
            self.ops.cells(self.g, self.ys2, self.a[j], self.b[self.i])
        }
    }
}

/// Where the point-by-point finish starts and how far it may go.
pub(crate) struct Tail<'a> {
    pub(crate) ys2: f64,
    /// `(k·Δx)²` for every diagonal k.
    pub(crate) gaps: &'a [f64],
    pub(crate) k0: usize,
    pub(crate) reach: usize,
    pub(crate) cyclic: bool,
}

/// The band search from diagonal `k0` on, for the points still open in some lane: rows
/// (points of `a`, partners in `b`) or columns (points of `b`, partners in `a`). A cell's
/// difference is `a − b` either way, as in the dense sweep (its square has the same bits as the
/// pairwise finish's `b − a`). Diagonal by diagonal over a shrinking list of open points: the
/// points are independent, so their cells overlap in the pipeline (point by point, each
/// point's running minimum is one long dependency chain; that measured 10 % slower).
#[inline(always)]
pub(crate) fn sparse_tail<O: LaneOps>(
    ops: O,
    a: &[f64],
    b: &[Lanes],
    tail: &Tail<'_>,
    best: &mut [Lanes],
    open: &mut Vec<usize>,
    rows: bool,
) {
    let l = a.len();
    open.clear();
    open.extend(0..l);
    for k in tail.k0..=tail.reach {
        let g = tail.gaps[k];
        // Compaction by hand: `retain`'s closure would not be inlined into the AVX2 context.
        let mut kept = 0;
        for n in 0..open.len() {
            let i = open[n];
            let mut r = best[i];
            if !ops.any_above(r, g) {
                continue;
            }
            open[kept] = i;
            kept += 1;
            let cell = Cell {
                ops,
                g,
                ys2: tail.ys2,
                a,
                b,
                i,
                rows,
            };
            if tail.cyclic {
                // k ≤ L/2 < L, so one subtraction wraps.
                let (up, down) = (i + k, i + l - k);
                r = ops.min(r, cell.at(if up >= l { up - l } else { up }));
                r = ops.min(r, cell.at(if down >= l { down - l } else { down }));
            } else {
                if i + k < l {
                    r = ops.min(r, cell.at(i + k));
                }
                if i >= k {
                    r = ops.min(r, cell.at(i - k));
                }
            }
            best[i] = r;
        }
        open.truncate(kept);
        if kept == 0 {
            break;
        }
    }
}
