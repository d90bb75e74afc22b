//! The map seen from above with the ground-truth and the estimated trajectories: the first
//! figure a user looks at after a localization run.

use super::FigureError;
use super::map_canvas::{ESTIMATE, MapView, Mark, TRUTH, draw_map_figure, draw_pose};
use objloc_core::Se2;
use plotters::prelude::*;
use std::path::Path;

/// Heading arrows drawn along each trajectory, besides the first and the last pose.
const ARROWS_ALONG: usize = 8;

/// Draws the world of `view`, the ground truth (green) and the estimate (red) as polylines,
/// with heading arrows at the start, the end and `ARROWS_ALONG` poses between, so where
/// the filter started, where it went and where it ended can be read.
pub fn trajectory_map(
    path: &Path,
    title: &str,
    view: &MapView,
    truth: &[Se2],
    estimate: &[Se2],
) -> Result<(), FigureError> {
    let finite = |p: &&Se2| p.x.is_finite() && p.y.is_finite() && p.theta.is_finite();
    // Only what is drawn: a recording over a grid has no truth or no objects.
    let legend: Vec<(String, Mark)> = [
        (!truth.is_empty()).then(|| ("ground truth".to_string(), Mark::Arrow(TRUTH))),
        Some(("estimate".to_string(), Mark::Arrow(ESTIMATE))),
        (!view.objects.is_empty()).then(|| ("object (label: class)".to_string(), Mark::Outline)),
        Some(("wall".to_string(), Mark::Line(RGBColor(70, 70, 70)))),
    ]
    .into_iter()
    .flatten()
    .collect();
    draw_map_figure(
        path,
        title,
        view,
        None,
        &legend,
        |chart| {
            for (poses, color) in [(truth, TRUTH), (estimate, ESTIMATE)] {
                let kept: Vec<Se2> = poses.iter().filter(finite).copied().collect();
                let line = kept.iter().map(|p| (p.x, p.y));
                chart
                    .draw_series(LineSeries::new(line, color.stroke_width(2)))
                    .map_err(|e| e.to_string())?;
                let n = kept.len();
                let picks =
                    (0..=ARROWS_ALONG + 1).map(|k| k * n.saturating_sub(1) / (ARROWS_ALONG + 1));
                let mut last = usize::MAX;
                for i in picks {
                    if i != last && i < n {
                        let big = i == 0 || i + 1 == n;
                        draw_pose(chart, kept[i], color, if big { 26.0 } else { 16.0 })?;
                    }
                    last = i;
                }
            }
            Ok(())
        },
        |_, _| Ok(()),
    )
}
