//! ρ, the distance between two PVHK descriptors (Sec. IV-B of GLSOR-3D): the Modified
//! Hausdorff distance between the curves `η = {(i/L, d_i)}`.
//!
//! The printed formula is garbled (DESIGN.md, reading 6). The default is Dubuisson–Jain:
//! `H(η, η') = max(h(η, η'), h(η', η))`, `h(A, B) = (1/|A|) Σ_{a∈A} min_{b∈B} ‖a − b‖` (Euclidean,
//! not squared); the "min of the two directed means" is an option.
//!
//! **Axes.** The abscissa `i/L` spans (0, 1]; the ordinate is the normalised descriptor, in
//! [0, 1] for both normalisations of [`crate::Normalisation`], so both axes have unit range and
//! neither dominates. `value_scale` multiplies the ordinate when one wants to weight them
//! differently. With `cyclic`, abscissae are compared on the circle (`|Δx|` wraps at 1), since
//! a boundary is a closed loop; the paper compares open curves, the default.
//!
//! **Band search.** Since `(i/L, d_i)` and `(i/L, d'_i)` share an abscissa, `min_b ‖a − b‖ ≤
//! |d_i − d'_i|`, and no `b_j` with `|i − j|/L` beyond the best distance so far can be nearer:
//! the search grows outwards from `j = i` and stops there. It is exact, and O(L·w) for
//! curves whose typical gap spans w samples, instead of O(L²).

use crate::Pvhk;
use serde::{Deserialize, Serialize};

/// Which combination of the two directed means.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MhdVariant {
    /// Dubuisson–Jain: the larger directed mean (a metric-like, symmetric distance).
    #[default]
    MaxOfMeans,
    /// The smaller directed mean (more tolerant of partial matches).
    MinOfMeans,
}

/// Parameters of ρ.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct DistanceConfig {
    /// The MHD variant.
    pub variant: MhdVariant,
    /// Weight of the ordinate (descriptor value) against the abscissa (i/L).
    pub value_scale: f64,
    /// Compare abscissae on the circle.
    pub cyclic: bool,
}

impl Default for DistanceConfig {
    fn default() -> Self {
        Self {
            variant: MhdVariant::MaxOfMeans,
            value_scale: 1.0,
            cyclic: false,
        }
    }
}

/// The directed mean `h(a, b)` of the module docs, giving up (returning a value ≥ `cutoff`)
/// as soon as the partial sum proves that the mean exceeds `cutoff`.
#[must_use]
pub fn directed_mean(a: &[f64], b: &[f64], cfg: &DistanceConfig, cutoff: f64) -> f64 {
    let l = a.len().min(b.len());
    if l == 0 {
        return 0.0;
    }
    let dx = 1.0 / l as f64;
    let ys = cfg.value_scale;
    let limit = cutoff * l as f64;
    let mut sum = 0.0;
    for i in 0..l {
        let ai = a[i] * ys;
        let mut best2 = (ai - b[i] * ys).powi(2);
        let mut k = 1;
        let reach = if cfg.cyclic { l / 2 } else { l - 1 };
        while k <= reach && (k as f64 * dx).powi(2) < best2 {
            let gx2 = (k as f64 * dx).powi(2);
            for j in neighbours(i, k, l, cfg.cyclic).into_iter().flatten() {
                best2 = best2.min(gx2 + (ai - b[j] * ys).powi(2));
            }
            k += 1;
        }
        sum += best2.sqrt();
        if sum > limit {
            return sum / l as f64;
        }
    }
    sum / l as f64
}

fn neighbours(i: usize, k: usize, l: usize, cyclic: bool) -> [Option<usize>; 2] {
    if cyclic {
        [Some((i + k) % l), Some((i + l - k) % l)]
    } else {
        [(i + k < l).then_some(i + k), i.checked_sub(k)]
    }
}

/// Both directed means `(h(a, b), h(b, a))` in one sweep over the diagonals of the distance
/// matrix: cell `(i, j)` updates the nearest-neighbour distance of row i (a point of `a`) and
/// of column j (a point of `b`) at once. Diagonal `k` lies at abscissa gap `k/L`, so the sweep
/// stops, exactly, once `(k/L)²` exceeds every row's and column's best; the inner loops run over
/// contiguous slices and vectorise.
#[must_use]
pub fn directed_means(a: &[f64], b: &[f64], cfg: &DistanceConfig) -> (f64, f64) {
    directed_means_with(a, b, cfg, &mut MhdScratch::default())
}

/// The per-row and per-column nearest distances of [`directed_means`], kept between calls so
/// that a library scan allocates once, not twice per stored view.
#[derive(Debug, Clone, Default)]
pub struct MhdScratch {
    row: Vec<f64>,
    col: Vec<f64>,
}

