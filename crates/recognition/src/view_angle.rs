//! The view angle a descriptor was seen from: the most likely stored view of Eq. 7, refined
//! between stored views, and the angular errors the evaluation reports.

use objloc_core::angle::{angle_diff, wrap_2pi};
use std::f64::consts::TAU;

/// The angular period of an object's views: `2π / order`, the whole circle for order 0 or 1.
#[must_use]
pub fn symmetry_period(symmetry_order: u32) -> f64 {
    TAU / f64::from(symmetry_order.max(1))
}

/// The view angle minimising ρ over the stored views `angles` (sorted, within one symmetry
/// period), refined to the vertex of the parabola through the best view and its two cyclic
/// neighbours (ρ is smooth in the view angle, Fig. 4 of GLSOR-3D, so the minimum between two
/// stored views is better placed than either). `None` for a continuously symmetric object
/// (order 0), whose view angle is undefined, or no views.
#[must_use]
pub fn estimate_view_angle(angles: &[f64], rho: &[f64], symmetry_order: u32) -> Option<f64> {
    let n = angles.len().min(rho.len());
    if symmetry_order == 0 || n == 0 {
        return None;
    }
    let i = (0..n).min_by(|&a, &b| rho[a].total_cmp(&rho[b]))?;
    if n < 3 {
        return Some(angles[i]);
    }
    let p = symmetry_period(symmetry_order);
    let (prev, next) = ((i + n - 1) % n, (i + 1) % n);
    let x0 = if prev > i {
        angles[prev] - p
    } else {
        angles[prev]
    };
    let x2 = if next < i {
        angles[next] + p
    } else {
        angles[next]
    };
    let x = parabola_vertex([x0, angles[i], x2], [rho[prev], rho[i], rho[next]]);
    Some(wrap_2pi(x) % p)
}

/// The abscissa of the vertex of the parabola through three points, clamped to `[x0, x2]`
/// (`x1` when they are collinear or the parabola opens downwards).
#[must_use]
pub fn parabola_vertex(x: [f64; 3], y: [f64; 3]) -> f64 {
    let (a, b) = (x[1] - x[0], x[1] - x[2]);
    let (ya, yb) = (y[1] - y[2], y[1] - y[0]);
    let den = a * ya - b * yb;
    // The middle point must be the lowest for a minimum between the outer two.
    if !(den.abs() > 1e-300) || y[1] > y[0] || y[1] > y[2] {
        return x[1];
    }
    let v = x[1] - 0.5 * (a * a * ya - b * b * yb) / den;
    v.clamp(x[0], x[2])
}

/// `|est − truth|` on the circle (degrees, in `[0, 180]`).
#[must_use]
pub fn view_error_deg(estimate: f64, truth: f64) -> f64 {
    angle_diff(estimate, truth).abs().to_degrees()
}

/// The error modulo `period` (radians): the distance to the nearest symmetric copy of the truth
/// (degrees, in `[0, period / 2]`).
#[must_use]
pub fn view_error_mod_deg(estimate: f64, truth: f64, period: f64) -> f64 {
    let e = angle_diff(estimate, truth).abs() % period;
    e.min(period - e).to_degrees()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_parabola_vertex_recovers_a_quadratic_minimum() {
        let f = |x: f64| 3.0 * (x - 0.37).powi(2) + 1.0;
        let v = parabola_vertex([0.0, 0.5, 1.0], [f(0.0), f(0.5), f(1.0)]);
        assert!((v - 0.37).abs() < 1e-12, "{v}");
        // Unequal spacing.
        let v = parabola_vertex([0.1, 0.5, 1.3], [f(0.1), f(0.5), f(1.3)]);
        assert!((v - 0.37).abs() < 1e-12, "{v}");
    }

    #[test]
    fn the_estimate_wraps_across_zero() {
        let angles: Vec<f64> = (0..36).map(|i| f64::from(i) * 10f64.to_radians()).collect();
        let truth = 357f64.to_radians();
        let rho: Vec<f64> = angles
            .iter()
            .map(|&a| angle_diff(a, truth).powi(2))
            .collect();
        let est = estimate_view_angle(&angles, &rho, 1).unwrap();
        assert!(view_error_deg(est, truth) < 1e-6, "{}", est.to_degrees());
        assert!(estimate_view_angle(&angles, &rho, 0).is_none());
    }

    #[test]
    fn errors_modulo_the_symmetry_period() {
        let (a, b) = (10f64.to_radians(), 185f64.to_radians());
        assert!((view_error_deg(a, b) - 175.0).abs() < 1e-9);
        assert!((view_error_mod_deg(a, b, std::f64::consts::PI) - 5.0).abs() < 1e-9);
        assert!((view_error_mod_deg(a, b, TAU / 4.0) - 5.0).abs() < 1e-9);
    }
}
