//! The joint likelihood of Eq. 5 (read as a permanent, [`crate::assignment_permanent`]) for
//! the particles of a block, planned once per hit pattern.
//!
//! Which candidate slots a particle's observations gate, and which of those entries are
//! positive, decide everything but the numbers: whether the permanent is a product of row sums,
//! how the rows split into groups that share no object, the columns' order. Particles of one
//! block nearly all share a pattern, so the structure is worked out once per pattern
//! ([`Plan::new`], the per-particle path's decisions in its order) and each particle only
//! evaluates it ([`Plan::evaluate`]). Entries left out of a plan are exact zeros, whose terms
//! the per-particle path adds as `+0`, so the result is the per-particle path's bits.

use crate::assignment_permanent::{Association, MAX_SWEEP_ROWS, by_groups, is_row_product};
use crate::assignment_permanent::{column_sweep, joint_likelihood, two_rows};

/// Row indices `0, 1, …` of a group's own matrix.
const ROWS: [usize; MAX_SWEEP_ROWS] = {
    let mut r = [0; MAX_SWEEP_ROWS];
    let mut i = 0;
    while i < MAX_SWEEP_ROWS {
        r[i] = i;
        i += 1;
    }
    r
};

/// Where a matrix entry comes from.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Source {
    /// Candidate slot `s` of the block ([`crate::block_gating::BlockGate::entry`]).
    Slot(usize),
    /// The clutter column of observation `n`.
    Clutter(usize),
}

/// The computation for one hit pattern.
#[derive(Debug, Clone)]
pub(crate) enum Plan {
    /// An observation no object explains, or a row no positive entry covers: zero.
    Zero,
    /// `Π_n Σ_k`: the gated slots row by row; `ends[n]` closes row `n`.
    Product { slots: Vec<usize>, ends: Vec<usize> },
    /// The exact permanent by connected groups of rows, in the order the sweep leaves them.
    Groups(Vec<Group>),
    /// Any other association method: the dense `rows × cols` matrix.
    Dense {
        rows: usize,
        cols: usize,
        cells: Vec<(Source, usize)>,
    },
}

/// One connected group of rows.
#[derive(Debug, Clone)]
pub(crate) enum Group {
    /// One row: its positive entries in column order.
    Sum(Vec<Source>),
    /// Two rows: the columns where either has a positive entry.
    Pair(Vec<(Option<Source>, Option<Source>)>),
    /// Three rows or more: their `members × cols` matrix.
    Sweep {
        members: usize,
        cols: usize,
        cells: Vec<(Source, usize)>,
    },
}

/// What a plan needs to know about the frame.
pub(crate) struct Frame<'a> {
    /// Observations.
    pub(crate) rows: usize,
    /// `(n, k)` of every slot.
    pub(crate) slots: &'a [(usize, usize)],
    /// The scaled clutter entry of each row, empty without the clutter model.
    pub(crate) clutter: &'a [f64],
    /// The association method.
    pub(crate) association: Association,
}

impl Plan {
    /// The plan for the slots in `gated` (bit `s`), of which those in `positive` have a
    /// positive entry.
    pub(crate) fn new(f: &Frame<'_>, gated: u64, positive: u64) -> Plan {
        let hit = |s: usize| gated >> s & 1 == 1;
        let rows_hit =
            (0..f.rows).filter(|&n| (0..f.slots.len()).any(|s| f.slots[s].0 == n && hit(s)));
        let explained = rows_hit.count();
        if f.clutter.is_empty() && explained < f.rows {
            return Plan::Zero;
        }
        let shared = || {
            (0..f.slots.len()).filter(|&s| hit(s)).any(|s| {
                (s + 1..f.slots.len())
                    .any(|t| hit(t) && f.slots[t].1 == f.slots[s].1 && f.slots[t].0 != f.slots[s].0)
            })
        };
        if is_row_product(!f.clutter.is_empty(), f.association, shared) {
            let mut slots = Vec::new();
            let mut ends = Vec::with_capacity(f.rows);
            for n in 0..f.rows {
                slots.extend((0..f.slots.len()).filter(|&s| f.slots[s].0 == n && hit(s)));
                ends.push(slots.len());
            }
            return Plan::Product { slots, ends };
        }
        // The matrix of the per-particle path: objects by first appearance, then clutter.
        let mut objects: Vec<usize> = Vec::new();
        let mut cells = Vec::new();
        for (s, &(_, k)) in f.slots.iter().enumerate().filter(|&(s, _)| hit(s)) {
            if !objects.contains(&k) {
                objects.push(k);
            }
            cells.push((s, objects.iter().position(|&q| q == k).unwrap_or(0)));
        }
        let cols = objects.len() + f.clutter.len();
        let mut matrix: Vec<Option<(Source, bool)>> = vec![None; f.rows * cols];
        for &(s, c) in &cells {
            matrix[f.slots[s].0 * cols + c] = Some((Source::Slot(s), positive >> s & 1 == 1));
        }
        for (n, &v) in f.clutter.iter().enumerate() {
            matrix[n * cols + objects.len() + n] = Some((Source::Clutter(n), v > 0.0));
        }
        if !by_groups(f.association, f.rows) {
            let cells = (0..f.rows * cols)
                .filter_map(|i| matrix[i].map(|(src, _)| (src, i)))
                .collect();
            return Plan::Dense {
                rows: f.rows,
                cols,
                cells,
            };
        }
        groups(&matrix, f.rows, cols)
    }

