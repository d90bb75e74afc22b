//! The joint likelihood of a frame over injective assignments of observations to map objects.
//!
//! GLSOR-3D (Sec. III-A, Eq. 5) marginalizes over every ordered set γ of `N` distinct objects
//! out of `K`. With independent detections the joint likelihood is `Σ_γ Π_n p(z_n | s, γ_n)`
//! (DESIGN.md, GLSOR-3D reading 1), the permanent of the rectangular `N × K` matrix
//! `A[n][k] = p(z_n | s, o_k)`. The paper's printed `Σ_γ Σ_n` is kept as
//! [`Association::LiteralSum`] for comparison.
//!
//! Entries come in as logarithms; each row is scaled by its maximum before exponentiation, and
//! `perm(D·A) = Π dᵢ · perm(A)` restores the scale, so no entry under- or overflows.

use serde::{Deserialize, Serialize};

/// How the marginal over assignments is computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Association {
    /// Exact: [`Association::ColumnSweep`] up to [`MAX_EXACT_ROWS`] observations, then
    /// [`Association::Independent`].
    #[default]
    Auto,
    /// Exact, by depth-first enumeration of injective assignments (cost `O(K^N)`).
    Enumerate,
    /// Exact, by a sweep over the columns with the set of assigned rows as state
    /// (cost `O(K · 2^N · N)`; Ryser-like in the rows, linear in the objects).
    ColumnSweep,
    /// Approximate: `Π_n Σ_k A[n][k]`, which drops exclusivity; exact when the gated candidate
    /// sets of the observations are disjoint.
    Independent,
    /// The paper's literal `Σ_γ Σ_n A[n][γ_n]`, proportional to `Σ_n Σ_k A[n][k]`.
    LiteralSum,
}

/// Above this many observations in one frame, `Auto` falls back to `Independent`.
pub const MAX_EXACT_ROWS: usize = 16;

/// The most observations an explicit [`Association::ColumnSweep`] sweeps (2^24 states).
pub const MAX_SWEEP_ROWS: usize = 24;

/// Log of the joint likelihood of `rows` observations given the `rows × cols` row-major matrix
/// of log-likelihoods `log_a` (`-∞` = impossible or gated out).
///
/// `scratch` is reused between calls to avoid allocation on the per-particle path.
#[must_use]
pub fn log_joint_likelihood(
    log_a: &[f64],
    rows: usize,
    cols: usize,
    method: Association,
    scratch: &mut Vec<f64>,
) -> f64 {
    debug_assert_eq!(log_a.len(), rows * cols);
    if rows == 0 {
        return 0.0;
    }
    if method == Association::LiteralSum {
        return log_sum_exp(log_a);
    }
    let mut log_scale = 0.0;
    scratch.clear();
    scratch.resize(rows * cols, 0.0);
    for r in 0..rows {
        let row = &log_a[r * cols..(r + 1) * cols];
        let m = row.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        if m == f64::NEG_INFINITY {
            return f64::NEG_INFINITY;
        }
        log_scale += m;
        for (dst, &l) in scratch[r * cols..(r + 1) * cols].iter_mut().zip(row) {
            *dst = (l - m).exp();
        }
    }
    let mut dp = Vec::new();
    let perm = joint_likelihood(scratch, rows, cols, method, &mut dp);
    if perm > 0.0 {
        log_scale + perm.ln()
    } else {
        f64::NEG_INFINITY
    }
}

/// The joint likelihood itself, from the `rows × cols` row-major matrix `a` of likelihoods
/// (`0` = impossible), for callers that keep entries in the linear domain.
///
/// The exact methods first split the rows into groups that share no object (connected
/// components of the bipartite graph of non-zero entries): the permanent of a block matrix is
/// the product of its blocks' permanents, so ten observations of ten well-separated objects cost
/// ten row sums instead of a sweep over 2^10 states. `dp` is scratch for the sweep.
#[must_use]
pub fn joint_likelihood(
    a: &[f64],
    rows: usize,
    cols: usize,
    method: Association,
    dp: &mut Vec<f64>,
) -> f64 {
    debug_assert_eq!(a.len(), rows * cols);
    if rows == 0 {
        return 1.0;
    }
    if by_groups(method, rows) {
        return by_components(a, rows, cols, dp);
    }
    match method {
        Association::LiteralSum => a.iter().sum(),
        Association::Enumerate => enumerate(a, rows, cols),
        Association::Independent | Association::ColumnSweep | Association::Auto => {
            independent(a, rows, cols)
        }
    }
}

