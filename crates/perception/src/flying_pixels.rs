//! Flying pixels removed before segmentation: depth-sensor returns that float between a
//! foreground and a background surface, where the sensor's matching window straddled both.
//!
//! Two 4-neighbouring pixels belong to one surface only if their depths differ by no more than
//! that surface could make them: seen at incidence α, a surface at depth z changes depth by
//! about `z/f·tan α` per pixel, and the sensor returns nothing beyond its `max_incidence_deg`
//! (α ≤ 85° here), so a larger step — beyond the depth noise, `sigmas` measured spreads
//! ([`NoiseModel::spread`]: σ(z) and the quantization step) — is a jump between surfaces.
//! Neighbours without data (dropout, holes, shadows) say nothing either way. A pixel joined to
//! no neighbour, or with jumps on two sides and joined on at most one, floats between surfaces:
//! a flying pixel, dropped. A real edge pixel is joined along the edge and inwards, a corner on
//! two sides, and a one-pixel-wide leg along its length, so all stay (a leg's tip goes).
//! Left unremoved, chains of flying pixels bridge an object to the wall or the object behind
//! it and region growing merges them.
//!
//! That 4-neighbour test misses a flying pixel joined to a neighbouring flying pixel: two of
//! them side by side across an edge (the sensor makes them on both sides of a disparity jump)
//! are each joined on two sides and survive, and the chain *surface – flying – flying –
//! surface* joins the two surfaces. The sensor's model says what such a pixel is: its inverse
//! depth lies between a nearer and a farther surface it borders. So a pixel is also dropped
//! when, within the region-growing window (the pixels it could be joined to), it jumps to a
//! nearer pixel **and** to a farther one, a jump between pixels `k` apart allowing `k`
//! steepest-surface steps (the same test, scaled by the distance). A real edge pixel jumps only
//! one way (a foreground edge to the farther background, a background edge to the nearer
//! foreground), a thin leg only to the farther side, a steep surface not at all; only a pixel
//! that sits between two surfaces, on neither, goes.

use objloc_mesh::DepthImage;
use objloc_render::NoiseModel;
use serde::{Deserialize, Serialize};

/// Settings of the flying-pixel filter.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FlyingPixelConfig {
    /// `Some(true)`: always filter; `Some(false)`: never; `None` (default): when the noise model
    /// says the sensor makes flying pixels ([`objloc_render::ImageEffects::flying_pixel_prob`]).
    pub enabled: Option<bool>,
    /// A pixel joined to fewer 4-neighbours than this is attached to no surface.
    pub min_joined: usize,
    /// ... and one with at least this many jumps is a flying pixel unless it is joined to more
    /// than `min_joined` neighbours.
    pub min_jumps: usize,
    /// Depth noise allowed on top of the steepest surface's step, in spreads.
    pub sigmas: f64,
}

impl Default for FlyingPixelConfig {
    fn default() -> Self {
        FlyingPixelConfig {
            enabled: None,
            min_joined: 1,
            min_jumps: 2,
            sigmas: 3.0,
        }
    }
}

impl FlyingPixelConfig {
    /// Whether the filter runs for a sensor with `noise`.
    #[must_use]
    pub fn applies(&self, noise: &NoiseModel) -> bool {
        self.enabled.unwrap_or(noise.image.flying_pixel_prob > 0.0)
    }
}

