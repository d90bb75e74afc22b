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

use crate::block_lanes::{observation_cells, squared_distances, view_angles};
use crate::landmark_index::LandmarkIndex;

/// Particles per block.
pub(crate) const BLOCK: usize = 64;
/// A block gathers candidates from at most this many cells per observation,
const MAX_CELLS: i64 = 36;
/// and at most this many (observation, object) candidates in all.
const MAX_SLOTS: usize = 48;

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
    /// The scaled `p(z_n | s, o_k)` of each pair [`Self::weigh`] kept.
    entry: Vec<f64>,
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
                view_angles(
                    x,
                    y,
                    [o.x, o.y, o.theta],
                    &mut self.view[s * len..(s + 1) * len],
                );
            }
        }
        true
    }

    /// Each observation's global position and cell per particle, and the candidates of each
    /// observation; false when a candidate list would be too long.
    fn observe(
        &mut self,
        x: &[f64],
        y: &[f64],
        positions: &[[f64; 2]],
        index: &LandmarkIndex,
    ) -> bool {
        let len = x.len();
        let (w, h) = index.grid_dims();
        for v in [&mut self.px, &mut self.py, &mut self.ci, &mut self.cj] {
            v.resize(positions.len() * len, 0.0);
        }
        self.slots.clear();
        self.slot_cells.clear();
        let grid = index.grid_frame();
        for (n, &t) in positions.iter().enumerate() {
            let at = n * len..(n + 1) * len;
            let (lo, hi) = observation_cells(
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