/// [`directed_means`] with caller-owned scratch.
#[must_use]
pub fn directed_means_with(
    a: &[f64],
    b: &[f64],
    cfg: &DistanceConfig,
    scratch: &mut MhdScratch,
) -> (f64, f64) {
    let l = a.len().min(b.len());
    if l == 0 {
        return (0.0, 0.0);
    }
    let (a, b) = (&a[..l], &b[..l]);
    let ys2 = cfg.value_scale * cfg.value_scale;
    let dx = 1.0 / l as f64;
    let MhdScratch { row, col } = scratch;
    row.clear();
    row.extend(a.iter().zip(b).map(|(x, y)| ys2 * (x - y) * (x - y)));
    col.clear();
    col.extend_from_slice(row);
    let (row, col) = (&mut row[..], &mut col[..]);
    let reach = if cfg.cyclic { l / 2 } else { l - 1 };
    for k in 1..=reach {
        let g = (k as f64 * dx).powi(2);
        // Rows and columns whose best is below the gap are final. When only a few remain
        // (an outlier point far from the other curve) the vector sweep would mostly redo settled
        // cells: finish those few one by one.
        // Counting costs about one diagonal: do it every third.
        if k % 3 == 1 {
            let active: usize = row
                .iter()
                .chain(col.iter())
                .map(|&r| usize::from(r > g))
                .sum();
            if active == 0 {
                break;
            }
            if active <= FEW_ACTIVE {
                finish_rows(a, b, ys2, dx, k, reach, cfg.cyclic, row);
                finish_rows(b, a, ys2, dx, k, reach, cfg.cyclic, col);
                break;
            }
        }
        // Cells (i, i + k) and (i + k, i), then in cyclic mode the wrapped parts of both diagonals.
        sweep(&a[..l - k], &b[k..], g, ys2, row, 0, col, k);
        sweep(&a[k..], &b[..l - k], g, ys2, row, k, col, 0);
        if cfg.cyclic {
            sweep(&a[l - k..], &b[..k], g, ys2, row, l - k, col, 0);
            sweep(&a[..k], &b[l - k..], g, ys2, row, 0, col, l - k);
        }
    }
    let mean = |v: &[f64]| v.iter().map(|x| x.sqrt()).sum::<f64>() / l as f64;
    (mean(row), mean(col))
}

/// Below this many unsettled rows + columns the sweep hands over to per-point searches.
const FEW_ACTIVE: usize = 12;

/// Per-point band search from diagonal `k0` on, for the rows of `best` still above the gap.
#[allow(clippy::too_many_arguments)]
fn finish_rows(
    a: &[f64],
    b: &[f64],
    ys2: f64,
    dx: f64,
    k0: usize,
    reach: usize,
    cyclic: bool,
    best: &mut [f64],
) {
    let l = a.len();
    for i in 0..l {
        let mut k = k0;
        while k <= reach && (k as f64 * dx).powi(2) < best[i] {
            let g = (k as f64 * dx).powi(2);
            let (up, down) = if cyclic {
                (Some((i + k) % l), Some((i + l - k) % l))
            } else {
                ((i + k < l).then_some(i + k), i.checked_sub(k))
            };
            for j in [up, down].into_iter().flatten() {
                let d = g + ys2 * (a[i] - b[j]) * (a[i] - b[j]);
                if d < best[i] {
                    best[i] = d;
                }
            }
            k += 1;
        }
    }
}

/// One diagonal segment: `a[t]` against `b[t]` at squared abscissa gap `g`. Written with
/// zipped slices and `<` selects (x86 `minpd` semantics) so that it vectorises.
#[allow(clippy::too_many_arguments)]
#[inline]
fn sweep(
    a: &[f64],
    b: &[f64],
    g: f64,
    ys2: f64,
    row: &mut [f64],
    r0: usize,
    col: &mut [f64],
    c0: usize,
) {
    let n = a.len();
    let (row, col) = (&mut row[r0..r0 + n], &mut col[c0..c0 + n]);
    for (((x, y), r), c) in a.iter().zip(b).zip(row.iter_mut()).zip(col.iter_mut()) {
        let d = g + ys2 * (x - y) * (x - y);
        *r = if d < *r { d } else { *r };
        *c = if d < *c { d } else { *c };
    }
}

/// ρ(a, b) on raw value slices, exact below `cutoff` (a value ≥ `cutoff` means "at least
/// cutoff"). With an infinite cutoff both directed means come from one diagonal sweep.
#[must_use]
pub fn mhd_values(a: &[f64], b: &[f64], cfg: &DistanceConfig, cutoff: f64) -> f64 {
    mhd_values_with(a, b, cfg, cutoff, &mut MhdScratch::default())
}

/// [`mhd_values`] with caller-owned scratch (for scans over many descriptors).
#[must_use]
pub fn mhd_values_with(
    a: &[f64],
    b: &[f64],
    cfg: &DistanceConfig,
    cutoff: f64,
    scratch: &mut MhdScratch,
) -> f64 {
    if cutoff == f64::INFINITY {
        let (ab, ba) = directed_means_with(a, b, cfg, scratch);
        return match cfg.variant {
            MhdVariant::MaxOfMeans => ab.max(ba),
            MhdVariant::MinOfMeans => ab.min(ba),
        };
    }
    match cfg.variant {
        MhdVariant::MaxOfMeans => {
            let ab = directed_mean(a, b, cfg, cutoff);
            if ab >= cutoff {
                return ab;
            }
            ab.max(directed_mean(b, a, cfg, cutoff))
        }
        MhdVariant::MinOfMeans => {
            let ab = directed_mean(a, b, cfg, cutoff);
            ab.min(directed_mean(b, a, cfg, ab.min(cutoff)))
        }
    }
}

/// ρ(d, d′) = H(η, η′), the distance of Eq. 7 of GLSOR-3D.
#[must_use]
pub fn rho(a: &Pvhk, b: &Pvhk, cfg: &DistanceConfig) -> f64 {
    mhd_values(&a.values, &b.values, cfg, f64::INFINITY)
}
