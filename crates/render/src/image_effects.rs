//! The depth errors a pixel cannot have on its own: they need the neighbours in the clean
//! z-buffer. Applied after rasterization and before the per-pixel [`crate::NoiseModel`]
//! (axial noise, grazing cut, dropout, quantization), which then measures each pixel's
//! *source*: the surface this pass says the pixel reports.
//!
//! - **Shadows** (`shadow`): no data where the projector (structured light) or the
//!   second imager (stereo), `baseline_m` to the camera's right, does not see the surface.
//! - **Lateral noise**: a pixel reports the surface of a neighbour offset by a Gaussian of
//!   σ_L(θ) = `lateral_sigma_px` + `lateral_sigma_angle`·θ/(π/2 − θ) pixels per axis, rounded
//!   (Nguyen, Izadi & Lovell 2012 fitted 0.8 + 0.035·θ/(π/2 − θ) px on the Kinect v1, θ the
//!   incidence angle): edges move by a pixel or so, frame to frame.
//! - **Flying pixels**: a pixel next to a disparity jump larger than `edge_disparity_px` (in the
//!   sensor's own pixels: the matching window straddles two surfaces there) reports, with
//!   probability `flying_pixel_prob`, an inverse depth drawn uniformly between its own and its
//!   neighbour's — a point floating between foreground and background.
//! - **Holes**: small discs of no data (specular, dark or too-oblique patches the pattern
//!   does not decode), `holes_per_mpx` per million sensor pixels, radius uniform in
//!   `hole_radius_px`.
//!
//! Sizes in pixels are the sensor's own (focal length `native_focal_px`), scaled to the
//! rendered image by `fx / native_focal_px`, so a half-resolution render sees the same
//! effects in metres. Every draw comes from seeded streams, one per row and effect, so a frame
//! depends only on the scene, the camera and the seed.

use crate::raster::{NONE, ZBuffer};
use crate::shadow::hidden_from_second_view;
use objloc_core::rng::{label, stream};
use rand::RngExt;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};
use std::f64::consts::FRAC_PI_2;

/// Sub-stream of [`label::SENSOR`] for this pass (the per-pixel noise uses 0).
const EFFECTS_STREAM: u64 = 1;
/// Per-effect sub-streams.
const LATERAL: u64 = 0;
const FLYING: u64 = 1;
const HOLES: u64 = 2;

/// The image-space effects of a depth sensor. [`ImageEffects::none`] (the default) turns
/// every one off, and the renderer then skips the pass.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ImageEffects {
    /// Focal length of the sensor's own depth image (pixels): the unit of the pixel sizes
    /// below.
    pub native_focal_px: f64,
    /// Offset of the projector or second imager along the camera's +x axis (metres); 0: no
    /// shadows and no flying pixels (no disparity to jump).
    pub baseline_m: f64,
    /// No data where the second view's image does not reach (a stereo pair's left band).
    pub bounded_second_view: bool,
    /// Constant part of the lateral σ_L (sensor pixels); 0 with `lateral_sigma_angle`: off.
    pub lateral_sigma_px: f64,
    /// Angular part of σ_L: `·θ/(π/2 − θ)` (sensor pixels).
    pub lateral_sigma_angle: f64,
    /// A disparity step larger than this between 4-neighbours is a discontinuity (sensor
    /// pixels).
    pub edge_disparity_px: f64,
    /// Probability that a pixel at a discontinuity is a flying pixel.
    pub flying_pixel_prob: f64,
    /// Holes per million sensor pixels (0 = off).
    pub holes_per_mpx: f64,
    /// Radius range of a hole (sensor pixels).
    pub hole_radius_px: [f64; 2],
}

impl Default for ImageEffects {
    fn default() -> Self {
        Self::none()
    }
}

impl ImageEffects {
    /// No image-space effect.
    #[must_use]
    pub const fn none() -> Self {
        ImageEffects {
            native_focal_px: 525.0,
            baseline_m: 0.0,
            bounded_second_view: false,
            lateral_sigma_px: 0.0,
            lateral_sigma_angle: 0.0,
            edge_disparity_px: 1.0,
            flying_pixel_prob: 0.0,
            holes_per_mpx: 0.0,
            hole_radius_px: [1.0, 3.0],
        }
    }

    /// Whether any effect is on.
    #[must_use]
    pub fn is_active(&self) -> bool {
        self.baseline_m > 0.0
            || self.lateral_sigma_px > 0.0
            || self.lateral_sigma_angle > 0.0
            || self.holes_per_mpx > 0.0
    }

    /// σ_L at incidence `theta` (sensor pixels).
    #[must_use]
    pub fn lateral_sigma(&self, theta: f64) -> f64 {
        let t = theta.clamp(0.0, 89f64.to_radians());
        self.lateral_sigma_px + self.lateral_sigma_angle * t / (FRAC_PI_2 - t)
    }
}

/// What the pass decided, per pixel: the pixel whose surface it reports ([`NONE`]: no data),
/// and a depth replacing that surface's (NaN: the surface's own).
#[derive(Default)]
pub(crate) struct EffectsBuffers {
    pub source: Vec<u32>,
    pub depth: Vec<f32>,
    hidden: Vec<bool>,
}

