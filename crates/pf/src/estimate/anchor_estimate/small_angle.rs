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

/// `(sin d, cos d)` for `d ∈ (−π, π]`: by their Taylor series when `|d| ≤ π/4`, else by libm.
/// Up to `|d| = 1/4` the series stop at `d¹¹` and `d¹²` and are evaluated by Estrin's scheme
/// (short dependency chains); beyond, at `d¹⁷` and `d¹⁶` by Horner's. The first omitted terms
/// are below 1e-17 of the result, under a tenth of an ulp. A converged cloud's headings lie
/// within a few degrees of the anchor's, so the short polynomials serve nearly every particle,
/// at a fraction of the cost of `sin_cos`; the results agree with libm's to an ulp or two.
#[inline]
pub(super) fn sin_cos_near_zero(d: f64) -> (f64, f64) {
    let u = d * d;
    if d.abs() <= 0.25 {
        let (u2, u4) = (u * u, u * u * (u * u));
        let s = (1.0 - u * SIN_RATIO[0])
            + u2 * (1.0 / 120.0 - u * (1.0 / 5040.0))
            + u4 * (1.0 / 362_880.0 - u * (1.0 / 39_916_800.0));
        let c = (1.0 - u * COS_RATIO[0])
            + u2 * (1.0 / 24.0 - u * (1.0 / 720.0))
            + u4 * ((1.0 / 40_320.0 - u * (1.0 / 3_628_800.0)) + u2 * (1.0 / 479_001_600.0));
        return (d * s, c);
    }
    if d.abs() > FRAC_PI_4 {
        return d.sin_cos();
    }
    // 1 − d²/(2·3)·(1 − d²/(4·5)·(1 − …)), nested from the highest term down.
    let (mut s, mut c) = (1.0, 1.0);
    for k in (0..8).rev() {
        s = 1.0 - u * SIN_RATIO[k] * s;
        c = 1.0 - u * COS_RATIO[k] * c;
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