/// `depth` without its flying pixels (focal length `fx` pixels), and how many were dropped.
/// `window` is the neighbourhood half-size (pixels) of the region growing that follows
/// ([`crate::segmentation::SegmentationConfig::window`]); 0 turns the window test off.
#[must_use]
pub fn remove_flying_pixels(
    depth: &DepthImage,
    fx: f64,
    noise: &NoiseModel,
    cfg: &FlyingPixelConfig,
    window: usize,
) -> (DepthImage, usize) {
    let (w, h) = (depth.width as usize, depth.height as usize);
    let slope = noise.max_incidence_deg.clamp(0.0, 85.0).to_radians().tan() / fx;
    let z: Vec<f64> = depth.data.iter().map(|&d| f64::from(d)).collect();
    let valid = |i: usize| z[i] > 0.0 && z[i].is_finite();
    let spread2: Vec<f64> = z
        .iter()
        .map(|&d| {
            if d > 0.0 && d.is_finite() {
                noise.spread(d).powi(2)
            } else {
                0.0
            }
        })
        .collect();
    // Pixels `k` apart (Chebyshev) on one surface differ by at most `k` steepest steps and the
    // noise; a larger difference is a jump between surfaces.
    let jump = |i: usize, j: usize, k: f64| {
        (z[i] - z[j]).abs()
            > slope * k * z[i].max(z[j]) + cfg.sigmas * (spread2[i] + spread2[j]).sqrt()
    };
    let win = window as i64;
    let mut out = depth.clone();
    let mut dropped = 0;
    for v in 0..h {
        for u in 0..w {
            let i = v * w + u;
            if !valid(i) {
                continue;
            }
            let sides = [
                (u > 0).then(|| i - 1),
                (u + 1 < w).then(|| i + 1),
                (v > 0).then(|| i - w),
                (v + 1 < h).then(|| i + w),
            ];
            let (mut smooth, mut jumps) = (0, 0);
            for j in sides.into_iter().flatten() {
                if valid(j) {
                    if jump(i, j, 1.0) {
                        jumps += 1;
                    } else {
                        smooth += 1;
                    }
                }
            }
            let flying = smooth < cfg.min_joined
                || (jumps >= cfg.min_jumps && smooth <= cfg.min_joined)
                || (win > 0 && between(u, v, w, h, win, &z, &valid, &jump));
            if flying {
                out.data[i] = 0.0;
                dropped += 1;
            }
        }
    }
    (out, dropped)
}

/// Whether pixel `(u, v)` jumps both to a nearer and to a farther pixel within `win` of it.
#[allow(clippy::too_many_arguments)]
fn between(
    u: usize,
    v: usize,
    w: usize,
    h: usize,
    win: i64,
    z: &[f64],
    valid: &impl Fn(usize) -> bool,
    jump: &impl Fn(usize, usize, f64) -> bool,
) -> bool {
    let i = v * w + u;
    let (mut nearer, mut farther) = (false, false);
    for dv in -win..=win {
        let y = v as i64 + dv;
        if y < 0 || y >= h as i64 {
            continue;
        }
        for du in -win..=win {
            let x = u as i64 + du;
            if x < 0 || x >= w as i64 {
                continue;
            }
            let j = y as usize * w + x as usize;
            if j == i || !valid(j) || !jump(i, j, du.abs().max(dv.abs()) as f64) {
                continue;
            }
            if z[j] < z[i] {
                nearer = true;
            } else {
                farther = true;
            }
            if nearer && farther {
                return true;
            }
        }
    }
    false
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_pixel_between_two_surfaces_goes_and_edges_and_thin_legs_stay() {
        // 7 × 5: background at 3 m, a foreground column (a leg) at 1.5 m at u = 2, and one
        // pixel at 2.2 m beside it at (4, 2).
        let mut d = DepthImage::new(7, 5);
        d.data.fill(3.0);
        for v in 0..5 {
            d.data[v * 7 + 2] = 1.5;
        }
        d.data[2 * 7 + 4] = 2.2;
        let noise = NoiseModel::default();
        let (out, n) = remove_flying_pixels(&d, 262.5, &noise, &FlyingPixelConfig::default(), 2);
        // The flying pixel and the leg's two ends (cut by the image border: a tip) go.
        assert_eq!(n, 3);
        assert_eq!(out.data[2 * 7 + 4], 0.0);
        assert!((1..4).all(|v| out.data[v * 7 + 2] == 1.5), "the leg stays");
        // The background beside the flying pixel stays: it is joined above and below.
        assert!(out.data[2 * 7 + 3] == 3.0 && out.data[2 * 7 + 5] == 3.0);
        // An isolated return goes.
        let mut lone = DepthImage::new(7, 5);
        lone.data[2 * 7 + 3] = 2.0;
        assert_eq!(
            remove_flying_pixels(&lone, 262.5, &noise, &FlyingPixelConfig::default(), 2).1,
            1
        );
        // A flat frame loses nothing.
        let mut flat = DepthImage::new(7, 5);
        flat.data.fill(2.0);
        assert_eq!(
            remove_flying_pixels(&flat, 262.5, &noise, &FlyingPixelConfig::default(), 2).1,
            0
        );
    }
}