    /// The joint likelihood of a particle whose entries `value` gives.
    pub(crate) fn evaluate(
        &self,
        value: impl Fn(Source) -> f64,
        association: Association,
        scratch: &mut Vec<f64>,
        dp: &mut Vec<f64>,
    ) -> f64 {
        match self {
            Plan::Zero => 0.0,
            Plan::Product { slots, ends } => {
                let (mut product, mut start) = (1.0, 0);
                for &end in ends {
                    let row_sum = slots[start..end]
                        .iter()
                        .fold(0.0, |t, &s| t + value(Source::Slot(s)));
                    product *= row_sum;
                    start = end;
                }
                product
            }
            Plan::Groups(groups) => groups.iter().fold(1.0, |total, g| {
                total
                    * match g {
                        Group::Sum(sources) => sources.iter().map(|&s| value(s)).sum::<f64>(),
                        Group::Pair(columns) => {
                            // Row x, then row y, over the columns either has an entry in.
                            scratch.clear();
                            scratch.extend(columns.iter().map(|&(x, _)| x.map_or(0.0, &value)));
                            scratch.extend(columns.iter().map(|&(_, y)| y.map_or(0.0, &value)));
                            let (x, y) = scratch.split_at(columns.len());
                            two_rows(x, y)
                        }
                        Group::Sweep {
                            members,
                            cols,
                            cells,
                        } => {
                            fill(scratch, members * cols, cells, &value);
                            column_sweep(scratch, *cols, &ROWS[..*members], dp)
                        }
                    }
            }),
            Plan::Dense { rows, cols, cells } => {
                fill(scratch, rows * cols, cells, &value);
                joint_likelihood(scratch, *rows, *cols, association, dp)
            }
        }
    }
}

/// `scratch`: `len` zeros with `cells`' values at their indices.
fn fill(
    scratch: &mut Vec<f64>,
    len: usize,
    cells: &[(Source, usize)],
    value: impl Fn(Source) -> f64,
) {
    scratch.clear();
    scratch.resize(len, 0.0);
    for &(src, i) in cells {
        scratch[i] = value(src);
    }
}

/// The groups of `by_components` in [`crate::assignment_permanent`], from the matrix's
/// pattern (`Some((source, positive))` per cell), merged in its order.
fn groups(matrix: &[Option<(Source, bool)>], rows: usize, cols: usize) -> Plan {
    let positive = |r: usize, c: usize| matrix[r * cols + c].is_some_and(|(_, p)| p);
    let mut groups: Vec<u32> = Vec::new();
    let mut covered = 0u32;
    for c in 0..cols {
        let mut merged = (0..rows).fold(0u32, |m, r| m | (u32::from(positive(r, c)) << r));
        if merged == 0 {
            continue;
        }
        covered |= merged;
        let mut g = 0;
        while g < groups.len() {
            if groups[g] & merged != 0 {
                merged |= groups[g];
                groups.swap_remove(g);
            } else {
                g += 1;
            }
        }
        groups.push(merged);
    }
    if covered.count_ones() as usize != rows {
        return Plan::Zero;
    }
    let source = |r: usize, c: usize| matrix[r * cols + c].filter(|&(_, p)| p).map(|(s, _)| s);
    Plan::Groups(
        groups
            .iter()
            .map(|&g| {
                let members: Vec<usize> = (0..rows).filter(|r| g >> r & 1 == 1).collect();
                match members[..] {
                    [r] => Group::Sum((0..cols).filter_map(|c| source(r, c)).collect()),
                    [r, s] => Group::Pair(
                        (0..cols)
                            .map(|c| (source(r, c), source(s, c)))
                            .filter(|(x, y)| x.is_some() || y.is_some())
                            .collect(),
                    ),
                    _ => Group::Sweep {
                        members: members.len(),
                        cols,
                        cells: members
                            .iter()
                            .enumerate()
                            .flat_map(|(m, &r)| {
                                (0..cols)
                                    .filter_map(move |c| source(r, c).map(|s| (s, m * cols + c)))
                            })
                            .collect(),
                    },
                }
            })
            .collect(),
    )
}
