//! What every top-down figure of a map shares: the canvas size from the map's bounds, the
//! objects drawn as labelled squares, and poses drawn as arrows.

use super::{FigureError, fail, register, write_rgb_png};
use objloc_core::Se2;
use objloc_core::object_map::ObjectMap;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use std::path::Path;

/// A chart in map coordinates (metres).
pub(crate) type MapChart<'a, 'b> =
    ChartContext<'a, BitMapBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Draws a top-down figure of `map` into the PNG `path`: the caption, the axes in metres and
/// the objects, then whatever `draw` adds on top, then the legend of its labelled series if
/// `legend`.
pub(crate) fn draw_map_figure(
    path: &Path,
    title: &str,
    map: &ObjectMap,
    legend: bool,
    draw: impl FnOnce(&mut MapChart<'_, '_>) -> Result<(), String>,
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
        draw(&mut chart).map_err(&err)?;
        if legend {
            draw_legend(&mut chart).map_err(&err)?;
        }
        root.present().map_err(|e| err(e.to_string()))?;
    }
    write_rgb_png(path, px, py, &buf)
}

/// The legend box every figure with named series uses.
pub(crate) fn draw_legend<'a, 'b: 'a>(chart: &mut MapChart<'a, 'b>) -> Result<(), String> {
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .label_font(("sans-serif", 13))
        .draw()
        .map_err(|e| e.to_string())
}

/// Pixel size of a figure 700 px wide that keeps the map's aspect ratio (plus the caption).
pub(crate) fn canvas_size(map: &ObjectMap) -> (u32, u32) {
    let b = map.bounds;
    let (w, h) = (b.max[0] - b.min[0], b.max[1] - b.min[1]);
    let px = 700u32;
    let py = ((f64::from(px) * h / w.max(1e-9)) as u32).clamp(200, 1400) + 40;
    (px, py)
}

/// The map's objects as black squares of their footprint radius, labelled by class.
pub(crate) fn draw_objects(chart: &mut MapChart<'_, '_>, map: &ObjectMap) -> Result<(), String> {
    for o in &map.objects {
        let r = o.radius.unwrap_or(0.15).max(0.1);
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(o.x - r, o.y - r), (o.x + r, o.y + r)],
                BLACK.stroke_width(2),
            )))
            .map_err(|e| e.to_string())?;
        chart
            .draw_series(std::iter::once(Text::new(
                o.class.clone(),
                (o.x - r, o.y + r + 0.05),
                ("sans-serif", 12),
            )))
            .map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// A pose as a dot with a 0.4 m heading arrow.
pub(crate) fn draw_pose(
    chart: &mut MapChart<'_, '_>,
    p: Se2,
    color: RGBColor,
) -> Result<(), String> {
    let tip = (p.x + 0.4 * p.theta.cos(), p.y + 0.4 * p.theta.sin());
    chart
        .draw_series(std::iter::once(PathElement::new(
            vec![(p.x, p.y), tip],
            color.stroke_width(3),
        )))
        .map_err(|e| e.to_string())?;
    chart
        .draw_series(std::iter::once(Circle::new((p.x, p.y), 5, color.filled())))
        .map_err(|e| e.to_string())?;
    Ok(())
}

/// The green of the truth and the red of the estimate, in every figure.
pub(crate) const TRUTH: RGBColor = RGBColor(20, 150, 20);
/// See [`TRUTH`].
pub(crate) const ESTIMATE: RGBColor = RGBColor(210, 30, 30);
