//! The figures of Sec. 5 of the hybrid-map paper as PNG (no text; colours by node):
//! Fig. 13, the alignment map (node frames chained along the arcs, each node's horizontal
//! depth map drawn in its aligned frame); Fig. 16, samples converging into the correct node
//! (initial samples, after the 3rd iteration, final); Fig. 20, the localization results
//! (truth and estimate at every test position) and the error distribution (Δx–Δy scatter in
//! a ±100 mm square with 50 mm rings, and a histogram of |Δθ| in 0.25° bins up to 5°).

use crate::environments::HybridWorld;
use crate::experiment::ExperimentResult;
use crate::localize::HybridResult;
use crate::raster::{Canvas, PALETTE, Rgb, View};
use crate::topological_map::HybridMap;
use objloc_core::{FormatError, Se2};
use std::path::Path;

const WHITE: Rgb = [255, 255, 255];
const GREY: Rgb = [170, 170, 170];
const DARK: Rgb = [40, 40, 40];

fn draw_walls(c: &mut Canvas, v: &View, w: &HybridWorld) {
    for wall in &w.scene.walls {
        for s in wall.polyline.windows(2) {
            c.line(v.px(s[0]), v.px(s[1]), GREY);
        }
    }
}

fn draw_frame(c: &mut Canvas, v: &View, p: Se2, color: Rgb) {
    let o = v.px([p.x, p.y]);
    c.disc(o, 4.0, color);
    c.line(o, v.px(p.transform_point([0.4, 0.0])), DARK);
}

fn draw_depth_map(c: &mut Canvas, v: &View, map: &HybridMap, k: usize, frame: Se2, color: Rgb) {
    for p in map.nodes[k].depth_map.to_points() {
        c.disc(v.px(frame.transform_point(p)), 1.0, color);
    }
}

/// Fig. 13: the alignment map.
///
/// # Errors
/// [`FormatError`] when the file cannot be written.
pub fn alignment_map(map: &HybridMap, world: &HybridWorld, path: &Path) -> Result<(), FormatError> {
    let [min, max] = world.bounds;
    let mut c = Canvas::new(
        1000,
        (1000.0 * (max[1] - min[1]) / (max[0] - min[0])).ceil() as usize + 20,
        WHITE,
    );
    let v = View::fit(min, max, [0.0, 0.0], c.width as f64, c.height as f64);
    for (k, n) in map.nodes.iter().enumerate() {
        draw_depth_map(
            &mut c,
            &v,
            map,
            k,
            n.aligned_pose,
            PALETTE[k % PALETTE.len()],
        );
    }
    for a in &map.arcs {
        let (p, q) = (map.nodes[a.from].aligned_pose, map.nodes[a.to].aligned_pose);
        c.line(v.px([p.x, p.y]), v.px([q.x, q.y]), DARK);
    }
    for (k, n) in map.nodes.iter().enumerate() {
        draw_frame(&mut c, &v, n.aligned_pose, PALETTE[k % PALETTE.len()]);
    }
    c.save_png(path)
}

/// Fig. 16: three snapshots of the SSM samples of a traced localization, in the world frame.
///
/// # Errors
/// [`FormatError`] when the file cannot be written.
pub fn sample_convergence(
    map: &HybridMap,
    world: &HybridWorld,
    result: &HybridResult,
    truth: Se2,
    path: &Path,
) -> Result<(), FormatError> {
    let (sets, nodes) = &result.trace;
    let [min, max] = world.bounds;
    let panel = 600.0;
    let ph = (panel * (max[1] - min[1]) / (max[0] - min[0])).ceil() + 20.0;
    let mut c = Canvas::new(3 * panel as usize, ph as usize, WHITE);
    let picks = [
        0,
        3.min(sets.len().saturating_sub(1)),
        sets.len().saturating_sub(1),
    ];
    for (i, &s) in picks.iter().enumerate() {
        let v = View::fit(min, max, [i as f64 * panel, 0.0], panel, ph);
        draw_walls(&mut c, &v, world);
        for (k, n) in map.nodes.iter().enumerate() {
            draw_depth_map(&mut c, &v, map, k, n.world_pose, GREY);
        }
        if let Some(set) = sets.get(s) {
            for (p, &cand) in set.poses.iter().zip(&set.nodes) {
                let node = nodes.get(cand).copied().unwrap_or(0);
                let wp = map.nodes[node].world_pose * *p;
                c.disc(v.px([wp.x, wp.y]), 1.5, PALETTE[node % PALETTE.len()]);
            }
        }
        c.disc(v.px([truth.x, truth.y]), 5.0, DARK);
        c.rect(
            [i as f64 * panel, 0.0],
            [(i + 1) as f64 * panel - 1.0, ph - 1.0],
            DARK,
        );
    }
    c.save_png(path)
}

