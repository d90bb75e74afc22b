//! Recognition at a glance: for each observation (a column), the class posterior over the
//! map's classes and, for its true class, the view-angle posterior, with the truth marked,
//! so a reader sees which observations the models recognized and from where.

use super::belief::viridis;
use super::{FigureError, fail, register, write_rgb_png};
use plotters::prelude::*;
use std::path::Path;

/// What the models say about one observation.
#[derive(Debug, Clone, PartialEq)]
pub struct RecognitionColumn {
    /// `p(c | d)` over the classes (uniform prior), summing to 1.
    pub class_posterior: Vec<f64>,
    /// The class of the object that produced the observation.
    pub true_class: Option<usize>,
    /// `p(v | d, c_true)` on bins equally spaced over `[0, 2π)`, summing to 1 (empty without
    /// a true class).
    pub view_posterior: Vec<f64>,
    /// The true view angle (radians, `[0, 2π)`).
    pub true_view: Option<f64>,
}

/// Two heat maps over the observations: class posterior (rows: `classes`) and view-angle
/// posterior of the true class (rows: view angle, 0° at the bottom); white rings mark the
/// truth. Each column is scaled to its own maximum.
pub fn recognition_panels(
    path: &Path,
    title: &str,
    classes: &[String],
    columns: &[RecognitionColumn],
) -> Result<(), FigureError> {
    register();
    let err = fail(path);
    if columns.is_empty() || classes.is_empty() {
        return Err(err("no observations with descriptors to draw".into()));
    }
    if let Some(i) = columns
        .iter()
        .position(|c| c.class_posterior.len() != classes.len())
    {
        return Err(err(format!(
            "observation {i} has {} class probabilities for {} classes",
            columns[i].class_posterior.len(),
            classes.len()
        )));
    }
    let n = columns.len();
    let bins = columns
        .iter()
        .map(|c| c.view_posterior.len())
        .max()
        .unwrap_or(0);
    let (w, h) = (1000u32, 300 + 22 * classes.len() as u32);
    let mut buf = vec![0u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
        let (top, bottom) = root.split_vertically(40 + 22 * classes.len() as u32 + 30);
        let mut chart = ChartBuilder::on(&top)
            .caption(title, ("sans-serif", 18))
            .margin(8)
            .x_label_area_size(24)
            .y_label_area_size(120)
            .build_cartesian_2d(0..n as i32, 0..classes.len() as i32)
            .map_err(|e| err(e.to_string()))?;
        chart
            .configure_mesh()
            .disable_mesh()
            .y_labels(classes.len())
            .y_label_formatter(&|v| classes.get(*v as usize).cloned().unwrap_or_default())
            .label_style(("sans-serif", 13))
            .y_desc("class posterior")
            .draw()
            .map_err(|e| err(e.to_string()))?;
        let cells = columns.iter().enumerate().flat_map(|(i, c)| {
            let top = c
                .class_posterior
                .iter()
                .copied()
                .fold(f64::MIN_POSITIVE, f64::max);
            c.class_posterior.iter().enumerate().map(move |(k, p)| {
                Rectangle::new(
                    [(i as i32, k as i32), (i as i32 + 1, k as i32 + 1)],
                    viridis(p / top).filled(),
                )
            })
        });
        chart.draw_series(cells).map_err(|e| err(e.to_string()))?;
        let half = cell_half(&chart, n);
        let truth = columns.iter().enumerate().filter_map(|(i, c)| {
            c.true_class.map(|k| {
                EmptyElement::at((i as i32, k as i32 + 1))
                    + Circle::new((half, 10), 4, WHITE.stroke_width(2))
            })
        });
        chart.draw_series(truth).map_err(|e| err(e.to_string()))?;
        if bins > 0 {
            let mut chart = ChartBuilder::on(&bottom)
                .margin(8)
                .x_label_area_size(40)
                .y_label_area_size(120)
                .build_cartesian_2d(0..n as i32, 0f64..360.0)
                .map_err(|e| err(e.to_string()))?;
            chart
                .configure_mesh()
                .disable_mesh()
                .x_desc("observation (in the order of the run)")
                .y_desc("view angle of the true class (°)")
                .y_labels(5)
                .label_style(("sans-serif", 13))
                .draw()
                .map_err(|e| err(e.to_string()))?;
            let cells = columns.iter().enumerate().flat_map(|(i, c)| {
                let top = c
                    .view_posterior
                    .iter()
                    .copied()
                    .fold(f64::MIN_POSITIVE, f64::max);
                let b = c.view_posterior.len().max(1) as f64;
                c.view_posterior.iter().enumerate().map(move |(k, p)| {
                    let (lo, hi) = (360.0 * k as f64 / b, 360.0 * (k + 1) as f64 / b);
                    Rectangle::new(
                        [(i as i32, lo), (i as i32 + 1, hi)],
                        viridis(p / top).filled(),
                    )
                })
            });
            chart.draw_series(cells).map_err(|e| err(e.to_string()))?;
            let half = cell_half(&chart, n);
            let truth = columns.iter().enumerate().filter_map(|(i, c)| {
                c.true_view.map(|v| {
                    EmptyElement::at((i as i32, v.to_degrees().rem_euclid(360.0)))
                        + Circle::new((half, 0), 4, WHITE.stroke_width(2))
                })
            });
            chart.draw_series(truth).map_err(|e| err(e.to_string()))?;
        }
        root.draw(&Text::new(
            "colour: probability, each column scaled to its maximum (yellow); white ring: the truth",
            (130, h as i32 - 18),
            ("sans-serif", 13),
        ))
        .map_err(|e| err(e.to_string()))?;
        root.present().map_err(|e| err(e.to_string()))?;
    }
    write_rgb_png(path, w, h, &buf)
}

/// Half a column's width in pixels, to centre the truth marks.
fn cell_half<X, Y>(chart: &ChartContext<'_, BitMapBackend<'_>, Cartesian2d<X, Y>>, n: usize) -> i32
where
    X: plotters::coord::ranged1d::Ranged,
    Y: plotters::coord::ranged1d::Ranged,
{
    let r = chart.plotting_area().get_pixel_range().0;
    ((r.end - r.start) / (2 * n.max(1) as i32)).max(1)
}
