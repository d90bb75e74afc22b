//! The figures of Sec. 5 of the hybrid-map paper (Park et al. 2009), drawn like every other
//! objloc figure (axes in metres or millimetres, legends, titles):
//!
//! - [`alignment_map`], Fig. 13: every node's horizontal depth map drawn in its aligned frame
//!   (the frames chained along the arcs from the first node), over the true walls;
//! - [`sample_convergence`], Fig. 16: the SSM samples of one localization at the start, after
//!   the 3rd iteration and at the end, coloured by the candidate node they belong to;
//! - [`localization_results`], Fig. 20 (and Fig. 26 for the office): (a) truth and estimate
//!   at every test position, (b) the error distribution, Δx–Δy in the chosen node's frame and
//!   a histogram of |Δθ|, with the paper's mean marked.

use super::map_canvas::{
    ESTIMATE, MapChart, MapView, Mark, ObjectOutline, TRUTH, draw_pose, in_window,
    render_map_figure,
};
use super::{FigureError, PALETTE, fail, register, series_legend, write_rgb_png};
use crate::paper_comparison::{HYBRID_HOME, HYBRID_OFFICE, PrintedErrors};
use objloc_core::Se2;
use objloc_hybrid::localize::HybridResult;
use objloc_hybrid::topological_map::HybridMap;
use objloc_hybrid_sim::environments::{Environment, HybridWorld};
use objloc_hybrid_sim::experiment::{ExperimentArtifacts, ExperimentResult, traced_trial};
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// Grey of what is drawn for reference only (the map's depth maps under Fig. 16, the rings of
/// Fig. 20b).
const REFERENCE: RGBColor = RGBColor(175, 175, 175);

/// Node colours: none of them the green of the truth or the red of the estimate.
const NODE_COLOURS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(23, 190, 207),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(188, 189, 34),
    RGBColor(40, 40, 40),
];

/// The colour of node `k` (cycling: the office's 22 nodes share them).
fn node_colour(k: usize) -> RGBColor {
    NODE_COLOURS[k % NODE_COLOURS.len()]
}

/// The environment as a [`MapView`]: its floor rectangle, its walls (open segments) and the
/// footprint of every object (the bounding box of its mesh, turned with it), labelled by class.
#[must_use]
pub fn world_view(world: &HybridWorld) -> MapView {
    let objects = world
        .scene
        .objects
        .iter()
        .map(|o| {
            let b = o.mesh.bounding_box();
            let outline = [
                [b.min[0], b.min[1]],
                [b.max[0], b.min[1]],
                [b.max[0], b.max[1]],
                [b.min[0], b.max[1]],
            ]
            .iter()
            .map(|c| {
                let p = o.pose.transform_point(&[c[0], c[1], 0.0].into());
                [p.x, p.y]
            })
            .collect();
            ObjectOutline {
                class: o.class.clone(),
                outline,
            }
        })
        .collect();
    MapView {
        bounds: world.bounds,
        walls: world
            .scene
            .walls
            .iter()
            .map(|w| w.polyline.clone())
            .collect(),
        occupied: None,
        objects,
    }
}

/// Writes Fig. 13, 16 and 20 of a run into `dir`: `fig13_alignment_map.png`,
/// `fig16_sample_convergence.png` (of [`traced_trial`]; left out when that position gets no
/// pose) and `fig20_error_distribution.png` (the office's Fig. 26, under the same name), with
/// the paper's mean of the environment marked. Returns the files written.
///
/// # Errors
/// [`FigureError`] when a figure cannot be drawn or written.
pub fn hybrid_figures(
    result: &ExperimentResult,
    art: &ExperimentArtifacts,
    dir: &Path,
) -> Result<Vec<PathBuf>, FigureError> {
    std::fs::create_dir_all(dir).map_err(|e| fail(dir)(e.to_string()))?;
    let mut written = Vec::new();
    let f13 = dir.join("fig13_alignment_map.png");
    let (fig_align, paper) = match result.config.env {
        Environment::Home => ("Fig. 13", HYBRID_HOME),
        Environment::Office => ("Fig. 22", HYBRID_OFFICE),
    };
    alignment_map(&f13, &art.map, &art.world, fig_align)?;
    written.push(f13);
    if let Some((truth, traced)) = traced_trial(result, art) {
        let f16 = dir.join("fig16_sample_convergence.png");
        sample_convergence(&f16, &art.map, &art.world, &traced, truth)?;
        written.push(f16);
    }
    let f20 = dir.join("fig20_error_distribution.png");
    localization_results(&f20, result, &art.world, Some(paper))?;
    written.push(f20);
    Ok(written)
}

