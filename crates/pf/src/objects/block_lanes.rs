//! The lane-wise arithmetic of [`crate::block_gating`]: the squared distance from a block of
//! particles' observations to one candidate object and the view angle of Eq. 6 from each
//! particle to it, with explicit SIMD lanes (pulp, AVX2 detected at run time; portable lanes
//! elsewhere). Each lane performs the scalar path's IEEE operations in its order (no FMA), so
//! every lane's result is the scalar result's bits.

use crate::landmark_likelihood::fast_view_angle;
use pulp::{Arch, Simd, WithSimd};
use std::f64::consts::{FRAC_PI_2, PI, TAU};

/// Where the grid walk from a particle's observation reaches no object: its cell is more than
/// one from every object's.
pub(crate) const NOWHERE: f64 = -1e9;

/// `out[j]`: the squared distance from `(px[j], py[j])` to `o` where `o`'s grid cell
/// `(oi, oj)` is within one of the point's `(ci[j], cj[j])` in both axes and the distance is
/// within `gate2`; +∞ elsewhere. True if any is finite.
pub(crate) fn squared_distances(
    p: [&[f64]; 2],
    cell: [&[f64]; 2],
    o: [f64; 2],
    object_cell: [f64; 2],
    gate2: f64,
    out: &mut [f64],
) -> bool {
    Arch::new().dispatch(Distances {
        p,
        cell,
        o,
        object_cell,
        gate2,
        out,
    })
}

struct Distances<'a> {
    p: [&'a [f64]; 2],
    cell: [&'a [f64]; 2],
    o: [f64; 2],
    object_cell: [f64; 2],
    gate2: f64,
    out: &'a mut [f64],
}

impl WithSimd for Distances<'_> {
    type Output = bool;

    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) -> bool {
        let Self {
            p: [px, py],
            cell: [ci, cj],
            o: [ox, oy],
            object_cell: [oi, oj],
            gate2,
            out,
        } = self;
        let n = out.len();
        let (head, tail) = S::as_mut_simd_f64s(out);
        let first_tail = n - tail.len();
        let (xs, _) = S::as_simd_f64s(px);
        let (ys, _) = S::as_simd_f64s(py);
        let (is, _) = S::as_simd_f64s(ci);
        let (js, _) = S::as_simd_f64s(cj);
        let s = |v| simd.splat_f64s(v);
        let (vox, voy, voi, voj) = (s(ox), s(oy), s(oi), s(oj));
        let (one, g2, inf) = (s(1.0), s(gate2), s(f64::INFINITY));
        let mut any = simd.less_than_f64s(inf, inf);
        for (t, d) in head.iter_mut().enumerate() {
            let (dx, dy) = (simd.sub_f64s(xs[t], vox), simd.sub_f64s(ys[t], voy));
            let d2 = simd.add_f64s(simd.mul_f64s(dx, dx), simd.mul_f64s(dy, dy));
            let gap = |c, o| simd.abs_f64s(simd.sub_f64s(c, o));
            let near_i = simd.less_than_or_equal_f64s(gap(is[t], voi), one);
            let near_j = simd.less_than_or_equal_f64s(gap(js[t], voj), one);
            let within = simd.less_than_or_equal_f64s(d2, g2);
            let reached = simd.and_m64s(simd.and_m64s(near_i, near_j), within);
            any = simd.or_m64s(any, reached);
            *d = simd.select_f64s(reached, d2, inf);
        }
        let mut any_tail = false;
        for (t, d) in tail.iter_mut().enumerate() {
            let j = first_tail + t;
            let (dx, dy) = (px[j] - ox, py[j] - oy);
            let d2 = dx * dx + dy * dy;
            let reached = ((ci[j] - oi).abs() <= 1.0) & ((cj[j] - oj).abs() <= 1.0) & (d2 <= gate2);
            *d = if reached { d2 } else { f64::INFINITY };
            any_tail |= reached;
        }
        any_tail || simd.first_true_m64s(any) < S::F64_LANES
    }
}

/// [`fast_view_angle`] from each robot position `(rx[j], ry[j])` to the object
/// `o = (x, y, θ)`, bit for bit: lane-wise [`objloc_core::angle::fast_atan2`], then two
/// conditional turns each way, which cover `v ∈ [−4π, 6π)` exactly as the scalar loops do; the
/// rare angle still outside `[0, 2π)` is redone by the scalar.
pub(crate) fn view_angles(rx: &[f64], ry: &[f64], o: [f64; 3], out: &mut [f64]) {
    Arch::new().dispatch(ViewAngles { rx, ry, o, out });
}

struct ViewAngles<'a> {
    rx: &'a [f64],
    ry: &'a [f64],
    o: [f64; 3],
    out: &'a mut [f64],
}

