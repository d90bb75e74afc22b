//! The library scan of the soft classifier: ρ of one query against many stored descriptors,
//! [`LANES`] stored views at a time, **bit for bit** equal to [`crate::distance::mhd_values`].
//!
//! Stored descriptors are interleaved (structure of arrays): sample i of the views of one block
//! sits in one `[f64; LANES]`, so that the diagonal sweep of [`crate::distance::directed_means`]
//! runs over all views of a block with full-width vector instructions and no remainder loops;
//! the query's sample is a broadcast scalar. Neighbouring stored views (one block) have similar
//! curves, so they settle at similar diagonals and share their control flow. The sweep is dense
//! while many rows and columns are open (one cell serves its row and its column), then goes on
//! over the open points only, diagonal by diagonal, until every lane of every point is settled:
//! the exact stopping criterion of the pairwise sweep, taken over the lanes.
//!
//! On the 5 classes × 360 views library of the benches: 1.81 ms against 3.92 ms for the pairwise
//! path (criterion medians, `cargo bench -p objloc-pvhk --bench pvhk -- library`, machine loaded,
//! 1-minute load 2.7 on 2 cores). Measured while tuning: 8 lanes beat 4 (2.3 ms best of 200) and
//! equalled 16; leaving the dense sweep at 6/16 of the points open beat 1/16 … 16/16
//! (2.1 … 3.2 ms); explicit AVX2 instead of auto-vectorised arrays, 3.8 → 2.4 ms.
//!
//! **Why the figures are identical.** Every cell is computed by the same expression,
//! `g + ys2·(a_i − b_j)·(a_i − b_j)` with `g = (k·Δx)²`; a minimum over a set of cells does not
//! depend on the order in which they are visited, and visiting cells beyond the stopping diagonal
//! changes no minimum (they are ≥ g ≥ the best). The means add the same square roots in the
//! same order. The lane arithmetic ([`crate::lane_ops`]) is explicit AVX2 where the CPU has it
//! and portable Rust elsewhere, the same IEEE operations in the same order (no FMA).

use crate::bank_tail::{Tail, sparse_tail};
use crate::distance::{DistanceConfig, MhdVariant};
pub use crate::lane_ops::{LANES, Lanes};
use crate::lane_ops::{LaneOps, Portable, UnitScale};
use faer::traits::pulp::{Simd, WithSimd};

/// Descriptors of length `len` interleaved in blocks of [`LANES`]; the last block is padded
/// with copies of its last descriptor (their ρ are computed and dropped).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct InterleavedBank {
    len: usize,
    count: usize,
    samples: Vec<Lanes>,
}

/// Per-row and per-column bests of one block, kept between blocks.
#[derive(Debug, Clone, Default)]
struct BlockScratch {
    row: Vec<Lanes>,
    col: Vec<Lanes>,
    /// `(k·Δx)²` per diagonal k, the pairwise path's expression.
    gaps: Vec<f64>,
    /// The points still open in the finish.
    open: Vec<usize>,
}

impl InterleavedBank {
    /// An empty bank of descriptors of length `len`.
    #[must_use]
    pub fn new(len: usize) -> Self {
        Self {
            len,
            count: 0,
            samples: Vec::new(),
        }
    }

    /// Appends a descriptor of length `len` (the caller checks the length).
    pub fn push(&mut self, values: &[f64]) {
        debug_assert_eq!(values.len(), self.len);
        let lane = self.count % LANES;
        if lane == 0 {
            self.samples.extend(values.iter().map(|&v| [v; LANES]));
        } else {
            let start = self.samples.len() - self.len;
            for (s, &v) in self.samples[start..].iter_mut().zip(values) {
                s[lane..].fill(v);
            }
        }
        self.count += 1;
    }

    /// Number of stored descriptors.
    #[must_use]
    pub fn count(&self) -> usize {
        self.count
    }

    /// ρ(query, stored k) for every k, appended to `out`; `query` has length `len`.
    pub fn distances(&self, query: &[f64], cfg: &DistanceConfig, out: &mut Vec<f64>) {
        #[cfg(target_arch = "x86_64")]
        if let Some(simd) = faer::traits::pulp::x86::V3::try_new() {
            return Simd::vectorize(
                simd,
                Scan {
                    ops: crate::lane_ops::Avx2(simd),
                    bank: self,
                    query,
                    cfg,
                    out,
                },
            );
        }
        self.distances_portable(query, cfg, out);
    }

    /// [`Self::distances`] with the portable lane arithmetic whatever the CPU (the fallback,
    /// kept callable so that tests compare it with the AVX2 path).
    pub fn distances_portable(&self, query: &[f64], cfg: &DistanceConfig, out: &mut Vec<f64>) {
        Scan {
            ops: Portable,
            bank: self,
            query,
            cfg,
            out,
        }
        .run();
    }
}

/// One scan, as pulp's unit of dispatch: [`WithSimd::with_simd`] is inlined into a function
/// compiled with AVX2 enabled, and so is every `#[inline(always)]` kernel below it.
struct Scan<'a, O> {
    ops: O,
    bank: &'a InterleavedBank,
    query: &'a [f64],
    cfg: &'a DistanceConfig,
    out: &'a mut Vec<f64>,
}

impl<O: LaneOps> WithSimd for Scan<'_, O> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: Simd>(self, _simd: S) {
        self.run();
    }
}

impl<O: LaneOps> Scan<'_, O> {
    #[inline(always)]
    fn run(self) {
        let Self {
            ops,
            bank,
            query,
            cfg,
            out,
        } = self;
        let l = bank.len;
        if l == 0 {
            out.extend(std::iter::repeat_n(0.0, bank.count));
            return;
        }
        // The default value scale 1 skips a multiplication per cell (exactly: ys2 = 1).
        if cfg.value_scale * cfg.value_scale == 1.0 {
            scan_blocks(UnitScale(ops), bank, query, cfg, out);
        } else {
            scan_blocks(ops, bank, query, cfg, out);
        }
    }
}