fn e2s<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

/// Node labels `N1`, `N2`, … (the paper numbers nodes from 1) on white boxes below and left
/// of each frame's origin, clear of the arrow along its x axis.
fn label_nodes(chart: &mut MapChart<'_, '_>, frames: &[Se2]) -> Result<(), String> {
    let font: FontDesc<'_> = ("sans-serif", 15).into_font();
    let area = chart.plotting_area().strip_coord_spec();
    let (ox, oy) = {
        let r = chart.plotting_area().get_pixel_range();
        (r.0.start, r.1.start)
    };
    for (k, p) in frames.iter().enumerate() {
        let text = format!("N{}", k + 1);
        let (tw, th) = font.box_size(&text).map_err(e2s)?;
        let (tw, th) = (tw as i32 + 4, th as i32 + 2);
        let at = chart.backend_coord(&(p.x, p.y));
        // Below-left when the heading points right or up, else above-right.
        let (dx, dy) = if p.theta.cos() >= 0.0 {
            (-tw - 4, 4)
        } else {
            (4, -th - 4)
        };
        let (x, y) = (at.0 - ox + dx, at.1 - oy + dy);
        area.draw(&Rectangle::new(
            [(x, y), (x + tw, y + th)],
            WHITE.mix(0.85).filled(),
        ))
        .map_err(e2s)?;
        area.draw(&Text::new(text, (x + 2, y + 1), font.clone()))
            .map_err(e2s)?;
    }
    Ok(())
}

/// Fig. 13 (Fig. 22 for the office; `paper_figure` names it in the title): the alignment map. Each node's depth map in its colour, placed by the node frame
/// the alignment chained along the arcs (the first node at its true pose); the frames as
/// arrows along their x axis, the arcs as black lines; the true walls in grey underneath, so
/// a misalignment shows as depth points off the walls.
///
/// # Errors
/// [`FigureError`] when the figure cannot be drawn or written.
pub fn alignment_map(
    path: &Path,
    map: &HybridMap,
    world: &HybridWorld,
    paper_figure: &str,
) -> Result<(), FigureError> {
    let mut view = world_view(world);
    view.objects.clear();
    // A key per node while every node has a colour of its own, else one entry for all.
    let mut legend: Vec<(String, Mark)> = if map.nodes.len() <= NODE_COLOURS.len() {
        (0..map.nodes.len())
            .map(|k| (format!("N{} depth map", k + 1), Mark::Dot(node_colour(k))))
            .collect()
    } else {
        vec![("depth maps, by node".to_string(), Mark::Dot(node_colour(0)))]
    };
    legend.extend([
        ("node frame, aligned".to_string(), Mark::Arrow(BLACK)),
        ("arc".to_string(), Mark::Line(BLACK)),
        ("true walls".to_string(), Mark::Line(RGBColor(70, 70, 70))),
    ]);
    let frames: Vec<Se2> = map.nodes.iter().map(|n| n.aligned_pose).collect();
    let title = format!(
        "alignment map: {} nodes, {} arcs (hybrid maps {paper_figure})",
        map.nodes.len(),
        map.arcs.len()
    );
    let (w, h, buf) = render_map_figure(
        path,
        &title,
        &view,
        None,
        &legend,
        |chart| {
            let shown = world.bounds;
            for (k, n) in map.nodes.iter().enumerate() {
                let c = node_colour(k);
                let pts = depth_map_in(n, n.aligned_pose, shown);
                chart
                    .draw_series(
                        pts.iter()
                            .map(|p| Circle::new((p[0], p[1]), 2, c.mix(0.8).filled())),
                    )
                    .map_err(e2s)?;
            }
            chart
                .draw_series(map.arcs.iter().map(|a| {
                    let (p, q) = (frames[a.from], frames[a.to]);
                    PathElement::new(vec![(p.x, p.y), (q.x, q.y)], BLACK.stroke_width(2))
                }))
                .map_err(e2s)?;
            for f in &frames {
                draw_pose(chart, *f, BLACK, 26.0)?;
            }
            label_nodes(chart, &frames)
        },
        |_, _| Ok(()),
    )?;
    write_rgb_png(path, w, h, &buf)
}