/// Runs the pass on the clean z-buffer `zb` of a camera with focal length `fx` (pixels).
pub(crate) fn apply(effects: &ImageEffects, zb: &ZBuffer, seed: u64, out: &mut EffectsBuffers) {
    let k = *zb.intrinsics();
    let (w, h) = (k.width as usize, k.height as usize);
    let n = w * h;
    out.source.clear();
    out.source.extend((0..n as u32).map(|i| {
        if zb.triangle[i as usize] == NONE {
            NONE
        } else {
            i
        }
    }));
    out.depth.clear();
    out.depth.resize(n, f32::NAN);
    out.hidden.clear();
    out.hidden.resize(n, false);
    let scale = k.fx / effects.native_focal_px.max(1e-9);
    if effects.baseline_m > 0.0 {
        let fb = k.fx * effects.baseline_m;
        for v in 0..h {
            let r = v * w..(v + 1) * w;
            hidden_from_second_view(
                &zb.inv_depth[r.clone()],
                fb,
                effects.bounded_second_view,
                &mut out.hidden[r],
            );
        }
    }
    let native_fb = effects.native_focal_px * effects.baseline_m;
    let has = |i: usize| zb.triangle[i] != NONE;
    let lateral = effects.lateral_sigma_px > 0.0 || effects.lateral_sigma_angle > 0.0;
    for v in 0..h {
        let mut fly_rng = stream(seed, &[label::SENSOR, EFFECTS_STREAM, FLYING, v as u64]);
        let mut lat_rng = stream(seed, &[label::SENSOR, EFFECTS_STREAM, LATERAL, v as u64]);
        let ry = (v as f64 - k.cy) / k.fy;
        for u in 0..w {
            let i = v * w + u;
            if !has(i) {
                continue;
            }
            if out.hidden[i] {
                out.source[i] = NONE;
                continue;
            }
            let iz = f64::from(zb.inv_depth[i]);
            if native_fb > 0.0 && effects.flying_pixel_prob > 0.0 {
                let neighbours = [
                    (u > 0).then(|| i - 1),
                    (u + 1 < w).then(|| i + 1),
                    (v > 0).then(|| i - w),
                    (v + 1 < h).then(|| i + w),
                ];
                let jump = neighbours
                    .into_iter()
                    .flatten()
                    .filter(|&j| has(j))
                    .map(|j| f64::from(zb.inv_depth[j]))
                    .max_by(|a, b| (a - iz).abs().total_cmp(&(b - iz).abs()));
                if let Some(other) =
                    jump.filter(|o| native_fb * (o - iz).abs() > effects.edge_disparity_px)
                    && fly_rng.random::<f64>() < effects.flying_pixel_prob
                {
                    let t: f64 = fly_rng.random();
                    out.depth[i] = (1.0 / (iz + t * (other - iz))) as f32;
                    continue;
                }
            }
            if lateral {
                let nrm = zb.normals[zb.triangle[i] as usize].map(f64::from);
                let rx = (u as f64 - k.cx) / k.fx;
                let cos =
                    (rx * nrm[0] + ry * nrm[1] + nrm[2]).abs() / (rx * rx + ry * ry + 1.0).sqrt();
                let sigma = effects.lateral_sigma(cos.clamp(0.0, 1.0).acos()) * scale;
                let du: f64 = lat_rng.sample(StandardNormal);
                let dv: f64 = lat_rng.sample(StandardNormal);
                let (su, sv) = (
                    (u as f64 + (sigma * du).round()).clamp(0.0, (w - 1) as f64) as usize,
                    (v as f64 + (sigma * dv).round()).clamp(0.0, (h - 1) as f64) as usize,
                );
                let j = sv * w + su;
                out.source[i] = if has(j) && !out.hidden[j] {
                    j as u32
                } else {
                    NONE
                };
            }
        }
    }
    if effects.holes_per_mpx > 0.0 {
        punch_holes(effects, scale, w, h, seed, &mut out.source);
    }
}

/// Clears discs of `source`: hole centres drawn per row, radii uniform in the range.
fn punch_holes(
    effects: &ImageEffects,
    scale: f64,
    w: usize,
    h: usize,
    seed: u64,
    source: &mut [u32],
) {
    // A rendered pixel covers 1/scale² sensor pixels.
    let p = (effects.holes_per_mpx * 1e-6 / (scale * scale)).min(1.0);
    let [r0, r1] = effects.hole_radius_px;
    for v in 0..h {
        let mut rng = stream(seed, &[label::SENSOR, EFFECTS_STREAM, HOLES, v as u64]);
        for u in 0..w {
            if rng.random::<f64>() >= p {
                continue;
            }
            let r = ((r0 + (r1 - r0).max(0.0) * rng.random::<f64>()) * scale).max(0.5);
            let ri = r.ceil() as i64;
            for dv in -ri..=ri {
                for du in -ri..=ri {
                    let (x, y) = (u as i64 + du, v as i64 + dv);
                    if x < 0 || y < 0 || x >= w as i64 || y >= h as i64 {
                        continue;
                    }
                    if ((du * du + dv * dv) as f64) <= r * r {
                        source[y as usize * w + x as usize] = NONE;
                    }
                }
            }
        }
    }
}