/// ρ of `query` against every block of `bank`, appended to `out`.
#[inline(always)]
fn scan_blocks<O: LaneOps>(
    ops: O,
    bank: &InterleavedBank,
    query: &[f64],
    cfg: &DistanceConfig,
    out: &mut Vec<f64>,
) {
    let l = bank.len;
    let mut scratch = BlockScratch::default();
    for (b, block) in bank.samples.chunks_exact(l).enumerate() {
        let (ab, ba) = block_means(ops, query, block, cfg, &mut scratch);
        let n = (bank.count - b * LANES).min(LANES);
        for t in 0..n {
            out.push(match cfg.variant {
                MhdVariant::MaxOfMeans => ab[t].max(ba[t]),
                MhdVariant::MinOfMeans => ab[t].min(ba[t]),
            });
        }
    }
}

/// Both directed means of `a` against each lane of `b`: the diagonal sweep of
/// [`crate::distance::directed_means`], one lane per stored view. Dense while most rows and
/// columns are unsettled (a cell serves its row and its column at once), then point by point
/// over the unsettled ones only ([`sparse_tail`]).
#[inline(always)]
fn block_means<O: LaneOps>(
    ops: O,
    a: &[f64],
    b: &[Lanes],
    cfg: &DistanceConfig,
    scratch: &mut BlockScratch,
) -> (Lanes, Lanes) {
    let l = a.len();
    let ys2 = cfg.value_scale * cfg.value_scale;
    let dx = 1.0 / l as f64;
    let BlockScratch {
        row,
        col,
        gaps,
        open,
    } = scratch;
    if gaps.len() != l {
        gaps.clear();
        gaps.extend((0..l).map(|k| (k as f64 * dx).powi(2)));
    }
    row.clear();
    // Diagonal 0: `ys2·(x − y)²`, which is `0 + ys2·(x − y)²` bit for bit (no −0 arises).
    // (Loops rather than iterator closures throughout: closures are not inlined into the AVX2
    // context.)
    for s in 0..l {
        row.push(ops.cells(0.0, ys2, a[s], b[s]));
    }
    col.clear();
    col.extend_from_slice(row);
    let (row, col) = (&mut row[..], &mut col[..]);
    let reach = if cfg.cyclic { l / 2 } else { l - 1 };
    let mut k = 1;
    while k <= reach {
        let g = gaps[k];
        // Counting costs about one diagonal: do it every other one, from the diagonal where
        // enough points usually settled for it to pay (1 and 3 kept the dense sweep anyway).
        if k % 2 == 1
            && k >= FIRST_COUNT
            && count_open(ops, row, g) + count_open(ops, col, g) <= l * DENSE_SHARE / 8
        {
            break;
        }
        let d = Diagonal { ops, g, ys2 };
        d.sweep(&a[..l - k], &b[k..], row, 0, col, k);
        d.sweep(&a[k..], &b[..l - k], row, k, col, 0);
        if cfg.cyclic {
            d.sweep(&a[l - k..], &b[..k], row, l - k, col, 0);
            d.sweep(&a[..k], &b[l - k..], row, 0, col, l - k);
        }
        k += 1;
    }
    if k <= reach {
        let tail = Tail {
            ys2,
            gaps,
            k0: k,
            reach,
            cyclic: cfg.cyclic,
        };
        sparse_tail(ops, a, b, &tail, row, open, true);
        sparse_tail(ops, a, b, &tail, col, open, false);
    }
    (lane_means(ops, row), lane_means(ops, col))
}

/// The dense sweep stops once at most `DENSE_SHARE / 8` of the 2L rows and columns are open.
const DENSE_SHARE: usize = 6;

/// The first diagonal at which the open points are counted.
const FIRST_COUNT: usize = 5;

/// `(1/L) Σ_i √best_i` per lane, summed in the order of the pairwise path.
#[inline(always)]
fn lane_means<O: LaneOps>(ops: O, best: &[Lanes]) -> Lanes {
    let mut s = [0.0; LANES];
    for &r in best {
        s = ops.add_sqrt(s, r);
    }
    let l = best.len() as f64;
    for x in &mut s {
        *x /= l;
    }
    s
}

/// How many samples have a lane above `g` (still open).
#[inline(always)]
fn count_open<O: LaneOps>(ops: O, best: &[Lanes], g: f64) -> usize {
    let mut n = 0;
    for &r in best {
        n += usize::from(ops.any_above(r, g));
    }
    n
}

/// The cells of one diagonal `k`: squared abscissa gap `g = (k·Δx)²`.
#[derive(Clone, Copy)]
struct Diagonal<O> {
    ops: O,
    g: f64,
    ys2: f64,
}

impl<O: LaneOps> Diagonal<O> {
    /// One segment: `a[s]` against lanes `b[s]`, updating rows from `r0` and columns from `c0`.
    #[inline(always)]
    fn sweep(
        self,
        a: &[f64],
        b: &[Lanes],
        row: &mut [Lanes],
        r0: usize,
        col: &mut [Lanes],
        c0: usize,
    ) {
        let n = a.len();
        let (row, col) = (&mut row[r0..r0 + n], &mut col[c0..c0 + n]);
        for s in 0..n {
            let d = self.ops.cells(self.g, self.ys2, a[s], b[s]);
            row[s] = self.ops.min(row[s], d);
            col[s] = self.ops.min(col[s], d);
        }
    }
}
