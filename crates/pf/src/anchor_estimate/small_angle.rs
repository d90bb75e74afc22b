//! Heading arithmetic for the estimate's passes over the particles, fast where the headings
//! cluster within a few degrees of a reference.

use crate::prediction::wrap_near;
use std::f64::consts::{FRAC_PI_4, PI, TAU};

/// `1 / ((2k)(2k + 1))` and `1 / ((2k − 1)(2k))`, k = 1..8: the ratios of successive terms
/// of the Taylor series of sin and cos.
const SIN_RATIO: [f64; 8] = [
    1.0 / 6.0,
    1.0 / 20.0,
    1.0 / 42.0,
    1.0 / 72.0,
    1.0 / 110.0,
    1.0 / 156.0,
    1.0 / 210.0,
    1.0 / 272.0,
];
const COS_RATIO: [f64; 8] = [
    1.0 / 2.0,
    1.0 / 12.0,
    1.0 / 30.0,
    1.0 / 56.0,
    1.0 / 90.0,
    1.0 / 132.0,
    1.0 / 182.0,
    1.0 / 240.0,
];

/// `(sin d, cos d)` for `d ∈ (−π, π]`: by their Taylor series when `|d| ≤ π/4`, through `d¹¹`
/// and `d¹²` up to `|d| = 1/4` and through `d¹⁷` and `d¹⁶` beyond (the first omitted terms are
/// below 1e-17 of the result, under a tenth of an ulp), else by libm. A converged cloud's
/// headings lie within a few degrees of the anchor's, so the short polynomial serves nearly
/// every particle, at a fraction of the cost of `sin_cos`; the results agree with libm's to an
/// ulp or two.
#[inline]
pub(super) fn sin_cos_near_zero(d: f64) -> (f64, f64) {
    let terms = if d.abs() <= 0.25 {
        (5, 6)
    } else if d.abs() <= FRAC_PI_4 {
        (8, 8)
    } else {
        return d.sin_cos();
    };
    let d2 = d * d;
    // 1 − d²/(2·3)·(1 − d²/(4·5)·(1 − …)), nested from the highest term down.
    let (mut s, mut c) = (1.0, 1.0);
    for k in (0..terms.0).rev() {
        s = 1.0 - d2 * SIN_RATIO[k] * s;
    }
    for k in (0..terms.1).rev() {
        c = 1.0 - d2 * COS_RATIO[k] * c;
    }
    (d * s, c)
}

/// [`wrap_near`] without loops for a difference of two headings (`|a| < 3π`, one turn at most
/// to remove), so that the passes over the particles stay branch-free; the same bits.
#[inline]
pub(super) fn wrap_difference(a: f64) -> f64 {
    if !(a.abs() < 3.0 * PI) {
        return wrap_near(a);
    }
    let a = if a > PI { a - TAU } else { a };
    if a <= -PI { a + TAU } else { a }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn loop_free_wrapping_is_wrap_near() {
        for i in -20_000..=20_000 {
            let a = f64::from(i) * 5e-4 * PI;
            assert_eq!(wrap_difference(a).to_bits(), wrap_near(a).to_bits(), "{a}");
        }
        assert!(wrap_difference(f64::NAN).is_nan());
    }

    #[test]
    fn small_angle_sin_cos_agrees_with_libm() {
        let mut worst: f64 = 0.0;
        for i in -100_000..=100_000 {
            let d = f64::from(i) * 1e-5 * std::f64::consts::PI;
            let (s, c) = sin_cos_near_zero(d);
            let (ws, wc) = d.sin_cos();
            worst = worst.max((s - ws).abs()).max((c - wc).abs());
        }
        assert!(worst < 4e-16, "worst error {worst}");
    }
}
