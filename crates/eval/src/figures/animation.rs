//! The particle cloud over a run as an animated PNG (APNG, which every current browser plays
//! in an `<img>` and which stays a valid still PNG elsewhere): one frame per snapshot, the
//! whole map, particles coloured by weight, the truth's path so far and both poses.

use super::belief::weight_colour;
use super::map_canvas::{ESTIMATE, MapView, Mark, TRUTH, draw_pose, render_map_figure};
use super::{FigureError, fail};
use objloc_core::Se2;
use objloc_pf::Particles;
use plotters::prelude::*;
use std::path::Path;

/// One frame of the animation.
#[derive(Debug, Clone)]
pub struct AnimationFrame {
    /// The step shown.
    pub step: usize,
    /// The particles after that step.
    pub particles: Particles,
    /// The true pose, when known.
    pub truth: Option<Se2>,
    /// The estimate.
    pub estimate: Option<Se2>,
}

/// Writes the frames as an APNG that loops forever, `delay_ms` per frame (the last held
/// three times as long); `truth_path` is drawn up to each frame's step.
pub fn particle_animation(
    path: &Path,
    title: &str,
    view: &MapView,
    frames: &[AnimationFrame],
    truth_path: &[Se2],
    delay_ms: u16,
) -> Result<(), FigureError> {
    let err = fail(path);
    if frames.is_empty() {
        return Err(err("no frames".into()));
    }
    let legend = [
        (
            "particle (by weight)".to_string(),
            Mark::Dot(weight_colour(1.0)),
        ),
        ("true path so far".to_string(), Mark::Line(TRUTH)),
        ("ground truth".to_string(), Mark::Arrow(TRUTH)),
        ("estimate".to_string(), Mark::Arrow(ESTIMATE)),
    ];
    let mut rendered = Vec::with_capacity(frames.len());
    for f in frames {
        let p = &f.particles;
        let top = p.weight.iter().copied().fold(f64::MIN_POSITIVE, f64::max);
        let mut order: Vec<usize> = (0..p.len()).collect();
        order.sort_by(|&a, &b| p.weight[a].total_cmp(&p.weight[b]));
        let caption = format!("{title}: step {}", f.step);
        rendered.push(render_map_figure(
            path,
            &caption,
            view,
            None,
            &legend,
            |chart| {
                let so_far = truth_path.iter().take(f.step + 1).map(|q| (q.x, q.y));
                chart
                    .draw_series(LineSeries::new(so_far, TRUTH.mix(0.5).stroke_width(2)))
                    .map_err(|e| e.to_string())?;
                chart
                    .draw_series(order.iter().map(|&i| {
                        Circle::new(
                            (p.x[i], p.y[i]),
                            2,
                            weight_colour(p.weight[i] / top).filled(),
                        )
                    }))
                    .map_err(|e| e.to_string())?;
                for (pose, color) in [(f.truth, TRUTH), (f.estimate, ESTIMATE)] {
                    if let Some(q) = pose {
                        draw_pose(chart, q, color, 24.0)?;
                    }
                }
                Ok(())
            },
            |_, _| Ok(()),
        )?);
    }
    let (w, h) = (rendered[0].0, rendered[0].1);
    let mut bytes = Vec::new();
    {
        let png_err = |e: png::EncodingError| err(e.to_string());
        let mut enc = png::Encoder::new(&mut bytes, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_animated(rendered.len() as u32, 0)
            .map_err(png_err)?;
        let mut writer = enc.write_header().map_err(png_err)?;
        for (k, (_, _, buf)) in rendered.iter().enumerate() {
            let hold = if k + 1 == rendered.len() { 3 } else { 1 };
            writer
                .set_frame_delay(delay_ms.saturating_mul(hold), 1000)
                .map_err(png_err)?;
            writer.write_image_data(buf).map_err(png_err)?;
        }
        writer.finish().map_err(png_err)?;
    }
    objloc_core::error::write_atomic(path, &bytes).map_err(|e| err(e.to_string()))
}
