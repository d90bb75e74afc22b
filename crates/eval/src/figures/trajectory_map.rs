//! The map seen from above with the ground-truth and the estimated trajectories: the first
//! figure a user looks at after a localization run.

use super::map_canvas::{ESTIMATE, TRUTH, canvas_size, draw_objects, draw_pose};
use super::{FigureError, fail, register, write_rgb_png};
use objloc_core::Se2;
use objloc_core::object_map::ObjectMap;
use plotters::prelude::*;
use std::path::Path;

/// Draws `map`'s objects, the ground truth (green) and the estimate (red) as polylines, with
/// arrows at both ends of each, so where the filter started and where it ended can be read.
pub fn trajectory_map(
    path: &Path,
    title: &str,
    map: &ObjectMap,
    truth: &[Se2],
    estimate: &[Se2],
) -> Result<(), FigureError> {
    register();
    let err = fail(path);
    let b = map.bounds;
    let (px, py) = canvas_size(map);
    let mut buf = vec![0u8; (px * py * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (px, py)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(30)
            .y_label_area_size(40)
            .build_cartesian_2d(b.min[0]..b.max[0], b.min[1]..b.max[1])
            .map_err(|e| err(e.to_string()))?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("x (m)")
            .y_desc("y (m)")
            .label_style(("sans-serif", 12))
            .draw()
            .map_err(|e| err(e.to_string()))?;
        draw_objects(&mut chart, map).map_err(&err)?;
        for (poses, color, name) in [
            (truth, TRUTH, "ground truth"),
            (estimate, ESTIMATE, "estimate"),
        ] {
            let line = poses
                .iter()
                .filter(|p| p.x.is_finite() && p.y.is_finite())
                .map(|p| (p.x, p.y));
            chart
                .draw_series(LineSeries::new(line, color.stroke_width(2)))
                .map_err(|e| err(e.to_string()))?
                .label(name)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                });
            for p in [poses.first(), poses.last()].into_iter().flatten() {
                if p.x.is_finite() && p.y.is_finite() && p.theta.is_finite() {
                    draw_pose(&mut chart, *p, color).map_err(&err)?;
                }
            }
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .label_font(("sans-serif", 13))
            .draw()
            .map_err(|e| err(e.to_string()))?;
        root.present().map_err(|e| err(e.to_string()))?;
    }
    write_rgb_png(path, px, py, &buf)
}
