//! SVD point-cloud fitting, Eq. 6–16 of the hybrid-map paper (Challis 1995, ref. \[3\]), with
//! DESIGN.md's corrections: the mean of Eq. 8 takes v_z in the z slot, and Eq. 14 reads
//! q = v̄ − R·p̄.
//!
//! Given pairs ^R p_i ↔ ^N v_i with ^N v_i ≈ R·^R p_i + q (Eq. 6): centre both clouds (Eq. 8–10),
//! C = (1/n) Σ w_i v'_i p'_iᵀ (Eq. 11, weights ours: all 1 in the paper), C = U W Vᵀ (Eq. 12),
//! R = U·diag(1, 1, det(U Vᵀ))·Vᵀ (Eq. 13; the det term excludes reflections),
//! q = v̄ − R p̄ (Eq. 14). The 6-DOF pose (x, y, z, θx, θy, θz) follows from Eq. 15–16.

use nalgebra::{Matrix3, Vector3};

/// A rigid motion ^N T_R = (R, q) in 3D (Eq. 15).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidMotion {
    /// R of Eq. 13.
    pub rotation: Matrix3<f64>,
    /// q of Eq. 14.
    pub translation: Vector3<f64>,
}

impl RigidMotion {
    /// R·p + q.
    #[must_use]
    pub fn apply(&self, p: [f64; 3]) -> [f64; 3] {
        (self.rotation * Vector3::from(p) + self.translation).into()
    }

    /// Eq. 16: (θx, θy, θz) in radians, with θy = atan2(−r31, √(r11² + r21²)).
    #[must_use]
    pub fn euler_angles(&self) -> [f64; 3] {
        let r = &self.rotation;
        let ty = (-r[(2, 0)]).atan2(r[(0, 0)].hypot(r[(1, 0)]));
        let c = ty.cos();
        if c.abs() < 1e-12 {
            // Gimbal lock: θz is not defined on its own; put it all in θx.
            return [r[(0, 1)].atan2(r[(1, 1)]), ty, 0.0];
        }
        let tz = (r[(1, 0)] / c).atan2(r[(0, 0)] / c);
        let tx = (r[(2, 1)] / c).atan2(r[(2, 2)] / c);
        [tx, ty, tz]
    }
}

/// The weighted least-squares rigid motion mapping `p` onto `v` (Eq. 8–14), or `None` for
/// fewer than three pairs, mismatched lengths or zero total weight.
#[must_use]
pub fn fit_rigid_motion(p: &[[f64; 3]], v: &[[f64; 3]], w: Option<&[f64]>) -> Option<RigidMotion> {
    let n = p.len();
    if n < 3 || v.len() != n || w.is_some_and(|w| w.len() != n) {
        return None;
    }
    let weight = |i: usize| w.map_or(1.0, |w| w[i]);
    let total: f64 = (0..n).map(weight).sum();
    if total.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
        return None;
    }
    // Eq. 8–9: mean position vectors.
    let (mut p_bar, mut v_bar) = (Vector3::zeros(), Vector3::zeros());
    for i in 0..n {
        p_bar += Vector3::from(p[i]) * (weight(i) / total);
        v_bar += Vector3::from(v[i]) * (weight(i) / total);
    }
    // Eq. 10–11: cross-dispersion matrix of the centred clouds.
    let mut c = Matrix3::zeros();
    for i in 0..n {
        c += (Vector3::from(v[i]) - v_bar)
            * (Vector3::from(p[i]) - p_bar).transpose()
            * (weight(i) / total);
    }
    // Eq. 12–13.
    let svd = c.svd(true, true);
    let (u, vt) = (svd.u?, svd.v_t?);
    let d = (u * vt).determinant().signum();
    let rotation = u * Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, d)) * vt;
    // Eq. 14 (corrected): q = v̄ − R p̄.
    let translation = v_bar - rotation * p_bar;
    Some(RigidMotion {
        rotation,
        translation,
    })
}

/// The planar motion (rotation about z only) mapping `p` onto `v` in the least-squares sense,
/// with z offset the weighted mean height difference: the ground constraint of Sec. 4.2
/// imposed in the fit itself (not in the paper, which imposes it after the fact).
#[must_use]
pub fn fit_ground_motion(p: &[[f64; 3]], v: &[[f64; 3]], w: Option<&[f64]>) -> Option<RigidMotion> {
    let n = p.len();
    if n < 2 || v.len() != n || w.is_some_and(|w| w.len() != n) {
        return None;
    }
    let weight = |i: usize| w.map_or(1.0, |w| w[i]);
    let total: f64 = (0..n).map(weight).sum();
    if total.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
        return None;
    }
    let (mut pb, mut vb) = (Vector3::zeros(), Vector3::zeros());
    for i in 0..n {
        pb += Vector3::from(p[i]) * (weight(i) / total);
        vb += Vector3::from(v[i]) * (weight(i) / total);
    }
    let (mut dot, mut cross) = (0.0, 0.0);
    for i in 0..n {
        let (a, b) = (Vector3::from(p[i]) - pb, Vector3::from(v[i]) - vb);
        dot += weight(i) * (a.x * b.x + a.y * b.y);
        cross += weight(i) * (a.x * b.y - a.y * b.x);
    }
    if dot.abs() + cross.abs() < 1e-15 {
        return None;
    }
    let rotation =
        *nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), cross.atan2(dot)).matrix();
    Some(RigidMotion {
        rotation,
        translation: vb - rotation * pb,
    })
}
