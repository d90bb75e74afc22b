//! Figures like Fig. 4(b) of GLSOR-3D: one model's descriptors as image rows ordered by view
//! angle (red hot, blue cold), and the view-by-view distance matrix whose diagonal band shows
//! that PVHK changes smoothly with the view angle. Written with the `png` crate directly.

use crate::{ObjectModel, PvhkError, rho};
use objloc_core::FormatError;
use std::path::Path;

/// Writes the descriptors of `model` as an RGB PNG: row i is view i (angles increase
/// downwards), column j is boundary sample j, colour is the value on a jet map over the
/// model's value range. Cells are scaled up to make the image about 400 px wide.
pub fn write_model_image(model: &ObjectModel, path: &Path) -> Result<(), PvhkError> {
    let rows: Vec<&[f64]> = model
        .views
        .iter()
        .map(|v| v.descriptor.values.as_slice())
        .collect();
    write_heatmap(&rows, path)
}

/// Writes the matrix `ρ(d_i, d_j)` between all stored views of `model` (dark red = far).
pub fn write_distance_matrix_image(model: &ObjectModel, path: &Path) -> Result<(), PvhkError> {
    let d: Vec<Vec<f64>> = model
        .views
        .iter()
        .map(|a| {
            model
                .views
                .iter()
                .map(|b| rho(&a.descriptor, &b.descriptor, &model.distance))
                .collect()
        })
        .collect();
    let rows: Vec<&[f64]> = d.iter().map(Vec::as_slice).collect();
    write_heatmap(&rows, path)
}

fn write_heatmap(rows: &[&[f64]], path: &Path) -> Result<(), PvhkError> {
    let (h, w) = (rows.len(), rows.first().map_or(0, |r| r.len()));
    if h == 0 || w == 0 || rows.iter().any(|r| r.len() != w) {
        return Err(FormatError::file(path, "nothing to draw: no rows or ragged rows").into());
    }
    let (sx, sy) = ((400 / w).clamp(1, 16), (400 / h).clamp(1, 16));
    let (lo, hi) = rows
        .iter()
        .flat_map(|r| r.iter())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
    let span = if hi > lo { hi - lo } else { 1.0 };
    let (pw, ph) = (w * sx, h * sy);
    let mut pixels = Vec::with_capacity(pw * ph * 3);
    for row in rows {
        let line: Vec<u8> = row
            .iter()
            .flat_map(|&x| std::iter::repeat_n(jet((x - lo) / span), sx))
            .flatten()
            .collect();
        for _ in 0..sy {
            pixels.extend_from_slice(&line);
        }
    }
    let mut bytes = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut bytes, pw as u32, ph as u32);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let err = |e: png::EncodingError| FormatError::file(path, format!("PNG encoding: {e}"));
        let mut writer = enc.write_header().map_err(err)?;
        writer.write_image_data(&pixels).map_err(err)?;
    }
    Ok(objloc_core::error::write_atomic(path, &bytes)?)
}

/// The jet colour map: 0 → dark blue, 0.5 → green-yellow, 1 → dark red.
#[must_use]
pub fn jet(x: f64) -> [u8; 3] {
    let x = if x.is_finite() {
        x.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let ch = |c: f64| ((1.5 - (4.0 * x - c).abs()).clamp(0.0, 1.0) * 255.0).round() as u8;
    [ch(3.0), ch(2.0), ch(1.0)]
}
