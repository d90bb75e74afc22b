//! The closed-form least-squares rigid motion between matched 2D point pairs.
//!
//! This is the SVD (Kabsch/Challis) solution of Eq. 11–14 of the hybrid-map paper reduced to the
//! plane: with centred pairs (p'ᵢ, q'ᵢ), the optimal rotation is
//! θ = atan2(Σ p'ᵢ × q'ᵢ, Σ p'ᵢ · q'ᵢ) (a 2×2 SVD with the reflection excluded), and the
//! translation is t = q̄ − R(θ)·p̄.

use objloc_core::Se2;

/// The motion `T` minimising `Σ ‖T·pᵢ − qᵢ‖²`, or `None` for fewer than two pairs or a
/// degenerate (all-coincident) configuration.
#[must_use]
pub fn rigid_motion(pairs: &[([f64; 2], [f64; 2])]) -> Option<Se2> {
    if pairs.len() < 2 {
        return None;
    }
    let n = pairs.len() as f64;
    let (mut p_bar, mut q_bar) = ([0.0; 2], [0.0; 2]);
    for (p, q) in pairs {
        p_bar = [p_bar[0] + p[0] / n, p_bar[1] + p[1] / n];
        q_bar = [q_bar[0] + q[0] / n, q_bar[1] + q[1] / n];
    }
    let (mut dot, mut cross) = (0.0, 0.0);
    for (p, q) in pairs {
        let (a, b) = (
            [p[0] - p_bar[0], p[1] - p_bar[1]],
            [q[0] - q_bar[0], q[1] - q_bar[1]],
        );
        dot += a[0] * b[0] + a[1] * b[1];
        cross += a[0] * b[1] - a[1] * b[0];
    }
    if dot.abs() + cross.abs() < 1e-15 {
        return None;
    }
    let theta = cross.atan2(dot);
    let (s, c) = theta.sin_cos();
    Some(Se2::new(
        q_bar[0] - (c * p_bar[0] - s * p_bar[1]),
        q_bar[1] - (s * p_bar[0] + c * p_bar[1]),
        theta,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_an_exact_motion() {
        let t = Se2::new(0.7, -1.2, 2.5);
        let pairs: Vec<_> = [[0.0, 0.0], [1.0, 0.0], [0.3, 2.0], [-1.0, 0.5]]
            .iter()
            .map(|p| (*p, t.transform_point(*p)))
            .collect();
        let e = rigid_motion(&pairs).unwrap();
        assert!(e.distance(&t) < 1e-12 && e.heading_error(&t) < 1e-12);
        assert!(rigid_motion(&pairs[..1]).is_none());
    }
}
