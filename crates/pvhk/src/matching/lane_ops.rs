//! The four lane-wise operations of the library scan ([`crate::bank_scan`]), written once
//! portably and once with explicit AVX2 instructions (pulp's `V3` token, detected at run time).
//!
//! Explicit instructions because the loop vectoriser, left alone, vectorised the scan along the
//! samples and spent half its instructions transposing. Both implementations perform the same
//! IEEE operations in the same order (no FMA), so they agree bit for bit.

/// One sample of the stored views of a block, one lane per view.
pub type Lanes = [f64; LANES];

/// Stored views per block: two AVX2 registers of `f64` (two independent chains per step).
pub const LANES: usize = 8;

/// Lane-wise arithmetic of the scan.
pub trait LaneOps: Copy {
    /// The cells `g + ys2·(x − y_t)·(x − y_t)` of one point `x` against the lanes `y`.
    fn cells(self, g: f64, ys2: f64, x: f64, y: Lanes) -> Lanes;
    /// The cells for `ys2 = 1`, `g + (x − y_t)·(x − y_t)`: the same bits as [`Self::cells`]
    /// (multiplying by 1 is exact), one multiplication fewer.
    fn unit_cells(self, g: f64, x: f64, y: Lanes) -> Lanes;
    /// Lane-wise `if d < r { d } else { r }` (x86 `minpd d, r`).
    fn min(self, r: Lanes, d: Lanes) -> Lanes;
    /// Whether some lane of `best` exceeds `g`.
    fn any_above(self, best: Lanes, g: f64) -> bool;
    /// `s + √r`, lane-wise.
    fn add_sqrt(self, s: Lanes, r: Lanes) -> Lanes;
}

/// Plain Rust on arrays (any target).
#[derive(Debug, Clone, Copy)]
pub struct Portable;

impl LaneOps for Portable {
    #[inline(always)]
    fn cells(self, g: f64, ys2: f64, x: f64, y: Lanes) -> Lanes {
        y.map(|y| g + ys2 * (x - y) * (x - y))
    }

    #[inline(always)]
    fn unit_cells(self, g: f64, x: f64, y: Lanes) -> Lanes {
        y.map(|y| g + (x - y) * (x - y))
    }

    #[inline(always)]
    fn min(self, r: Lanes, d: Lanes) -> Lanes {
        let mut m = r;
        for t in 0..LANES {
            m[t] = if d[t] < r[t] { d[t] } else { r[t] };
        }
        m
    }

    #[inline(always)]
    fn any_above(self, best: Lanes, g: f64) -> bool {
        best.iter().any(|&b| b > g)
    }

    #[inline(always)]
    fn add_sqrt(self, s: Lanes, r: Lanes) -> Lanes {
        let mut o = s;
        for t in 0..LANES {
            o[t] = s[t] + r[t].sqrt();
        }
        o
    }
}

/// `ops` with the value scale known to be 1 (`ys2 = 1`): [`LaneOps::unit_cells`] for cells.
#[derive(Debug, Clone, Copy)]
pub struct UnitScale<O>(pub O);

impl<O: LaneOps> LaneOps for UnitScale<O> {
    #[inline(always)]
    fn cells(self, g: f64, _ys2: f64, x: f64, y: Lanes) -> Lanes {
        self.0.unit_cells(g, x, y)
    }

    #[inline(always)]
    fn unit_cells(self, g: f64, x: f64, y: Lanes) -> Lanes {
        self.0.unit_cells(g, x, y)
    }

    #[inline(always)]
    fn min(self, r: Lanes, d: Lanes) -> Lanes {
        self.0.min(r, d)
    }

    #[inline(always)]
    fn any_above(self, best: Lanes, g: f64) -> bool {
        self.0.any_above(best, g)
    }

    #[inline(always)]
    fn add_sqrt(self, s: Lanes, r: Lanes) -> Lanes {
        self.0.add_sqrt(s, r)
    }
}

#[cfg(target_arch = "x86_64")]
pub use avx2::Avx2;

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::{LANES, LaneOps, Lanes};
    use faer::traits::pulp::{cast, f64x4, x86::V3};

    /// AVX2 through pulp's `V3` token (safe: the token proves the instructions exist).
    #[derive(Debug, Clone, Copy)]
    pub struct Avx2(pub V3);

    /// The registers of a block's lanes.
    type Quads = [f64x4; LANES / 4];

    impl LaneOps for Avx2 {
        #[inline(always)]
        fn cells(self, g: f64, ys2: f64, x: f64, y: Lanes) -> Lanes {
            let s = self.0;
            let mut y: Quads = cast(y);
            let (x, ys2, g) = (s.splat_f64x4(x), s.splat_f64x4(ys2), s.splat_f64x4(g));
            for q in &mut y {
                let e = s.sub_f64x4(x, *q);
                *q = s.add_f64x4(g, s.mul_f64x4(s.mul_f64x4(ys2, e), e));
            }
            cast(y)
        }

        #[inline(always)]
        fn unit_cells(self, g: f64, x: f64, y: Lanes) -> Lanes {
            let s = self.0;
            let mut y: Quads = cast(y);
            let (x, g) = (s.splat_f64x4(x), s.splat_f64x4(g));
            for q in &mut y {
                let e = s.sub_f64x4(x, *q);
                *q = s.add_f64x4(g, s.mul_f64x4(e, e));
            }
            cast(y)
        }

        #[inline(always)]
        fn min(self, r: Lanes, d: Lanes) -> Lanes {
            // `_mm256_min_pd(d, r)` returns d where d < r, else r: the scalar select.
            let (mut r, d): (Quads, Quads) = (cast(r), cast(d));
            for (r, d) in r.iter_mut().zip(d) {
                *r = self.0.min_f64x4(d, *r);
            }
            cast(r)
        }

        #[inline(always)]
        fn any_above(self, best: Lanes, g: f64) -> bool {
            let s = self.0;
            let best: Quads = cast(best);
            let g = s.splat_f64x4(g);
            let mut above = s.cmp_gt_f64x4(best[0], g);
            for &q in &best[1..] {
                above = s.or_m64x4(above, s.cmp_gt_f64x4(q, g));
            }
            s.avx._mm256_movemask_pd(cast(above)) != 0
        }

        #[inline(always)]
        fn add_sqrt(self, acc: Lanes, r: Lanes) -> Lanes {
            let s = self.0;
            let (mut acc, r): (Quads, Quads) = (cast(acc), cast(r));
            for (a, r) in acc.iter_mut().zip(r) {
                *a = s.add_f64x4(*a, s.sqrt_f64x4(r));
            }
            cast(acc)
        }
    }
}
