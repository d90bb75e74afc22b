//! Angles on the circle: wrapping, differences and weighted circular means.
//!
//! Every heading in objloc is in radians; every heading error reported to a user is the
//! absolute value of [`angle_diff`], so it lies in `[0, π]`.

use std::f64::consts::{FRAC_PI_2, PI, TAU};

/// Wraps `a` into `(-π, π]`.
///
/// `wrap_pi(a) = a − 2π·⌈(a − π) / 2π⌉`, computed with `rem_euclid` so that it is exact for
/// angles already in range and never loops on huge or non-finite inputs (NaN stays NaN).
#[must_use]
pub fn wrap_pi(a: f64) -> f64 {
    let w = (a + PI).rem_euclid(TAU) - PI;
    // rem_euclid maps exactly -π to -π; the half-open convention here keeps +π.
    if w <= -PI { w + TAU } else { w }
}

/// Wraps `a` into `[0, 2π)`, the range of the view angle of Eq. 6 of GLSOR-3D.
#[must_use]
pub fn wrap_2pi(a: f64) -> f64 {
    let w = a.rem_euclid(TAU);
    if w >= TAU { 0.0 } else { w }
}

/// The signed smallest rotation from `b` to `a`, in `(-π, π]`.
#[must_use]
pub fn angle_diff(a: f64, b: f64) -> f64 {
    wrap_pi(a - b)
}

/// A table of `b = row.len()` values over the view angle, value `i` at the centre of bin `i`,
/// `(i + ½)·2π/b`, read at any angle `view` (wrapped to `[0, 2π)`): linear interpolation on the
/// circle between the two nearest centres, so that bin `b − 1` and bin 0 are neighbours:
///
/// `f = v·b/2π − ½`, `i = ⌊f⌋ mod b`, `t = f − ⌊f⌋`, `value = (1 − t)·row[i] + t·row[(i + 1) mod b]`.
///
/// An empty table reads `[0, 0]`. The observation offsets of the filter and the calibrated
/// surface offsets of the model library both read their tables through this.
#[inline]
#[must_use]
pub fn interpolate_circular_bins(row: &[[f64; 2]], view: f64) -> [f64; 2] {
    let b = row.len();
    if b == 0 {
        return [0.0, 0.0];
    }
    // The hot path (a filter's per-particle prediction) is already in range.
    let view = if (0.0..TAU).contains(&view) {
        view
    } else {
        wrap_2pi(view)
    };
    let f = view * (b as f64 / TAU) - 0.5;
    let (i, t) = if f < 0.0 {
        (b - 1, f + 1.0)
    } else {
        let i = (f as usize).min(b - 1);
        (i, f - i as f64)
    };
    let (a, c) = (row[i], row[(i + 1) % b]);
    [a[0] + t * (c[0] - a[0]), a[1] + t * (c[1] - a[1])]
}

/// Weighted circular mean `atan2(Σ wᵢ sin θᵢ, Σ wᵢ cos θᵢ)`.
///
/// Returns `None` when the weights sum to zero or the resultant vector vanishes (e.g. two
/// opposite headings of equal weight), where no mean direction exists.
#[must_use]
pub fn circular_mean(angles: &[f64], weights: &[f64]) -> Option<f64> {
    let (mut s, mut c, mut total) = (0.0, 0.0, 0.0);
    for (&a, &w) in angles.iter().zip(weights) {
        s += w * a.sin();
        c += w * a.cos();
        total += w;
    }
    if total <= 0.0 || (s * s + c * c).sqrt() <= 1e-12 * total {
        return None;
    }
    Some(s.atan2(c))
}

/// Mean resultant length `R = ‖Σ wᵢ (cos θᵢ, sin θᵢ)‖ / Σ wᵢ` in `[0, 1]`; the circular
/// variance is `1 − R`, and `√(−2 ln R)` is the circular standard deviation.
#[must_use]
pub fn mean_resultant_length(angles: &[f64], weights: &[f64]) -> f64 {
    let (mut s, mut c, mut total) = (0.0, 0.0, 0.0);
    for (&a, &w) in angles.iter().zip(weights) {
        s += w * a.sin();
        c += w * a.cos();
        total += w;
    }
    if total <= 0.0 {
        0.0
    } else {
        ((s * s + c * c).sqrt() / total).min(1.0)
    }
}

