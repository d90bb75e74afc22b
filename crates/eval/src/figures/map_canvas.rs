//! What every top-down figure of a map shares: the world as a reader recognizes it (walls,
//! each object's outline turned by its heading, class labels placed clear of the outlines),
//! poses as arrows with heads, and a legend in a column of its own beside the data.

use super::{FigureError, fail, register, write_rgb_png};
use objloc_core::Se2;
use objloc_core::object_map::ObjectMap;
use objloc_core::occupancy_grid::{Cell, OccupancyGrid};
use objloc_render::ClassMeshes;
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use std::path::Path;

/// A chart in map coordinates (metres).
pub(crate) type MapChart<'a, 'b> =
    ChartContext<'a, BitMapBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// A drawing area in pixels.
pub(crate) type Pixels<'b> = DrawingArea<BitMapBackend<'b>, Shift>;

/// One object as drawn: its class and its footprint outline in the map frame.
#[derive(Debug, Clone, PartialEq)]
pub struct ObjectOutline {
    /// Class name, the label.
    pub class: String,
    /// Corners of the footprint (metres, map frame), in order.
    pub outline: Vec<[f64; 2]>,
}

/// The world of a top-down figure: bounds, walls, occupied grid cells and object outlines.
#[derive(Debug, Clone, PartialEq)]
pub struct MapView {
    /// Lower-left and upper-right corners (metres).
    pub bounds: [[f64; 2]; 2],
    /// Closed wall polylines: the map's free-space polygons, or its bounds.
    pub walls: Vec<Vec<[f64; 2]>>,
    /// Centres of the occupied cells of an occupancy grid, and the cell side.
    pub occupied: Option<(Vec<[f64; 2]>, f64)>,
    /// The objects.
    pub objects: Vec<ObjectOutline>,
}

/// Side of the square drawn for an object without a radius (metres).
const POINT_OBJECT_HALF_SIDE: f64 = 0.15;

impl MapView {
    /// The view of `map`: every object a square of its footprint radius turned by its heading,
    /// walls along the free-space polygons (or the bounds).
    #[must_use]
    pub fn new(map: &ObjectMap) -> MapView {
        let b = map.bounds;
        let walls = match &map.free_space {
            Some(polys) if !polys.is_empty() => polys.clone(),
            _ => vec![vec![
                b.min,
                [b.max[0], b.min[1]],
                b.max,
                [b.min[0], b.max[1]],
            ]],
        };
        let objects = map
            .objects
            .iter()
            .map(|o| {
                let r = o.radius.unwrap_or(POINT_OBJECT_HALF_SIDE);
                ObjectOutline {
                    class: o.class.clone(),
                    outline: rectangle(Se2::new(o.x, o.y, o.theta), [-r, -r], [r, r]),
                }
            })
            .collect();
        MapView {
            bounds: [b.min, b.max],
            walls,
            occupied: None,
            objects,
        }
    }

    /// [`MapView::new`] with each object's outline the bounding rectangle of its class's mesh
    /// (a built-in or a file in the meshes' directory) where there is one.
    ///
    /// # Errors
    /// A mesh file exists but cannot be read.
    pub fn with_meshes(
        map: &ObjectMap,
        meshes: &mut ClassMeshes,
    ) -> Result<MapView, objloc_core::FormatError> {
        let mut view = MapView::new(map);
        for (o, drawn) in map.objects.iter().zip(&mut view.objects) {
            let Some(mesh) = meshes.get(&o.class)? else {
                continue;
            };
            let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
            for v in &mesh.vertices {
                for k in 0..2 {
                    lo[k] = lo[k].min(v[k]);
                    hi[k] = hi[k].max(v[k]);
                }
            }
            if lo[0] < hi[0] && lo[1] < hi[1] {
                drawn.outline = rectangle(Se2::new(o.x, o.y, o.theta), lo, hi);
            }
        }
        Ok(view)
    }

    /// Adds the grid's occupied cells (the walls a scan sees).
    #[must_use]
    pub fn with_grid(mut self, grid: &OccupancyGrid) -> MapView {
        let mut cells = Vec::new();
        for j in 0..grid.height as i64 {
            for i in 0..grid.width as i64 {
                if grid.cell(i, j) == Cell::Occupied {
                    cells.push(grid.cell_center(i, j));
                }
            }
        }
        self.occupied = Some((cells, grid.resolution));
        self
    }
}