impl WithSimd for ViewAngles<'_> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) {
        let Self { rx, ry, o, out } = self;
        let [ox, oy, otheta] = o;
        let n = out.len();
        let (head, tail) = S::as_mut_simd_f64s(out);
        let (xs, _) = S::as_simd_f64s(rx);
        let (ys, _) = S::as_simd_f64s(ry);
        let s = |v| simd.splat_f64s(v);
        let (vox, voy, vth, zero, tau) = (s(ox), s(oy), s(otheta), s(0.0), s(TAU));
        let c = [
            0.999_977_26,
            -0.332_623_47,
            0.193_543_46,
            -0.116_432_87,
            0.052_653_32,
            0.011_721_2,
        ]
        .map(s);
        let (half_pi, pi) = (s(FRAC_PI_2), s(PI));
        for (t, v) in head.iter_mut().enumerate() {
            let (y, x) = (simd.sub_f64s(ys[t], voy), simd.sub_f64s(xs[t], vox));
            // fast_atan2(y, x), select for select.
            let (ax, ay) = (simd.abs_f64s(x), simd.abs_f64s(y));
            let steep = simd.less_than_f64s(ax, ay);
            let lo = simd.select_f64s(steep, ax, ay);
            let hi = simd.select_f64s(steep, ay, ax);
            let a = simd.div_f64s(lo, hi);
            let q = simd.mul_f64s(a, a);
            let mut p = simd.sub_f64s(c[4], simd.mul_f64s(q, c[5]));
            p = simd.add_f64s(c[3], simd.mul_f64s(q, p));
            p = simd.add_f64s(c[2], simd.mul_f64s(q, p));
            p = simd.add_f64s(c[1], simd.mul_f64s(q, p));
            p = simd.add_f64s(c[0], simd.mul_f64s(q, p));
            let mut r = simd.mul_f64s(a, p);
            r = simd.select_f64s(steep, simd.sub_f64s(half_pi, r), r);
            r = simd.select_f64s(simd.less_than_f64s(x, zero), simd.sub_f64s(pi, r), r);
            r = simd.select_f64s(simd.less_than_f64s(y, zero), simd.neg_f64s(r), r);
            r = simd.select_f64s(simd.equal_f64s(hi, zero), zero, r);
            // The wrap of fast_view_angle, two turns each way.
            let mut w = simd.sub_f64s(r, vth);
            for _ in 0..2 {
                let below = simd.less_than_f64s(w, zero);
                w = simd.select_f64s(below, simd.add_f64s(w, tau), w);
            }
            for _ in 0..2 {
                let above = simd.greater_than_or_equal_f64s(w, tau);
                w = simd.select_f64s(above, simd.sub_f64s(w, tau), w);
            }
            *v = w;
        }
        let first_tail = n - tail.len();
        for (t, v) in tail.iter_mut().enumerate() {
            let j = first_tail + t;
            *v = fast_view_angle(rx[j], ry[j], ox, oy, otheta);
        }
        for (j, v) in out.iter_mut().enumerate() {
            if !(0.0..TAU).contains(v) {
                *v = fast_view_angle(rx[j], ry[j], ox, oy, otheta);
            }
        }
    }
}

/// The [`crate::landmark_index::LandmarkIndex`] grid as the lanes see it.
#[derive(Debug, Clone, Copy)]
pub(crate) struct GridFrame {
    /// The corner of cell `(0, 0)`.
    pub(crate) origin: [f64; 2],
    /// `1 / cell side`.
    pub(crate) inv_cell: f64,
    /// Columns and rows.
    pub(crate) dims: [f64; 2],
}

/// One observation `t` (robot frame) for the block: `out = [px, py, ci, cj]`, the observation
/// in global coordinates for every particle (`(x, y) + R(θ) t` as the per-particle path) and its
/// grid cell as [`crate::landmark_index::LandmarkIndex::cell_of`] finds it, clamped to one
/// beyond the grid (which keeps "within one cell of an object's"), or [`NOWHERE`]. Returns the
/// bounding box `(lo, hi)` of the cells found (`lo > hi` when none was).
pub(crate) fn observation_cells(
    [x, y]: [&[f64]; 2],
    [sn, cs]: [&[f64]; 2],
    t: [f64; 2],
    grid: &GridFrame,
    out: [&mut [f64]; 4],
) -> ([f64; 2], [f64; 2]) {
    Arch::new().dispatch(Cells {
        pose: [x, y],
        rotation: [sn, cs],
        t,
        grid,
        out,
    })
}

/// `⌊v⌋` for |v| < 2^51 (round to nearest by the 1.5·2^52 shift, then step down where that
/// rounded up): the value of `floor_i64` in the index, with lane operations only.
const SHIFT: f64 = 6_755_399_441_055_744.0;