/// Whether [`joint_likelihood`] takes the exact permanent by connected groups of rows for
/// `rows` observations with `method`. The sweep's state has 2^N entries: beyond
/// [`MAX_SWEEP_ROWS`] even an explicit request falls back to the independent approximation
/// rather than allocate without bound.
pub(crate) fn by_groups(method: Association, rows: usize) -> bool {
    let limit = if method == Association::ColumnSweep {
        MAX_SWEEP_ROWS
    } else {
        MAX_EXACT_ROWS
    };
    matches!(method, Association::ColumnSweep | Association::Auto) && rows <= limit
}

/// Whether the joint likelihood is the product of the row sums, with no matrix to build: with
/// no clutter columns, exactly when no object is gated by two observations (`shared`, asked
/// only if needed), or always for [`Association::Independent`].
pub(crate) fn is_row_product(
    clutter: bool,
    method: Association,
    shared: impl FnOnce() -> bool,
) -> bool {
    !clutter
        && matches!(
            method,
            Association::Auto | Association::ColumnSweep | Association::Independent
        )
        && (method == Association::Independent || !shared())
}

/// The permanent as the product over connected groups of rows (see [`joint_likelihood`]).
fn by_components(a: &[f64], rows: usize, cols: usize, dp: &mut Vec<f64>) -> f64 {
    let col_rows = |c: usize| -> u32 {
        (0..rows).fold(0u32, |m, r| m | (u32::from(a[r * cols + c] > 0.0) << r))
    };
    let mut groups: [u32; MAX_SWEEP_ROWS] = [0; MAX_SWEEP_ROWS];
    let mut n_groups = 0usize;
    let mut covered = 0u32;
    for c in 0..cols {
        let mut merged = col_rows(c);
        if merged == 0 {
            continue;
        }
        covered |= merged;
        let mut g = 0;
        while g < n_groups {
            if groups[g] & merged != 0 {
                merged |= groups[g];
                n_groups -= 1;
                groups[g] = groups[n_groups];
            } else {
                g += 1;
            }
        }
        groups[n_groups] = merged;
        n_groups += 1;
    }
    if covered.count_ones() as usize != rows {
        return 0.0;
    }
    let mut total = 1.0;
    let mut members = [0usize; MAX_SWEEP_ROWS];
    for &g in &groups[..n_groups] {
        let mut n = 0;
        for r in (0..rows).filter(|r| g >> r & 1 == 1) {
            members[n] = r;
            n += 1;
        }
        let row = |r: usize| &a[r * cols..(r + 1) * cols];
        total *= match members[..n] {
            [r] => row(r).iter().sum::<f64>(),
            [r, s] => two_rows(row(r), row(s)),
            _ => column_sweep(a, cols, &members[..n], dp),
        };
    }
    total
}

/// `Σ_{k≠l} x_k y_l`, as `Σ_k x_k (Σ_{l<k} y_l + Σ_{l>k} y_l)` in a forward and a backward
/// pass, never as `Σx·Σy − Σ x_k y_k` (which cancels when both rows fit one object).
pub(crate) fn two_rows(x: &[f64], y: &[f64]) -> f64 {
    let (mut before, mut after) = (0.0, 0.0);
    let mut total = 0.0;
    for (p, q) in x.iter().zip(y) {
        total += p * before;
        before += q;
    }
    for (p, q) in x.iter().zip(y).rev() {
        total += p * after;
        after += q;
    }
    total
}

fn log_sum_exp(v: &[f64]) -> f64 {
    let m = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if m == f64::NEG_INFINITY {
        return m;
    }
    m + v.iter().map(|l| (l - m).exp()).sum::<f64>().ln()
}

fn independent(a: &[f64], rows: usize, cols: usize) -> f64 {
    (0..rows)
        .map(|r| a[r * cols..(r + 1) * cols].iter().sum::<f64>())
        .product()
}

fn enumerate(a: &[f64], rows: usize, cols: usize) -> f64 {
    fn go(a: &[f64], row: usize, rows: usize, cols: usize, used: &mut Vec<bool>) -> f64 {
        if row == rows {
            return 1.0;
        }
        let mut total = 0.0;
        for c in 0..cols {
            let v = a[row * cols + c];
            if !used[c] && v > 0.0 {
                used[c] = true;
                total += v * go(a, row + 1, rows, cols, used);
                used[c] = false;
            }
        }
        total
    }
    go(a, 0, rows, cols, &mut vec![false; cols])
}

