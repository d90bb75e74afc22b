//! The particles over the map, with the truth and the estimate: GLSOR-3D's Fig. 6 and Fig. 9.

use super::FigureError;
use super::map_canvas::{ESTIMATE, TRUTH, draw_map_figure, draw_pose};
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
    draw_map_figure(path, title, map, false, |chart| {
        let dots = particles
            .iter()
            .map(|p| Circle::new((p[0], p[1]), 1, RGBColor(60, 60, 200).mix(0.35).filled()));
        chart.draw_series(dots).map_err(|e| e.to_string())?;
        for (pose, color) in [(truth, TRUTH), (estimate, ESTIMATE)] {
            if let Some(p) = pose {
                draw_pose(chart, p, color)?;
            }
        }
        Ok(())
    })
}