struct Cells<'a> {
    pose: [&'a [f64]; 2],
    rotation: [&'a [f64]; 2],
    t: [f64; 2],
    grid: &'a GridFrame,
    out: [&'a mut [f64]; 4],
}

impl WithSimd for Cells<'_> {
    type Output = ([f64; 2], [f64; 2]);

    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) -> Self::Output {
        let Self {
            pose: [x, y],
            rotation: [sn, cs],
            t: [t0, t1],
            grid,
            out: [px, py, ci, cj],
        } = self;
        let n = px.len();
        let g = *grid;
        let s = |v| simd.splat_f64s(v);
        let (vt0, vt1, o0, o1, inv) = (s(t0), s(t1), s(g.origin[0]), s(g.origin[1]), s(g.inv_cell));
        let (far, shift, one, nowhere) = (s(1e15), s(SHIFT), s(1.0), s(NOWHERE));
        let (lo_c, hi_i, hi_j) = (s(-2.0), s(g.dims[0] + 1.0), s(g.dims[1] + 1.0));
        let (inf, ninf) = (s(f64::INFINITY), s(f64::NEG_INFINITY));
        let floor = |v| {
            let r = simd.sub_f64s(simd.add_f64s(v, shift), shift);
            simd.select_f64s(simd.greater_than_f64s(r, v), simd.sub_f64s(r, one), r)
        };
        let (mut lo, mut hi) = ([inf; 2], [ninf; 2]);
        let (xs, _) = S::as_simd_f64s(x);
        let (ys, _) = S::as_simd_f64s(y);
        let (sns, _) = S::as_simd_f64s(sn);
        let (css, _) = S::as_simd_f64s(cs);
        let (pxs, _) = S::as_mut_simd_f64s(px);
        let (pys, _) = S::as_mut_simd_f64s(py);
        let (cis, _) = S::as_mut_simd_f64s(ci);
        let (cjs, tail) = S::as_mut_simd_f64s(cj);
        let first_tail = n - tail.len();
        for k in 0..cjs.len() {
            let a = simd.sub_f64s(
                simd.add_f64s(xs[k], simd.mul_f64s(css[k], vt0)),
                simd.mul_f64s(sns[k], vt1),
            );
            let b = simd.add_f64s(
                simd.add_f64s(ys[k], simd.mul_f64s(sns[k], vt0)),
                simd.mul_f64s(css[k], vt1),
            );
            let fi = simd.mul_f64s(simd.sub_f64s(a, o0), inv);
            let fj = simd.mul_f64s(simd.sub_f64s(b, o1), inv);
            let valid = simd.and_m64s(
                simd.less_than_f64s(simd.abs_f64s(fi), far),
                simd.less_than_f64s(simd.abs_f64s(fj), far),
            );
            let i = simd.min_f64s(simd.max_f64s(floor(fi), lo_c), hi_i);
            let j = simd.min_f64s(simd.max_f64s(floor(fj), lo_c), hi_j);
            let (i, j) = (
                simd.select_f64s(valid, i, nowhere),
                simd.select_f64s(valid, j, nowhere),
            );
            lo[0] = simd.min_f64s(lo[0], simd.select_f64s(valid, i, inf));
            lo[1] = simd.min_f64s(lo[1], simd.select_f64s(valid, j, inf));
            hi[0] = simd.max_f64s(hi[0], simd.select_f64s(valid, i, ninf));
            hi[1] = simd.max_f64s(hi[1], simd.select_f64s(valid, j, ninf));
            (pxs[k], pys[k], cis[k], cjs[k]) = (a, b, i, j);
        }
        let mut lo = [simd.reduce_min_f64s(lo[0]), simd.reduce_min_f64s(lo[1])];
        let mut hi = [simd.reduce_max_f64s(hi[0]), simd.reduce_max_f64s(hi[1])];
        let floor = |v: f64| {
            let r = (v + SHIFT) - SHIFT;
            if r > v { r - 1.0 } else { r }
        };
        for k in first_tail..n {
            let a = x[k] + cs[k] * t0 - sn[k] * t1;
            let b = y[k] + sn[k] * t0 + cs[k] * t1;
            let fi = (a - g.origin[0]) * g.inv_cell;
            let fj = (b - g.origin[1]) * g.inv_cell;
            let (i, j) = if fi.abs() < 1e15 && fj.abs() < 1e15 {
                let i = floor(fi).max(-2.0).min(g.dims[0] + 1.0);
                let j = floor(fj).max(-2.0).min(g.dims[1] + 1.0);
                lo = [lo[0].min(i), lo[1].min(j)];
                hi = [hi[0].max(i), hi[1].max(j)];
                (i, j)
            } else {
                (NOWHERE, NOWHERE)
            };
            (px[k], py[k], ci[k], cj[k]) = (a, b, i, j);
        }
        (lo, hi)
    }
}
