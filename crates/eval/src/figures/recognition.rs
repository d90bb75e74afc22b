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
/// truth. Every column is on one scale, with a colour bar beside each panel: the class
/// posterior is the probability itself (0 to 1); the view posterior is `p · B` (B bins) on a
/// log scale from 1 (uniform: dark, the view says nothing, as for a round object) to B (all
/// the probability in one bin). A column scaled to its own maximum would paint a flat
/// posterior as bright as a certain one.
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
    let (w, h) = (1000u32 + BAR_COLUMN, 300 + 22 * classes.len() as u32);
    let mut buf = vec![0u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
        let (top, bottom) = root.split_vertically(40 + 22 * classes.len() as u32 + 30);
        let (top, top_bar) = top.split_horizontally(w - BAR_COLUMN);
        let (bottom, bottom_bar) = bottom.split_horizontally(w - BAR_COLUMN);
        colour_bar(
            &top_bar,
            "p(class)",
            &[(0.0, "0"), (0.5, "0.5"), (1.0, "1")],
        )
        .map_err(&err)?;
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
            c.class_posterior.iter().enumerate().map(move |(k, p)| {
                Rectangle::new(
                    [(i as i32, k as i32), (i as i32 + 1, k as i32 + 1)],
                    viridis(*p).filled(),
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
            let b = bins as f64;
            colour_bar(
                &bottom_bar,
                "p(view) × bins",
                &[
                    (0.0, "1".to_string()),
                    (0.5, format!("{:.0}", b.sqrt())),
                    (1.0, format!("{bins}")),
                ]
                .iter()
                .map(|(f, t)| (*f, t.as_str()))
                .collect::<Vec<_>>(),
            )
            .map_err(&err)?;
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
                let b = c.view_posterior.len().max(1) as f64;
                c.view_posterior.iter().enumerate().map(move |(k, p)| {
                    let (lo, hi) = (360.0 * k as f64 / b, 360.0 * (k + 1) as f64 / b);
                    Rectangle::new(
                        [(i as i32, lo), (i as i32 + 1, hi)],
                        viridis(view_shade(*p, b)).filled(),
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
            "white ring: the truth",
            (w as i32 - BAR_COLUMN as i32 - 150, 10),
            ("sans-serif", 13),
        ))
        .map_err(|e| err(e.to_string()))?;
        root.present().map_err(|e| err(e.to_string()))?;
    }
    write_rgb_png(path, w, h, &buf)
}

/// Width of the column right of each panel that holds its colour bar (pixels).
const BAR_COLUMN: u32 = 110;

/// Shade of a view bin holding probability `p` of `bins`: `ln(p · bins) / ln(bins)`, 0 at
/// the uniform probability (and below), 1 when the bin holds it all.
fn view_shade(p: f64, bins: f64) -> f64 {
    if bins <= 1.0 {
        return 1.0;
    }
    ((p * bins).max(1.0).ln() / bins.ln()).clamp(0.0, 1.0)
}

/// A vertical viridis bar from `ticks`' 0 (bottom) to 1 (top), labelled at each tick.
fn colour_bar(
    area: &DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>,
    label: &str,
    ticks: &[(f64, &str)],
) -> Result<(), String> {
    let e = |e: DrawingAreaErrorKind<_>| e.to_string();
    let (_, height) = area.dim_in_pixel();
    let (x, y0) = (8, 40);
    let h = (height as i32 - 90).max(40);
    area.draw(&Text::new(label.to_string(), (4, 14), ("sans-serif", 13)))
        .map_err(e)?;
    for k in 0..h {
        let c = viridis(1.0 - f64::from(k) / f64::from(h));
        area.draw(&Rectangle::new(
            [(x, y0 + k), (x + 16, y0 + k + 1)],
            c.filled(),
        ))
        .map_err(e)?;
    }
    area.draw(&Rectangle::new(
        [(x, y0), (x + 16, y0 + h)],
        BLACK.stroke_width(1),
    ))
    .map_err(e)?;
    for (f, t) in ticks {
        let ty = y0 + ((1.0 - f) * f64::from(h)) as i32;
        area.draw(&PathElement::new(vec![(x + 16, ty), (x + 21, ty)], BLACK))
            .map_err(e)?;
        area.draw(&Text::new(
            (*t).to_string(),
            (x + 25, ty - 7),
            ("sans-serif", 13),
        ))
        .map_err(e)?;
    }
    Ok(())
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_flat_view_posterior_is_dark_and_a_certain_one_bright() {
        assert_eq!(view_shade(1.0 / 36.0, 36.0), 0.0);
        assert_eq!(view_shade(0.001, 36.0), 0.0);
        assert!((view_shade(1.0, 36.0) - 1.0).abs() < 1e-12);
        assert!((view_shade(6.0 / 36.0, 36.0) - 0.5).abs() < 1e-12);

        // Two observations: a round object (flat view posterior, class sure) and one whose
        // view is certain (class unsure). The flat column must not be drawn bright.
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("r.png");
        let classes = vec!["a".to_string(), "b".to_string()];
        let mut certain = vec![0.0; 36];
        certain[9] = 1.0;
        let columns = [
            RecognitionColumn {
                class_posterior: vec![1.0, 0.0],
                true_class: Some(0),
                view_posterior: vec![1.0 / 36.0; 36],
                true_view: None,
            },
            RecognitionColumn {
                class_posterior: vec![0.5, 0.5],
                true_class: Some(1),
                view_posterior: certain,
                true_view: Some(1.6),
            },
        ];
        recognition_panels(&f, "t", &classes, &columns).unwrap();
        let dec = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&f).unwrap()));
        let mut reader = dec.read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size().unwrap()];
        let info = reader.next_frame(&mut buf).unwrap();
        assert_eq!(info.width, 1000 + BAR_COLUMN);
        let px = |x: u32, y: u32| {
            let i = 3 * (y * info.width + x) as usize;
            [buf[i], buf[i + 1], buf[i + 2]]
        };
        // Left column (the flat one), in the view panel: dark viridis; the bright yellow of
        // the certain bin appears only in the right column.
        let (x_left, x_right) = (300, 800);
        let rows = (info.height * 2 / 3)..(info.height - 60);
        assert!(
            rows.clone()
                .all(|y| px(x_left, y) == [68, 1, 84] || px(x_left, y)[0] > 200)
        );
        assert!(rows.clone().any(|y| px(x_right, y) == [253, 231, 37]));
        assert!(!rows.clone().any(|y| px(x_left, y) == [253, 231, 37]));
    }
}
