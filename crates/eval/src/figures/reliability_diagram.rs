//! Recognition's reliability diagram: for each equal bin of the classifier's confidence
//! `p(c_predicted | d)`, how often its answers were right. A calibrated posterior follows the
//! diagonal; bars below it are over-confident, above it under-confident (Guo et al., ICML 2017,
//! Fig. 1). The number of views in each bin is printed above it.

use super::{FigureError, fail, register, series_legend, write_rgb_png};
use plotters::prelude::*;
use std::path::Path;

/// Draws one bar per bin: `accuracy[b]` over the confidence bin `[b/n, (b+1)/n)` with its
/// `mean_confidence[b]` marked, `views[b]` printed above (empty bins drawn as nothing);
/// `ece` is written in the title.
pub fn reliability_diagram(
    path: &Path,
    title: &str,
    accuracy: &[Option<f64>],
    mean_confidence: &[Option<f64>],
    views: &[usize],
    ece: Option<f64>,
) -> Result<(), FigureError> {
    register();
    let err = fail(path);
    let n = accuracy.len();
    if n == 0 || mean_confidence.len() != n || views.len() != n {
        return Err(err(format!(
            "{n} accuracies, {} confidences and {} counts: expected one of each per bin",
            mean_confidence.len(),
            views.len()
        )));
    }
    let (w, h) = (640u32, 600u32);
    let mut buf = vec![0u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
        let caption = match ece {
            Some(e) => format!("{title} (expected calibration error {e:.3})"),
            None => title.to_string(),
        };
        let mut chart = ChartBuilder::on(&root)
            .caption(caption, ("sans-serif", 18))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(55)
            .build_cartesian_2d(0f64..1f64, 0f64..1.3f64)
            .map_err(|e| err(e.to_string()))?;
        chart
            .configure_mesh()
            .x_desc("confidence p(predicted class | view)")
            .y_labels(14)
            .y_label_formatter(&|v| {
                if *v <= 1.0 + 1e-9 {
                    format!("{v:.1}")
                } else {
                    String::new()
                }
            })
            .y_desc("share classified right")
            .label_style(("sans-serif", 13))
            .draw()
            .map_err(|e| err(e.to_string()))?;
        let width = 1.0 / n as f64;
        let bar = RGBColor(70, 110, 200);
        for b in 0..n {
            let (lo, hi) = (b as f64 * width, (b + 1) as f64 * width);
            let Some(acc) = accuracy[b] else { continue };
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(lo + 0.08 * width, 0.0), (hi - 0.08 * width, acc)],
                    bar.filled(),
                )))
                .map_err(|e| err(e.to_string()))?;
            if let Some(c) = mean_confidence[b] {
                chart
                    .draw_series(std::iter::once(PathElement::new(
                        vec![(lo + 0.08 * width, c), (hi - 0.08 * width, c)],
                        RED.stroke_width(3),
                    )))
                    .map_err(|e| err(e.to_string()))?;
            }
            chart
                .draw_series(std::iter::once(Text::new(
                    views[b].to_string(),
                    (lo + 0.3 * width, (acc + 0.055).min(1.07)),
                    ("sans-serif", 13).into_font(),
                )))
                .map_err(|e| err(e.to_string()))?;
        }
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(0.0, 0.0), (1.0, 1.0)],
                BLACK.stroke_width(1),
            )))
            .map_err(|e| err(e.to_string()))?
            .label("calibrated")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(1)));
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(0.0, -1.0), (0.0, -1.0)],
                RED.stroke_width(3),
            )))
            .map_err(|e| err(e.to_string()))?
            .label("mean confidence in the bin")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED.stroke_width(3)));
        series_legend(&mut chart, SeriesLabelPosition::UpperLeft, 0.9).map_err(&err)?;
        root.present().map_err(|e| err(e.to_string()))?;
    }
    write_rgb_png(path, w, h, &buf)
}