/// Fig. 16: three snapshots of the SSM samples of one traced localization, in the world
/// frame, top to bottom: the initial samples, after the 3rd iteration and the last iteration. Each sample is
/// coloured by its candidate node; the map's depth maps (at the nodes' true poses) are grey
/// and the true pose is the green arrow. All three panels show the same window: the samples
/// of every snapshot and the truth, with a metre around them.
///
/// # Errors
/// [`FigureError`] when the figure cannot be drawn or written, or `result` holds no trace.
pub fn sample_convergence(
    path: &Path,
    map: &HybridMap,
    world: &HybridWorld,
    result: &HybridResult,
    truth: Se2,
) -> Result<(), FigureError> {
    let err = fail(path);
    let (sets, candidates) = &result.trace;
    if sets.is_empty() {
        return Err(err("the localization holds no traced sample sets".into()));
    }
    let picks = [0, 3.min(sets.len() - 1), sets.len() - 1];
    let world_of = |p: &Se2, cand: usize| -> Se2 {
        let node = candidates.get(cand).copied().unwrap_or(0);
        map.nodes[node].world_pose * *p
    };
    let (mut lo, mut hi) = ([truth.x, truth.y], [truth.x, truth.y]);
    for &s in &picks {
        for (p, &c) in sets[s].poses.iter().zip(&sets[s].nodes) {
            let q = world_of(p, c);
            lo = [lo[0].min(q.x), lo[1].min(q.y)];
            hi = [hi[0].max(q.x), hi[1].max(q.y)];
        }
    }
    let [bmin, bmax] = world.bounds;
    let window = [
        [(lo[0] - 1.0).max(bmin[0]), (lo[1] - 1.0).max(bmin[1])],
        [(hi[0] + 1.0).min(bmax[0]), (hi[1] + 1.0).min(bmax[1])],
    ];
    let view = world_view(world);
    let mut panels = Vec::new();
    for (i, &s) in picks.iter().enumerate() {
        let set = &sets[s];
        let in_node: Vec<usize> = (0..candidates.len())
            .map(|c| set.nodes.iter().filter(|&&n| n == c).count())
            .collect();
        let mut legend: Vec<(String, Mark)> = candidates
            .iter()
            .enumerate()
            .map(|(c, &node)| {
                (
                    format!("N{}: {} samples", node + 1, in_node[c]),
                    Mark::Dot(node_colour(node)),
                )
            })
            .collect();
        legend.push(("true pose".into(), Mark::Arrow(TRUTH)));
        legend.push(("estimate".into(), Mark::Arrow(ESTIMATE)));
        legend.push(("depth maps of the map".into(), Mark::Dot(REFERENCE)));
        let stage = match i {
            0 => "initial samples".to_string(),
            1 => format!("after iteration {}", set.iteration),
            _ => format!("final, iteration {}", set.iteration),
        };
        let title = format!("{stage} ({} samples)", set.poses.len());
        panels.push(render_map_figure(
            path,
            &title,
            &view,
            Some(window),
            &legend,
            |chart| {
                for n in &map.nodes {
                    let pts = depth_map_in(n, n.world_pose, window);
                    chart
                        .draw_series(
                            pts.iter()
                                .map(|p| Circle::new((p[0], p[1]), 1, REFERENCE.filled())),
                        )
                        .map_err(e2s)?;
                }
                let dots: Vec<(f64, f64, RGBColor)> = set
                    .poses
                    .iter()
                    .zip(&set.nodes)
                    .map(|(p, &c)| {
                        let q = world_of(p, c);
                        let node = candidates.get(c).copied().unwrap_or(0);
                        (q.x, q.y, node_colour(node))
                    })
                    .collect();
                chart
                    .draw_series(
                        dots.iter()
                            .map(|&(x, y, c)| Circle::new((x, y), 3, c.mix(0.7).filled())),
                    )
                    .map_err(e2s)?;
                draw_pose(chart, truth, TRUTH, 30.0)?;
                if i == 2 {
                    draw_pose(chart, result.pose_in_world, ESTIMATE, 30.0)?;
                }
                Ok(())
            },
            |_, _| Ok(()),
        )?);
    }
    // One above the other, so each stays legible on a page.
    let (w, h, buf) = stacked(&panels);
    write_rgb_png(path, w, h, &buf)
}

