//! The map seen from above with the ground-truth and the estimated trajectories: the first
//! figure a user looks at after a localization run.

use super::FigureError;
use super::map_canvas::{ESTIMATE, TRUTH, draw_map_figure, draw_pose};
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
    let finite = |p: &&Se2| p.x.is_finite() && p.y.is_finite() && p.theta.is_finite();
    draw_map_figure(path, title, map, true, |chart| {
        for (poses, color, name) in [
            (truth, TRUTH, "ground truth"),
            (estimate, ESTIMATE, "estimate"),
        ] {
            let line = poses.iter().filter(finite).map(|p| (p.x, p.y));
            chart
                .draw_series(LineSeries::new(line, color.stroke_width(2)))
                .map_err(|e| e.to_string())?
                .label(name)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                });
            for p in [poses.first(), poses.last()]
                .into_iter()
                .flatten()
                .filter(finite)
            {
                draw_pose(chart, *p, color)?;
            }
        }
        Ok(())
    })
}
