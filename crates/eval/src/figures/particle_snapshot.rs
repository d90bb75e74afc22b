//! The particles over the map, with the truth and the estimate: GLSOR-3D's Fig. 6 and Fig. 9.

use super::map_canvas::{ESTIMATE, TRUTH, canvas_size, draw_objects, draw_pose};
use super::{FigureError, fail, register, write_rgb_png};
use objloc_core::Se2;
use objloc_core::object_map::ObjectMap;
use plotters::prelude::*;
use std::path::Path;

/// The map's objects (squares, labelled by class), particles (dots), the true pose (green
/// arrow) and the estimate (red arrow), seen from above.
pub fn particle_snapshot(
    path: &Path,
    title: &str,
    map: &ObjectMap,
    particles: &[[f64; 2]],
    truth: Option<Se2>,
    estimate: Option<Se2>,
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
            .label_style(("sans-serif", 12))
            .draw()
            .map_err(|e| err(e.to_string()))?;
        let dots = particles
            .iter()
            .map(|p| Circle::new((p[0], p[1]), 1, RGBColor(60, 60, 200).mix(0.35).filled()));
        chart.draw_series(dots).map_err(|e| err(e.to_string()))?;
        draw_objects(&mut chart, map).map_err(&err)?;
        for (pose, color) in [(truth, TRUTH), (estimate, ESTIMATE)] {
            if let Some(p) = pose {
                draw_pose(&mut chart, p, color).map_err(&err)?;
            }
        }
        root.present().map_err(|e| err(e.to_string()))?;
    }
    write_rgb_png(path, px, py, &buf)
}