/// Panels `(width, height, rgb)` placed top to bottom on white, left edges aligned.
fn stacked(panels: &[(u32, u32, Vec<u8>)]) -> (u32, u32, Vec<u8>) {
    let w = panels.iter().map(|p| p.0).max().unwrap_or(1) as usize;
    let h: u32 = panels.iter().map(|p| p.1).sum();
    let mut out = vec![255u8; w * h as usize * 3];
    let mut y0 = 0usize;
    for (pw, ph, px) in panels {
        let (pw, ph) = (*pw as usize, *ph as usize);
        for y in 0..ph {
            let dst = 3 * ((y0 + y) * w);
            out[dst..dst + 3 * pw].copy_from_slice(&px[3 * y * pw..3 * (y + 1) * pw]);
        }
        y0 += ph;
    }
    (w as u32, h, out)
}

/// Half side of the Δx–Δy square and the top of the |Δθ| histogram: the paper's ranges.
const SCATTER_MM: f64 = 100.0;
const HISTOGRAM_DEG: f64 = 5.0;
const HISTOGRAM_BINS: usize = 25;

/// Fig. 20 (Fig. 26 for the office), (a) above (b) and (c): (a) at every test position the true pose (green) and the
/// estimate (red, joined to its truth by a line; a black cross where no pose was given), the
/// nodes as black arrows; (b) the error distribution in the chosen node's frame: Δx against
/// Δy (mm) in a ±100 mm square with 50 and 100 mm rings, and the |Δθ| histogram over 0–5° in
/// 0.2° bins; errors beyond the range sit on its edge and are counted in the title. The
/// paper's mean, when given, is drawn as a dashed box (|Δx|, |Δy|) and a dashed line (|Δθ|).
///
/// # Errors
/// [`FigureError`] when the figure cannot be drawn or written.
pub fn localization_results(
    path: &Path,
    result: &ExperimentResult,
    world: &HybridWorld,
    paper: Option<PrintedErrors>,
) -> Result<(), FigureError> {
    register();
    let err = fail(path);
    let view = world_view(world);
    let failed = result.per_trial.iter().filter(|r| r.node.is_none()).count();
    let legend = [
        ("true pose".to_string(), Mark::Arrow(TRUTH)),
        ("estimate".to_string(), Mark::Arrow(ESTIMATE)),
        (format!("no pose ({failed})"), Mark::Cross(BLACK)),
        ("node".to_string(), Mark::Arrow(RGBColor(90, 90, 90))),
        ("object (label: class)".to_string(), Mark::Outline),
    ];
    let env = format!("{:?}", result.config.env).to_lowercase();
    let title = format!(
        "(a) {} test positions, {env}{}{}",
        result.trials,
        if result.config.dynamic {
            ", dynamic"
        } else {
            ""
        },
        paper.map_or(String::new(), |p| format!(
            " (the paper's {})",
            p.source.trim_end_matches('b')
        ))
    );
    let map_panel = render_map_figure(
        path,
        &title,
        &view,
        None,
        &legend,
        |chart| {
            for r in &result.per_trial {
                if let Some(e) = r.estimate {
                    chart
                        .draw_series(std::iter::once(PathElement::new(
                            vec![(r.truth.x, r.truth.y), (e.x, e.y)],
                            ESTIMATE.stroke_width(1),
                        )))
                        .map_err(e2s)?;
                }
            }
            for r in &result.per_trial {
                draw_pose(chart, r.truth, TRUTH, 14.0)?;
                match r.estimate {
                    Some(e) => draw_pose(chart, e, ESTIMATE, 14.0)?,
                    None => {
                        chart
                            .draw_series(std::iter::once(Cross::new(
                                (r.truth.x, r.truth.y),
                                7,
                                BLACK.stroke_width(3),
                            )))
                            .map_err(e2s)?;
                    }
                }
            }
            // The nodes on top, so their labels stay legible among the test positions.
            for n in &world.node_poses {
                draw_pose(chart, *n, RGBColor(90, 90, 90), 22.0)?;
            }
            if world.node_poses.len() <= NODE_COLOURS.len() {
                label_nodes(chart, &world.node_poses)?;
            }
            Ok(())
        },
        |_, _| Ok(()),
    )?;
    // The error distribution below the map, its two charts side by side, so the figure
    // stays about as wide as the map and reads on a page.
    let side = 430u32;
    let width = map_panel.0.max(2 * side);
    let mut buf = vec![0u8; (width * side * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (width, side)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
        let (left, right) = root.split_horizontally(width / 2);
        error_scatter(&left, result, paper).map_err(&err)?;
        theta_histogram(&right, result, paper).map_err(&err)?;
        root.present().map_err(|e| err(e.to_string()))?;
    }
    let (w, h, buf) = stacked(&[map_panel, (width, side, buf)]);
    write_rgb_png(path, w, h, &buf)
}

fn localized(result: &ExperimentResult) -> impl Iterator<Item = &[f64; 3]> {
    result
        .per_trial
        .iter()
        .filter(|r| r.node.is_some())
        .map(|r| &r.error)
}

fn error_scatter(
    area: &DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>,
    result: &ExperimentResult,
    paper: Option<PrintedErrors>,
) -> Result<(), String> {
    let r = SCATTER_MM;
    let outside = localized(result)
        .filter(|e| e[0].abs() > r || e[1].abs() > r)
        .count();
    let caption = if outside > 0 {
        format!("(b) Δx, Δy in the node frame ({outside} beyond ±100 mm)")
    } else {
        "(b) Δx, Δy in the node frame".to_string()
    };
    let mut chart = ChartBuilder::on(area)
        .caption(caption, ("sans-serif", 16))
        .margin(12)
        .x_label_area_size(38)
        .y_label_area_size(52)
        .build_cartesian_2d(-r..r, -r..r)
        .map_err(e2s)?;
    chart
        .configure_mesh()
        .light_line_style(RGBColor(240, 240, 240))
        .x_desc("Δx (mm)")
        .y_desc("Δy (mm)")
        .x_label_formatter(&|v| format!("{v:.0}"))
        .y_label_formatter(&|v| format!("{v:.0}"))
        .label_style(("sans-serif", 13))
        .draw()
        .map_err(e2s)?;
    for ring in [50.0, 100.0] {
        chart
            .draw_series(std::iter::once(PathElement::new(
                (0..=120)
                    .map(|k| {
                        let a = f64::from(k) * std::f64::consts::TAU / 120.0;
                        (ring * a.cos(), ring * a.sin())
                    })
                    .collect::<Vec<_>>(),
                REFERENCE.stroke_width(1),
            )))
            .map_err(e2s)?;
    }
    let pts: Vec<(f64, f64)> = localized(result)
        .map(|e| (e[0].clamp(-r, r), e[1].clamp(-r, r)))
        .collect();
    chart
        .draw_series(
            pts.iter()
                .map(|&p| Circle::new(p, 3, ESTIMATE.mix(0.6).filled())),
        )
        .map_err(e2s)?
        .label(format!(
            "objloc ({}); mean |Δx| {:.1}, |Δy| {:.1} mm",
            pts.len(),
            result.mean_abs_x_mm,
            result.mean_abs_y_mm
        ))
        .legend(|(x, y)| Circle::new((x + 10, y), 4, ESTIMATE.filled()));
    if let Some(p) = paper {
        let [mx, my, _] = p.mean;
        let boxed = vec![(-mx, -my), (mx, -my), (mx, my), (-mx, my), (-mx, -my)];
        chart
            .draw_series(dashed(&boxed, BLACK))
            .map_err(e2s)?
            .label(format!(
                "paper mean ±|Δx|, ±|Δy| ({}): {mx:.1}, {my:.1} mm",
                p.source
            ))
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(2)));
    }
    series_legend(&mut chart, SeriesLabelPosition::LowerMiddle, 0.9)
}

