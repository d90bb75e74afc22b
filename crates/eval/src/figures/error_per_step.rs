//! Error against step for several series: GLSOR-3D's Fig. 7.

use super::{FigureError, PALETTE, Series, fail, register, series_legend, write_rgb_png};
use plotters::prelude::*;
use std::path::Path;

/// Two stacked charts, position and heading error per step, one line per series.
pub fn error_per_step(
    path: &Path,
    title: &str,
    position: &[Series],
    heading: &[Series],
) -> Result<(), FigureError> {
    register();
    let err = fail(path);
    let (w, h) = (900u32, 700u32);
    let mut buf = vec![0u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
        let (top, bottom) = root.split_vertically(350);
        for (area, series, label) in [
            (top, position, "position error (m)"),
            (bottom, heading, "heading error (°)"),
        ] {
            let steps = series
                .iter()
                .map(|s| s.values.len())
                .max()
                .unwrap_or(1)
                .max(2);
            let ymax = series
                .iter()
                .flat_map(|s| s.values.iter().copied())
                .filter(|v| v.is_finite())
                .fold(0.0f64, f64::max)
                .max(1e-3)
                * 1.05;
            let mut chart = ChartBuilder::on(&area)
                .caption(
                    if label.starts_with("position") {
                        title
                    } else {
                        ""
                    },
                    ("sans-serif", 20),
                )
                .margin(10)
                .x_label_area_size(35)
                .y_label_area_size(55)
                .build_cartesian_2d(0f64..(steps - 1) as f64, 0f64..ymax)
                .map_err(|e| err(e.to_string()))?;
            chart
                .configure_mesh()
                .x_desc("step")
                .y_desc(label)
                .label_style(("sans-serif", 13))
                .draw()
                .map_err(|e| err(e.to_string()))?;
            for (i, s) in series.iter().enumerate() {
                let color = PALETTE[i % PALETTE.len()];
                let points = s
                    .values
                    .iter()
                    .enumerate()
                    .filter(|(_, v)| v.is_finite())
                    .map(|(t, v)| (t as f64, *v));
                chart
                    .draw_series(LineSeries::new(points, color.stroke_width(2)))
                    .map_err(|e| err(e.to_string()))?
                    .label(s.name.clone())
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                    });
            }
            series_legend(&mut chart, SeriesLabelPosition::UpperRight, 0.85).map_err(&err)?;
        }
        root.present().map_err(|e| err(e.to_string()))?;
    }
    write_rgb_png(path, w, h, &buf)
}
