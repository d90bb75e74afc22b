//! Step 1 of Sec. III-A of GLSOR-3D (each observation `T̃_n` in global coordinates,
//! `(x_s, y_s) + R(θ_s) T̃_n`, and the map objects near it) for a block of particles at once.
//!
//! A converged filter's particles lie within decimetres of each other, so a block of them sees
//! the same few objects. The block gathers those candidates once from the [`LandmarkIndex`]
//! grid, then takes the squared distance (and the view angle of Eq. 6) from every particle to
//! every candidate in straight loops over the particles, which the compiler vectorizes, instead
//! of walking the grid and branching once per particle. The arithmetic is the per-particle
//! path's operation for operation, a candidate counts for a particle exactly when the grid walk
//! would visit it, and candidates come in the grid's order: each particle gets the same hits,
//! so the same likelihood, bit for bit. A block spread over many cells (a global start) is
//! left to the per-particle path.

use crate::block_lanes::{NOWHERE, observation_cells, squared_distances, view_angles};
use crate::landmark_index::LandmarkIndex;

/// Particles per block.
pub(crate) const BLOCK: usize = 64;
/// A block gathers candidates from at most this many cells per observation,
const MAX_CELLS: i64 = 36;
/// and at most this many (observation, object) candidates in all.
const MAX_SLOTS: usize = 48;
/// At most this many particles of a block take the per-particle path as outliers,
const MAX_OUTLIERS: usize = BLOCK / 4;
/// those farther than this many cells from the median cell of an observation.
const CORE_REACH: f64 = 2.0;

/// The candidates of one block and each particle's distance and view angle to them; reused
/// from block to block.
#[derive(Default)]
pub(crate) struct BlockGate {
    len: usize,
    /// `sin θ` and `cos θ` of each particle.
    pub(crate) sn: Vec<f64>,
    /// See `sn`.
    pub(crate) cs: Vec<f64>,
    /// Observation `n`'s global position for particle `j`, at `n · len + j`.
    px: Vec<f64>,
    py: Vec<f64>,
    /// Its grid cell (clamped just outside the grid, or [`NOWHERE`]).
    ci: Vec<f64>,
    cj: Vec<f64>,
    /// The candidates `(n, k)`, observation by observation, each in the grid's order.
    slots: Vec<(usize, usize)>,
    slot_cells: Vec<[f64; 2]>,
    /// Squared distance from particle `j`'s observation to slot `s`'s object centre at
    /// `s · len + j`, or +∞ when the grid walk would not reach the object or it is past the gate.
    d2: Vec<f64>,
    /// The view angle of Eq. 6 from particle `j` to slot `s`'s object (where needed).
    view: Vec<f64>,
    /// Whether slot `s`'s view angles were taken.
    viewed: Vec<bool>,
    /// The scaled `p(z_n | s, o_k)` of each pair [`Self::weigh`] kept.
    entry: Vec<f64>,
    /// Each observation's bounding box of cells `(lo, hi)` (`lo > hi` when empty).
    boxes: Vec<([f64; 2], [f64; 2])>,
    /// Bit `j`: particle `j` is an outlier ([`Self::is_outlier`]).
    outliers: u64,
}

/// One candidate slot's arrays over the block's particles, for [`BlockGate::weigh`].
pub(crate) struct Slot<'a> {
    /// The observation's global position per particle.
    pub(crate) p: [&'a [f64]; 2],
    /// Squared distance to the object's centre; +∞ where not reached.
    pub(crate) d2: &'a mut [f64],
    /// The view angle of Eq. 6 (where gathered).
    pub(crate) view: &'a [f64],
    /// The scaled `p(z_n | s, o_k)` of each pair kept.
    pub(crate) entry: &'a mut [f64],
}