fn theta_histogram(
    area: &DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>,
    result: &ExperimentResult,
    paper: Option<PrintedErrors>,
) -> Result<(), String> {
    let width = HISTOGRAM_DEG / HISTOGRAM_BINS as f64;
    let mut counts = [0usize; HISTOGRAM_BINS];
    let mut outside = 0;
    for e in localized(result) {
        let t = e[2].abs();
        if t >= HISTOGRAM_DEG {
            outside += 1;
        }
        counts[((t / width) as usize).min(HISTOGRAM_BINS - 1)] += 1;
    }
    let top = counts.iter().copied().max().unwrap_or(0).max(1) as f64 * 1.15;
    let caption = if outside > 0 {
        format!("(c) |Δθ| ({outside} at 5° or more, in the last bin)")
    } else {
        "(c) |Δθ| in the node frame".to_string()
    };
    let mut chart = ChartBuilder::on(area)
        .caption(caption, ("sans-serif", 16))
        .margin(12)
        .x_label_area_size(38)
        .y_label_area_size(52)
        .build_cartesian_2d(0.0..HISTOGRAM_DEG, 0.0..top)
        .map_err(e2s)?;
    chart
        .configure_mesh()
        .light_line_style(RGBColor(240, 240, 240))
        .x_desc(format!("|Δθ| (°), {width:.1}° bins"))
        .y_desc("test positions")
        .y_label_formatter(&|v| format!("{v:.0}"))
        .label_style(("sans-serif", 13))
        .draw()
        .map_err(e2s)?;
    chart
        .draw_series(counts.iter().enumerate().map(|(b, &n)| {
            let x0 = b as f64 * width;
            Rectangle::new(
                [(x0 + 0.01, 0.0), (x0 + width - 0.01, n as f64)],
                PALETTE[0].filled(),
            )
        }))
        .map_err(e2s)?
        .label(format!(
            "objloc; mean {:.2}°, median {:.2}°",
            result.mean_abs_theta_deg, result.median_abs_theta_deg
        ))
        .legend(|(x, y)| Rectangle::new([(x, y - 5), (x + 20, y + 5)], PALETTE[0].filled()));
    if let Some(p) = paper {
        let t = p.mean[2];
        chart
            .draw_series(dashed(&[(t, 0.0), (t, top)], BLACK))
            .map_err(e2s)?
            .label(format!("paper mean ({}): {t:.2}°", p.source))
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(2)));
    }
    series_legend(&mut chart, SeriesLabelPosition::UpperRight, 0.9)
}