/// The corners of the rectangle `[lo, hi]` of a frame placed at `pose`.
fn rectangle(pose: Se2, lo: [f64; 2], hi: [f64; 2]) -> Vec<[f64; 2]> {
    [
        [lo[0], lo[1]],
        [hi[0], lo[1]],
        [hi[0], hi[1]],
        [lo[0], hi[1]],
    ]
    .iter()
    .map(|&c| pose.transform_point(c))
    .collect()
}

/// How a legend entry is drawn.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Mark {
    /// A line segment.
    Line(RGBColor),
    /// An arrow (a pose).
    Arrow(RGBColor),
    /// A filled dot.
    Dot(RGBColor),
    /// An ellipse outline (a hypothesis).
    Ring(RGBColor),
    /// A cross (a pose that was not given).
    Cross(RGBColor),
    /// An object outline.
    Outline,
}

/// Width of the column beside the map that holds the legend and any colour bar (pixels).
pub(crate) const LEGEND_WIDTH: u32 = 190;

/// Draws a top-down figure into the PNG `path`: the caption, the axes in metres over
/// `window` (the whole map when `None`), the walls and the objects, then whatever `draw` adds
/// on top; the `legend` goes in a column to the right of the data, and `side` may draw more
/// into that column below the legend (a colour bar, an inset).
pub(crate) fn draw_map_figure(
    path: &Path,
    title: &str,
    view: &MapView,
    window: Option<[[f64; 2]; 2]>,
    legend: &[(String, Mark)],
    draw: impl FnOnce(&mut MapChart<'_, '_>) -> Result<(), String>,
    side: impl FnOnce(&Pixels<'_>, i32) -> Result<(), String>,
) -> Result<(), FigureError> {
    let (w, h, buf) = render_map_figure(path, title, view, window, legend, draw, side)?;
    write_rgb_png(path, w, h, &buf)
}

/// [`draw_map_figure`] into an RGB buffer: `(width, height, pixels)`; `path` names the figure
/// in errors.
pub(crate) fn render_map_figure(
    path: &Path,
    title: &str,
    view: &MapView,
    window: Option<[[f64; 2]; 2]>,
    legend: &[(String, Mark)],
    draw: impl FnOnce(&mut MapChart<'_, '_>) -> Result<(), String>,
    side: impl FnOnce(&Pixels<'_>, i32) -> Result<(), String>,
) -> Result<(u32, u32, Vec<u8>), FigureError> {
    register();
    let err = fail(path);
    let [lo, hi] = window.unwrap_or(view.bounds);
    let (px, py) = canvas_size(lo, hi);
    let width = px + LEGEND_WIDTH;
    let mut buf = vec![0u8; (width * py * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (width, py)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
        let (left, right) = root.split_horizontally(px);
        let mut chart = ChartBuilder::on(&left)
            .caption(title, ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(38)
            .y_label_area_size(48)
            .build_cartesian_2d(lo[0]..hi[0], lo[1]..hi[1])
            .map_err(|e| err(e.to_string()))?;
        chart
            .configure_mesh()
            .light_line_style(RGBColor(238, 238, 238))
            .bold_line_style(RGBColor(225, 225, 225))
            .x_desc("x (m)")
            .y_desc("y (m)")
            .label_style(("sans-serif", 13))
            .draw()
            .map_err(|e| err(e.to_string()))?;
        draw_world(&mut chart, view, [lo, hi]).map_err(&err)?;
        draw(&mut chart).map_err(&err)?;
        label_objects(&mut chart, view, [lo, hi]).map_err(&err)?;
        let below = draw_legend(&right, legend).map_err(&err)?;
        side(&right, below).map_err(&err)?;
        root.present().map_err(|e| err(e.to_string()))?;
    }
    Ok((width, py, buf))
}

/// Pixel size of a map area 720 px wide (or 760 px high for a tall map) that keeps the
/// window's aspect ratio, plus the caption and the axes.
pub(crate) fn canvas_size(lo: [f64; 2], hi: [f64; 2]) -> (u32, u32) {
    let (w, h) = ((hi[0] - lo[0]).max(1e-9), (hi[1] - lo[1]).max(1e-9));
    let (mut dw, mut dh) = (720.0, 720.0 * h / w);
    if dh > 760.0 {
        (dw, dh) = (760.0 * w / h, 760.0);
    }
    // Axes and caption: 48 + 10 + 10 px across, 38 + 10 + 10 + ~30 px down.
    ((dw as u32).max(160) + 68, (dh as u32).max(160) + 90)
}

const WALL: RGBColor = RGBColor(70, 70, 70);
const OBJECT_FILL: RGBColor = RGBColor(225, 215, 195);
const OBJECT_EDGE: RGBColor = RGBColor(120, 95, 60);

/// Walls, occupied cells and object outlines, clipped to `window`.
pub(crate) fn draw_world(
    chart: &mut MapChart<'_, '_>,
    view: &MapView,
    window: [[f64; 2]; 2],
) -> Result<(), String> {
    let e = |e: DrawingAreaErrorKind<_>| e.to_string();
    if let Some((cells, side)) = &view.occupied {
        let h = side / 2.0;
        let inside = cells.iter().filter(|c| in_window(**c, window, h));
        chart
            .draw_series(inside.map(|c| {
                Rectangle::new(
                    [(c[0] - h, c[1] - h), (c[0] + h, c[1] + h)],
                    WALL.mix(0.8).filled(),
                )
            }))
            .map_err(e)?;
    }
    for wall in &view.walls {
        let closed = wall.iter().chain(wall.first());
        for seg in clip_polyline(closed.copied(), window) {
            chart
                .draw_series(std::iter::once(PathElement::new(seg, WALL.stroke_width(3))))
                .map_err(e)?;
        }
    }
    for o in &view.objects {
        if !o.outline.iter().all(|&c| in_window(c, window, 0.0)) {
            continue;
        }
        let corners: Vec<(f64, f64)> = o.outline.iter().map(|c| (c[0], c[1])).collect();
        chart
            .draw_series(std::iter::once(Polygon::new(
                corners.clone(),
                OBJECT_FILL.filled(),
            )))
            .map_err(e)?;
        let mut edge = corners;
        edge.push(edge[0]);
        chart
            .draw_series(std::iter::once(PathElement::new(
                edge,
                OBJECT_EDGE.stroke_width(2),
            )))
            .map_err(e)?;
    }
    Ok(())
}

pub(crate) fn in_window(p: [f64; 2], w: [[f64; 2]; 2], margin: f64) -> bool {
    p[0] >= w[0][0] - margin
        && p[0] <= w[1][0] + margin
        && p[1] >= w[0][1] - margin
        && p[1] <= w[1][1] + margin
}

/// The parts of a polyline inside `w` (Liang–Barsky per segment).
pub(crate) fn clip_polyline(
    points: impl Iterator<Item = [f64; 2]>,
    w: [[f64; 2]; 2],
) -> Vec<Vec<(f64, f64)>> {
    let pts: Vec<[f64; 2]> = points.collect();
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut open = false;
    for s in pts.windows(2) {
        let (a, b) = (s[0], s[1]);
        let d = [b[0] - a[0], b[1] - a[1]];
        let (mut t0, mut t1) = (0.0f64, 1.0f64);
        let mut keep = true;
        for (p, q) in [
            (-d[0], a[0] - w[0][0]),
            (d[0], w[1][0] - a[0]),
            (-d[1], a[1] - w[0][1]),
            (d[1], w[1][1] - a[1]),
        ] {
            if p == 0.0 {
                keep &= q >= 0.0;
            } else if p < 0.0 {
                t0 = t0.max(q / p);
            } else {
                t1 = t1.min(q / p);
            }
        }
        if !keep || t0 > t1 {
            open = false;
            continue;
        }
        let at = |t: f64| (a[0] + t * d[0], a[1] + t * d[1]);
        if !(open && t0 == 0.0) {
            out.push(vec![at(t0)]);
        }
        if let Some(last) = out.last_mut() {
            last.push(at(t1));
        }
        open = t1 == 1.0;
    }
    out
}

/// Class labels on white boxes, each beside its outline where it overlaps no outline and no
/// label placed before it (below, above, right, left; below when all are taken).
fn label_objects(
    chart: &mut MapChart<'_, '_>,
    view: &MapView,
    window: [[f64; 2]; 2],
) -> Result<(), String> {
    let font: FontDesc<'_> = ("sans-serif", 14).into_font();
    let pix = |c: [f64; 2]| chart.backend_coord(&(c[0], c[1]));
    let boxes: Vec<[i32; 4]> = view
        .objects
        .iter()
        .map(|o| {
            let ps: Vec<(i32, i32)> = o.outline.iter().map(|&c| pix(c)).collect();
            let (x0, x1) = (
                ps.iter().map(|p| p.0).min().unwrap_or(0),
                ps.iter().map(|p| p.0).max().unwrap_or(0),
            );
            let (y0, y1) = (
                ps.iter().map(|p| p.1).min().unwrap_or(0),
                ps.iter().map(|p| p.1).max().unwrap_or(0),
            );
            [x0, y0, x1, y1]
        })
        .collect();
    let area = chart.plotting_area().get_pixel_range();
    let mut taken = boxes.clone();
    let mut labels = Vec::new();
    for (o, b) in view.objects.iter().zip(&boxes) {
        if !o.outline.iter().all(|&c| in_window(c, window, 0.0)) {
            continue;
        }
        let (tw, th) = font.box_size(&o.class).map_err(|e| e.to_string())?;
        let (tw, th) = (tw as i32 + 6, th as i32 + 4);
        let cx = (b[0] + b[2]) / 2;
        let cy = (b[1] + b[3]) / 2;
        let candidates = [
            [cx - tw / 2, b[3] + 3],
            [cx - tw / 2, b[1] - 3 - th],
            [b[2] + 4, cy - th / 2],
            [b[0] - 4 - tw, cy - th / 2],
        ];
        let fits = |c: &[i32; 2]| {
            let r = [c[0], c[1], c[0] + tw, c[1] + th];
            r[0] >= area.0.start
                && r[2] <= area.0.end
                && r[1] >= area.1.start
                && r[3] <= area.1.end
                && taken.iter().all(|t| !overlaps(*t, r))
        };
        let at = candidates
            .iter()
            .find(|c| fits(c))
            .copied()
            .unwrap_or(candidates[0]);
        taken.push([at[0], at[1], at[0] + tw, at[1] + th]);
        labels.push((o.class.clone(), at, tw, th));
    }
    let root = chart.plotting_area().strip_coord_spec();
    let (ox, oy) = (area.0.start, area.1.start);
    for (text, at, tw, th) in labels {
        let (x, y) = (at[0] - ox, at[1] - oy);
        root.draw(&Rectangle::new(
            [(x, y), (x + tw, y + th)],
            WHITE.mix(0.85).filled(),
        ))
        .map_err(|e| e.to_string())?;
        root.draw(&Text::new(text, (x + 3, y + 2), font.clone()))
            .map_err(|e| e.to_string())?;
    }
    Ok(())
}

fn overlaps(a: [i32; 4], b: [i32; 4]) -> bool {
    a[0] < b[2] && b[0] < a[2] && a[1] < b[3] && b[1] < a[3]
}

/// The legend, one entry a line from the top of the column; returns the first free row.
fn draw_legend(area: &Pixels<'_>, entries: &[(String, Mark)]) -> Result<i32, String> {
    let e = |e: DrawingAreaErrorKind<_>| e.to_string();
    let mut y = 44;
    for (label, mark) in entries {
        let (x0, x1) = (8, 36);
        match *mark {
            Mark::Line(c) => area
                .draw(&PathElement::new(vec![(x0, y), (x1, y)], c.stroke_width(3)))
                .map_err(e)?,
            Mark::Arrow(c) => draw_arrow_px(area, (x0, y), (x1, y), c, 3)?,
            Mark::Dot(c) => area
                .draw(&Circle::new(((x0 + x1) / 2, y), 4, c.filled()))
                .map_err(e)?,
            Mark::Cross(c) => area
                .draw(&Cross::new(((x0 + x1) / 2, y), 6, c.stroke_width(3)))
                .map_err(e)?,
            Mark::Ring(c) => area
                .draw(&Circle::new(((x0 + x1) / 2, y), 8, c.stroke_width(2)))
                .map_err(e)?,
            Mark::Outline => {
                area.draw(&Rectangle::new(
                    [(x0 + 4, y - 7), (x1 - 4, y + 7)],
                    OBJECT_FILL.filled(),
                ))
                .map_err(e)?;
                area.draw(&Rectangle::new(
                    [(x0 + 4, y - 7), (x1 - 4, y + 7)],
                    OBJECT_EDGE.stroke_width(2),
                ))
                .map_err(e)?;
            }
        }
        area.draw(&Text::new(
            label.clone(),
            (x1 + 8, y - 8),
            ("sans-serif", 14),
        ))
        .map_err(e)?;
        y += 26;
    }
    Ok(y + 6)
}

/// An arrow between two pixels with a filled head at `to`.
pub(crate) fn draw_arrow_px(
    area: &Pixels<'_>,
    from: (i32, i32),
    to: (i32, i32),
    color: RGBColor,
    width: u32,
) -> Result<(), String> {
    let (dx, dy) = (f64::from(to.0 - from.0), f64::from(to.1 - from.1));
    let len = dx.hypot(dy).max(1e-9);
    let (ux, uy) = (dx / len, dy / len);
    let head = 11.0f64.min(0.6 * len).max(6.0);
    let base = (f64::from(to.0) - head * ux, f64::from(to.1) - head * uy);
    let side = |s: f64| {
        (
            (base.0 - s * 0.5 * head * uy).round() as i32,
            (base.1 + s * 0.5 * head * ux).round() as i32,
        )
    };
    area.draw(&PathElement::new(
        vec![from, (base.0 as i32, base.1 as i32)],
        color.stroke_width(width),
    ))
    .map_err(|e| e.to_string())?;
    area.draw(&Polygon::new(
        vec![to, side(1.0), side(-1.0)],
        color.filled(),
    ))
    .map_err(|e| e.to_string())
}

/// A pose as an arrow `length_px` long along its heading, starting at the position.
pub(crate) fn draw_pose(
    chart: &mut MapChart<'_, '_>,
    p: Se2,
    color: RGBColor,
    length_px: f64,
) -> Result<(), String> {
    let area = chart.plotting_area().strip_coord_spec();
    let (ox, oy) = (
        chart.plotting_area().get_pixel_range().0.start,
        chart.plotting_area().get_pixel_range().1.start,
    );
    let a = chart.backend_coord(&(p.x, p.y));
    let from = (a.0 - ox, a.1 - oy);
    // The map's y axis points up, the image's down.
    let to = (
        from.0 + (length_px * p.theta.cos()).round() as i32,
        from.1 - (length_px * p.theta.sin()).round() as i32,
    );
    area.draw(&Circle::new(from, 3, color.filled()))
        .map_err(|e| e.to_string())?;
    draw_arrow_px(&area, from, to, color, 3)
}

/// The green of the truth and the red of the estimate, in every figure.
pub(crate) const TRUTH: RGBColor = RGBColor(20, 150, 20);
/// See [`TRUTH`].
pub(crate) const ESTIMATE: RGBColor = RGBColor(210, 30, 30);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn polylines_are_clipped_to_the_window() {
        let w = [[0.0, 0.0], [1.0, 1.0]];
        let parts = clip_polyline([[-1.0, 0.5], [2.0, 0.5]].into_iter(), w);
        assert_eq!(parts, vec![vec![(0.0, 0.5), (1.0, 0.5)]]);
        // In, out and back in: two pieces.
        let parts = clip_polyline(
            [[0.5, 0.5], [0.5, 2.0], [0.7, 2.0], [0.7, 0.5]].into_iter(),
            w,
        );
        assert_eq!(parts.len(), 2);
        assert!(clip_polyline([[2.0, 2.0], [3.0, 3.0]].into_iter(), w).is_empty());
    }
}