impl BlockGate {
    /// Gathers the block of particles `(x, y, θ)` against `positions`; false when the block is
    /// too spread out for one candidate list (`sn`, `cs` are set either way).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn gather(
        &mut self,
        x: &[f64],
        y: &[f64],
        theta: &[f64],
        positions: &[[f64; 2]],
        index: &LandmarkIndex,
        centre_gate2: f64,
        needs_view: bool,
    ) -> bool {
        let len = x.len();
        self.len = len;
        self.sn.clear();
        self.cs.clear();
        for t in theta {
            let (s, c) = t.sin_cos();
            self.sn.push(s);
            self.cs.push(c);
        }
        if !self.observe(x, y, positions, index) {
            return false;
        }
        self.d2.resize(self.slots.len() * len, 0.0);
        self.view.resize(self.slots.len() * len, 0.0);
        self.viewed.clear();
        self.viewed.resize(self.slots.len(), false);
        for (s, &(n, k)) in self.slots.iter().enumerate() {
            let o = &index.landmarks[k];
            let cell = self.slot_cells[s];
            let row = n * len..(n + 1) * len;
            let out = &mut self.d2[s * len..(s + 1) * len];
            let near = squared_distances(
                [&self.px[row.clone()], &self.py[row.clone()]],
                [&self.ci[row.clone()], &self.cj[row]],
                [o.x, o.y],
                cell,
                centre_gate2,
                out,
            );
            if needs_view && near {
                // The view angle depends on the object, not the observation: an object gated by
                // two observations has its angles already.
                let done = (0..s).find(|&t| self.slots[t].1 == k && self.viewed[t]);
                match done {
                    Some(t) => self.view.copy_within(t * len..(t + 1) * len, s * len),
                    None => view_angles(
                        x,
                        y,
                        [o.x, o.y, o.theta],
                        &mut self.view[s * len..(s + 1) * len],
                    ),
                }
            }
            self.viewed[s] = needs_view && near;
        }
        true
    }

    /// Each observation's global position and cell per particle, and the candidates of each
    /// observation; false when a candidate list would be too long even without the outliers.
    fn observe(
        &mut self,
        x: &[f64],
        y: &[f64],
        positions: &[[f64; 2]],
        index: &LandmarkIndex,
    ) -> bool {
        let len = x.len();
        for v in [&mut self.px, &mut self.py, &mut self.ci, &mut self.cj] {
            v.resize(positions.len() * len, 0.0);
        }
        let grid = index.grid_frame();
        self.boxes.clear();
        for (n, &t) in positions.iter().enumerate() {
            let at = n * len..(n + 1) * len;
            let cells = observation_cells(
                [x, y],
                [&self.sn, &self.cs],
                t,
                &grid,
                [
                    &mut self.px[at.clone()],
                    &mut self.py[at.clone()],
                    &mut self.ci[at.clone()],
                    &mut self.cj[at],
                ],
            );
            self.boxes.push(cells);
        }
        self.outliers = 0;
        if self.candidates(index) {
            return true;
        }
        // A few particles far from the rest (recovery's fresh poses) would spread the whole
        // block: they take the per-particle path, the others still share one candidate list.
        self.set_outliers(positions.len());
        self.outliers.count_ones() as usize <= MAX_OUTLIERS && self.candidates(index)
    }

    /// The candidates of every observation from its cells' bounding box (`boxes`); false when
    /// a list would be too long.
    fn candidates(&mut self, index: &LandmarkIndex) -> bool {
        let (w, h) = index.grid_dims();
        self.slots.clear();
        self.slot_cells.clear();
        for (n, &(lo, hi)) in self.boxes.iter().enumerate() {
            if !(lo[0] <= hi[0]) {
                continue;
            }
            let (lo, hi) = (lo.map(|v| v as i64), hi.map(|v| v as i64));
            let (i0, i1) = ((lo[0] - 1).max(0), (hi[0] + 1).min(w - 1));
            let (j0, j1) = ((lo[1] - 1).max(0), (hi[1] + 1).min(h - 1));
            if (i1 - i0 + 1).max(0) * (j1 - j0 + 1).max(0) > MAX_CELLS {
                return false;
            }
            index.for_each_in_cells([i0, i1], [j0, j1], |k, (i, j)| {
                self.slots.push((n, k));
                self.slot_cells.push([i as f64, j as f64]);
            });
            if self.slots.len() > MAX_SLOTS {
                return false;
            }
        }
        true
    }

    /// Marks as outliers the particles whose cell, for some observation, lies more than
    /// [`CORE_REACH`] cells from that observation's median cell, and bounds the others' cells.
    fn set_outliers(&mut self, rows: usize) {
        let len = self.len;
        let mut axis = Vec::with_capacity(len);
        let mut median = |cells: &[f64]| {
            axis.clear();
            axis.extend(cells.iter().copied().filter(|&c| c != NOWHERE));
            axis.sort_unstable_by(f64::total_cmp);
            axis.get(axis.len() / 2).copied()
        };
        for n in 0..rows {
            let at = n * len..(n + 1) * len;
            let (Some(mi), Some(mj)) = (median(&self.ci[at.clone()]), median(&self.cj[at.clone()]))
            else {
                continue;
            };
            for j in 0..len {
                let (i, c) = (self.ci[at.start + j], self.cj[at.start + j]);
                let far =
                    i != NOWHERE && ((i - mi).abs() > CORE_REACH || (c - mj).abs() > CORE_REACH);
                self.outliers |= u64::from(far) << j;
            }
        }
        for (n, b) in self.boxes.iter_mut().enumerate() {
            let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
            for j in (0..len).filter(|&j| self.outliers >> j & 1 == 0) {
                let (i, c) = (self.ci[n * len + j], self.cj[n * len + j]);
                if i != NOWHERE {
                    lo = [lo[0].min(i), lo[1].min(c)];
                    hi = [hi[0].max(i), hi[1].max(c)];
                }
            }
            *b = (lo, hi);
        }
    }

    /// Whether particle `j` was left out of the block's candidate list (it takes the
    /// per-particle path).
    #[inline]
    pub(crate) fn is_outlier(&self, j: usize) -> bool {
        self.outliers >> j & 1 == 1
    }

    /// Calls `weigh(n, k, slot)` once per candidate slot, with the slot's arrays over the
    /// block's particles ([`Slot`]); `weigh` sets the entries it keeps and sets `d2` to +∞ for
    /// the pairs it drops.
    pub(crate) fn weigh(&mut self, mut weigh: impl FnMut(usize, usize, Slot<'_>)) {
        let len = self.len;
        self.entry.resize(self.slots.len() * len, 0.0);
        for (s, &(n, k)) in self.slots.iter().enumerate() {
            let at = s * len..(s + 1) * len;
            let row = n * len..(n + 1) * len;
            weigh(
                n,
                k,
                Slot {
                    p: [&self.px[row.clone()], &self.py[row]],
                    d2: &mut self.d2[at.clone()],
                    view: &self.view[at.clone()],
                    entry: &mut self.entry[at],
                },
            );
        }
    }

    /// `(n, k)` of every candidate slot (at most 48).
    pub(crate) fn slots(&self) -> &[(usize, usize)] {
        &self.slots
    }

    /// Particle `j`'s pattern: the slots [`Self::weigh`] kept (bit `s`), and those of them
    /// with a positive likelihood.
    #[inline]
    pub(crate) fn pattern(&self, j: usize) -> (u64, u64) {
        (0..self.slots.len()).fold((0, 0), |(g, p), s| {
            let i = s * self.len + j;
            let kept = self.d2[i] != f64::INFINITY;
            (
                g | u64::from(kept) << s,
                p | u64::from(kept && self.entry[i] > 0.0) << s,
            )
        })
    }

    /// The likelihood [`Self::weigh`] kept for particle `j` and slot `s` (0 if none).
    #[inline]
    pub(crate) fn entry_value(&self, s: usize, j: usize) -> f64 {
        self.entry[s * self.len + j]
    }
}