/// `atan2(y, x)` by a degree-11 odd minimax polynomial for atan on `[0, 1]` plus octant
/// reflections; absolute error below 2e-5 rad, ample for 1° bins and Eq. 6's view angle, and
/// several times faster than libm's in the particle and scan-matching inner loops.
///
/// Written without branches (every reflection is a select), so that loops calling it
/// vectorize; `(0, 0)` gives 0.
#[inline]
#[must_use]
pub fn fast_atan2(y: f64, x: f64) -> f64 {
    let (ax, ay) = (x.abs(), y.abs());
    let steep = ax < ay;
    let (lo, hi) = (if steep { ax } else { ay }, if steep { ay } else { ax });
    let a = lo / hi;
    let s = a * a;
    let mut r = a
        * (0.999_977_26
            + s * (-0.332_623_47
                + s * (0.193_543_46 + s * (-0.116_432_87 + s * (0.052_653_32 - s * 0.011_721_2)))));
    r = if steep { FRAC_PI_2 - r } else { r };
    r = if x < 0.0 { PI - r } else { r };
    r = if y < 0.0 { -r } else { r };
    if hi == 0.0 { 0.0 } else { r }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fast_atan2_matches_the_library_everywhere() {
        let mut worst: f64 = 0.0;
        for i in 0..3600 {
            let a = f64::from(i) * TAU / 3600.0 - PI + 1e-4;
            for r in [1e-3, 1.0, 250.0] {
                let (y, x) = (r * a.sin(), r * a.cos());
                worst = worst.max((fast_atan2(y, x) - y.atan2(x)).abs());
            }
        }
        assert!(worst < 1e-5, "worst error {worst}");
        assert_eq!(fast_atan2(0.0, 0.0), 0.0);
    }

    #[test]
    fn fast_atan2_matches_libm() {
        let mut worst = 0.0f64;
        for k in 0..10_000 {
            let t = k as f64 * 0.000_628_3;
            for r in [0.01, 1.0, 37.0] {
                let (y, x) = (r * (t * 1.7).sin(), r * t.cos());
                worst = worst.max((fast_atan2(y, x) - y.atan2(x)).abs());
            }
        }
        assert!(worst < 2e-5, "worst error {worst}");
        assert_eq!(fast_atan2(0.0, 0.0), 0.0);
    }

    #[test]
    fn wrap_pi_keeps_the_half_open_range() {
        assert_eq!(wrap_pi(PI), PI);
        assert_eq!(wrap_pi(-PI), PI);
        assert!((wrap_pi(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap_pi(0.5 + 10.0 * TAU) - 0.5).abs() < 1e-9);
        assert!(wrap_pi(f64::NAN).is_nan());
    }

    #[test]
    fn wrap_2pi_is_in_range() {
        for a in [-7.0, -TAU, -1e-18, 0.0, 1.0, TAU, 100.0] {
            let w = wrap_2pi(a);
            assert!((0.0..TAU).contains(&w), "{a} -> {w}");
        }
    }

    #[test]
    fn circular_mean_straddles_the_cut() {
        let m = circular_mean(&[PI - 0.1, -PI + 0.1], &[1.0, 1.0]).unwrap();
        assert!((wrap_pi(m - PI)).abs() < 1e-12);
        assert!(circular_mean(&[0.0, PI], &[1.0, 1.0]).is_none());
        assert!(circular_mean(&[0.3], &[0.0]).is_none());
    }

    #[test]
    fn resultant_length_of_concentrated_angles_is_one() {
        assert!((mean_resultant_length(&[0.2, 0.2], &[1.0, 3.0]) - 1.0).abs() < 1e-12);
        assert!(mean_resultant_length(&[0.0, PI], &[1.0, 1.0]) < 1e-12);
    }
}