/// `dp[S]` = the sum over injective assignments of the rows in `S` (a subset of `members`) to
/// the columns seen so far. Masks are visited in decreasing order, so each column is used at
/// most once per assignment.
pub(crate) fn column_sweep(a: &[f64], cols: usize, members: &[usize], dp: &mut Vec<f64>) -> f64 {
    let full = (1usize << members.len()) - 1;
    dp.clear();
    dp.resize(full + 1, 0.0);
    dp[0] = 1.0;
    for c in 0..cols {
        if members.iter().all(|&r| a[r * cols + c] == 0.0) {
            continue;
        }
        for mask in (0..full).rev() {
            let base = dp[mask];
            if base == 0.0 {
                continue;
            }
            for (i, &r) in members.iter().enumerate() {
                let bit = 1 << i;
                if mask & bit == 0 {
                    dp[mask | bit] += base * a[r * cols + c];
                }
            }
        }
    }
    dp[full]
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Brute force over all injective maps rows → cols, straight from the definition.
    fn brute(a: &[f64], rows: usize, cols: usize) -> f64 {
        let mut total = 0.0;
        let mut idx = vec![0usize; rows];
        'outer: loop {
            let distinct = (0..rows).all(|i| (0..i).all(|j| idx[i] != idx[j]));
            if distinct {
                total += (0..rows).map(|r| a[r * cols + idx[r]]).product::<f64>();
            }
            for r in 0..rows {
                idx[r] += 1;
                if idx[r] < cols {
                    continue 'outer;
                }
                idx[r] = 0;
            }
            break;
        }
        total
    }

    fn matrix() -> impl Strategy<Value = (usize, usize, Vec<f64>)> {
        (1usize..=4, 0usize..=3).prop_flat_map(|(rows, extra)| {
            let cols = rows + extra;
            (
                Just(rows),
                Just(cols),
                proptest::collection::vec(prop_oneof![Just(0.0), 0.01..1.0f64], rows * cols),
            )
        })
    }

    proptest! {
        #[test]
        fn exact_methods_equal_brute_force((rows, cols, a) in matrix()) {
            let want = brute(&a, rows, cols);
            let log_a: Vec<f64> = a.iter().map(|v| v.ln()).collect();
            let mut s = Vec::new();
            for m in [Association::Enumerate, Association::ColumnSweep, Association::Auto] {
                let got = log_joint_likelihood(&log_a, rows, cols, m, &mut s).exp();
                prop_assert!((got - want).abs() <= 1e-9 * want.max(1e-300), "{m:?}: {got} vs {want}");
            }
        }

        #[test]
        fn scaling_rows_in_log_space_is_exact((rows, cols, a) in matrix(), shift in -800.0..800.0f64) {
            let log_a: Vec<f64> = a.iter().map(|v| v.ln()).collect();
            let shifted: Vec<f64> = log_a.iter().map(|l| l + shift).collect();
            let mut s = Vec::new();
            let base = log_joint_likelihood(&log_a, rows, cols, Association::ColumnSweep, &mut s);
            let moved = log_joint_likelihood(&shifted, rows, cols, Association::ColumnSweep, &mut s);
            if base.is_finite() {
                prop_assert!((moved - base - shift * rows as f64).abs() < 1e-6);
            } else {
                prop_assert!(moved == f64::NEG_INFINITY);
            }
        }
    }

    #[test]
    fn exclusivity_matters_where_two_observations_fit_one_object() {
        // Both observations fit object 0 well, object 1 poorly: the permanent counts only the
        // two assignments that use both objects.
        let a = [1.0, 0.01, 1.0, 0.01];
        let log_a: Vec<f64> = a.iter().map(|v: &f64| v.ln()).collect();
        let mut s = Vec::new();
        let exact = log_joint_likelihood(&log_a, 2, 2, Association::ColumnSweep, &mut s).exp();
        let indep = log_joint_likelihood(&log_a, 2, 2, Association::Independent, &mut s).exp();
        assert!((exact - 0.02).abs() < 1e-12);
        assert!((indep - 1.0201).abs() < 1e-12);
        let literal = log_joint_likelihood(&log_a, 2, 2, Association::LiteralSum, &mut s).exp();
        assert!((literal - 2.02).abs() < 1e-12);
    }

    #[test]
    fn more_observations_than_objects_is_impossible() {
        let log_a = [0.0, 0.0];
        let mut s = Vec::new();
        assert_eq!(
            log_joint_likelihood(&log_a, 2, 1, Association::ColumnSweep, &mut s),
            f64::NEG_INFINITY
        );
        assert_eq!(
            log_joint_likelihood(&log_a, 2, 1, Association::Enumerate, &mut s),
            f64::NEG_INFINITY
        );
    }
}