/// A dashed polyline: every other of 24 pieces per segment.
fn dashed(points: &[(f64, f64)], color: RGBColor) -> Vec<PathElement<(f64, f64)>> {
    let mut out = Vec::new();
    for s in points.windows(2) {
        let (a, b) = (s[0], s[1]);
        for k in (0..24).step_by(2) {
            let at = |t: f64| (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1));
            out.push(PathElement::new(
                vec![at(f64::from(k) / 24.0), at(f64::from(k + 1) / 24.0)],
                color.stroke_width(2),
            ));
        }
    }
    out
}

/// Node `n`'s depth-map points placed at `pose` (its aligned or its true frame), those inside
/// `window`.
fn depth_map_in(n: &objloc_hybrid::Node, pose: Se2, window: [[f64; 2]; 2]) -> Vec<[f64; 2]> {
    n.depth_map
        .to_points()
        .into_iter()
        .map(|p| pose.transform_point(p))
        .filter(|p| in_window(*p, window, 0.0))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::super::map_canvas::{LEGEND_WIDTH, canvas_size};
    use super::super::tests::decode;
    use super::*;
    use objloc_hybrid_sim::experiment::{HybridExperimentConfig, run_experiment};

    fn has(px: &[u8], c: RGBColor) -> bool {
        px.chunks(3).any(|p| p == [c.0, c.1, c.2])
    }

    #[test]
    fn the_three_figures_decode_with_their_sizes_and_colours() {
        let mut cfg = HybridExperimentConfig::new(Environment::Home, false, true, 1);
        cfg.positions = 4;
        let (result, art) = run_experiment(&cfg, &objloc_core::progress::Silent).unwrap();
        let dir = tempfile::tempdir().unwrap();
        let files = hybrid_figures(&result, &art, dir.path()).unwrap();
        let names: Vec<String> = files
            .iter()
            .map(|f| f.file_name().unwrap().to_string_lossy().to_string())
            .collect();
        assert_eq!(
            names,
            [
                "fig13_alignment_map.png",
                "fig16_sample_convergence.png",
                "fig20_error_distribution.png"
            ]
        );
        let [lo, hi] = art.world.bounds;
        let (mw, mh) = canvas_size(lo, hi);

        let (w, h, px) = decode(&files[0]);
        assert_eq!((w, h), (mw + LEGEND_WIDTH, mh));
        // Every node's depth map in its own colour (five nodes, five colours).
        for k in 0..art.map.nodes.len() {
            assert!(has(&px, node_colour(k)), "node {k}'s colour");
        }
        assert!(
            px.iter().filter(|&&v| v < 60).count() > 3000,
            "text, axes, arrows"
        );

        let (w, h, px) = decode(&files[1]);
        let (truth, traced) = traced_trial(&result, &art).unwrap();
        assert!(traced.trace.0.len() >= 2, "a traced run");
        assert!(truth.x.is_finite());
        assert_eq!(h % 3, 0, "three panels of one size, stacked");
        assert!(w > LEGEND_WIDTH + 160 && h / 3 > 160);
        assert!(has(&px, TRUTH) && has(&px, ESTIMATE));

        let (w, h, px) = decode(&files[2]);
        assert_eq!((w, h), ((mw + LEGEND_WIDTH).max(860), mh + 430));
        assert!(has(&px, TRUTH) && has(&px, ESTIMATE) && has(&px, PALETTE[0]));
    }
}
