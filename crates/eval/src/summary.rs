//! Mean and median over runs, as GLSOR-3D's Tables I and II report them.

use serde::Serialize;

/// Mean, median and count of a sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Stats {
    /// Arithmetic mean (NaN for an empty sample).
    pub mean: f64,
    /// Median (mean of the two middle values for an even count; NaN when empty).
    pub median: f64,
    /// Sample size.
    pub count: usize,
}

/// Mean and median of `values` (NaNs are ignored).
#[must_use]
pub fn stats(values: &[f64]) -> Stats {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| !x.is_nan()).collect();
    if v.is_empty() {
        return Stats {
            mean: f64::NAN,
            median: f64::NAN,
            count: 0,
        };
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    let median = if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    };
    Stats {
        mean: v.iter().sum::<f64>() / n as f64,
        median,
        count: n,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mean_and_median() {
        let s = stats(&[3.0, 1.0, f64::NAN, 10.0, 2.0]);
        assert_eq!(s.count, 4);
        assert!((s.mean - 4.0).abs() < 1e-12 && (s.median - 2.5).abs() < 1e-12);
        assert_eq!(stats(&[5.0]).median, 5.0);
        assert!(stats(&[]).mean.is_nan());
    }
}
