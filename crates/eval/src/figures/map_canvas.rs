//! What every top-down figure of a map shares: the canvas size from the map's bounds, the
//! objects drawn as labelled squares, and poses drawn as arrows.

use objloc_core::Se2;
use objloc_core::object_map::ObjectMap;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

/// A chart in map coordinates (metres).
pub(crate) type MapChart<'a, 'b> =
    ChartContext<'a, BitMapBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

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