/// Fig. 20: results at every test position, and the error distribution.
///
/// # Errors
/// [`FormatError`] when the file cannot be written.
pub fn error_distribution(
    result: &ExperimentResult,
    world: &HybridWorld,
    path: &Path,
) -> Result<(), FormatError> {
    let [min, max] = world.bounds;
    let (mw, side) = (900.0, 400.0);
    let mh = (mw * (max[1] - min[1]) / (max[0] - min[0])).ceil() + 20.0;
    let mut c = Canvas::new((mw + 2.0 * side) as usize, mh.max(side) as usize, WHITE);
    let v = View::fit(min, max, [0.0, 0.0], mw, mh);
    draw_walls(&mut c, &v, world);
    for n in &world.node_poses {
        draw_frame(&mut c, &v, *n, PALETTE[1]);
    }
    for r in &result.per_trial {
        let t = v.px([r.truth.x, r.truth.y]);
        c.disc(t, 2.5, PALETTE[2]);
        match r.estimate {
            Some(e) => c.line(t, v.px([e.x, e.y]), PALETTE[0]),
            None => c.disc(t, 5.0, PALETTE[0]),
        }
    }
    // Δx–Δy scatter, ±100 mm, rings at 50 and 100 mm.
    let (ox, s) = (mw + 0.5 * side, (side - 40.0) / 200.0);
    let centre = [ox, side / 2.0];
    for ring in [50.0, 100.0] {
        for k in 0..360 {
            let a = f64::from(k).to_radians();
            c.set(
                (centre[0] + ring * s * a.cos()) as i64,
                (centre[1] + ring * s * a.sin()) as i64,
                GREY,
            );
        }
    }
    c.line(
        [centre[0] - 100.0 * s, centre[1]],
        [centre[0] + 100.0 * s, centre[1]],
        GREY,
    );
    c.line(
        [centre[0], centre[1] - 100.0 * s],
        [centre[0], centre[1] + 100.0 * s],
        GREY,
    );
    for r in result.per_trial.iter().filter(|r| r.node.is_some()) {
        let [dx, dy] = [
            r.error[0].clamp(-100.0, 100.0),
            r.error[1].clamp(-100.0, 100.0),
        ];
        c.disc([centre[0] + dx * s, centre[1] - dy * s], 2.0, PALETTE[0]);
    }
    // |Δθ| histogram, 0.25° bins to 5°.
    let bins = 20usize;
    let mut counts = vec![0usize; bins];
    for r in result.per_trial.iter().filter(|r| r.node.is_some()) {
        counts[((r.error[2].abs() / 0.25) as usize).min(bins - 1)] += 1;
    }
    let top = counts.iter().copied().max().unwrap_or(1).max(1) as f64;
    let (hx, hw, base) = (mw + side + 20.0, (side - 40.0) / bins as f64, side - 20.0);
    for (b, &n) in counts.iter().enumerate() {
        let hgt = (side - 40.0) * n as f64 / top;
        for x in 0..(hw as i64 - 1) {
            c.line(
                [hx + b as f64 * hw + x as f64, base],
                [hx + b as f64 * hw + x as f64, base - hgt],
                PALETTE[1],
            );
        }
    }
    c.line([hx, base], [hx + side - 40.0, base], DARK);
    c.save_png(path)
}
