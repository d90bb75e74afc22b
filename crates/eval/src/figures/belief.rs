//! What the filter believes at one step: the particles coloured by weight (with a colour
//! bar), the hypotheses as 2σ covariance ellipses labelled with their weight, the truth and the
//! estimate; zoomed to where the weight is, with the whole map as an inset (GLSOR-3D's Fig. 6
//! and Fig. 9).

use super::FigureError;
use super::map_canvas::{
    ESTIMATE, MapView, Mark, Pixels, TRUTH, draw_map_figure, draw_pose, draw_world, in_window,
};
use objloc_core::Se2;
use objloc_pf::Particles;
use objloc_pf::hypotheses::Hypothesis;
use plotters::prelude::*;
use std::path::Path;

/// Colour of the hypotheses' ellipses and labels.
const HYPOTHESIS: RGBColor = RGBColor(230, 120, 0);

/// Hypotheses lighter than this are not drawn.
const MIN_DRAWN_WEIGHT: f64 = 0.01;

/// The belief at one step, over the window where the weight is (the whole map while the
/// particles are still spread over most of it).
pub fn belief_panel(
    path: &Path,
    title: &str,
    view: &MapView,
    particles: &Particles,
    hypotheses: &[Hypothesis],
    truth: Option<Se2>,
    estimate: Option<Se2>,
) -> Result<(), FigureError> {
    let window = zoom_window(view, particles, truth);
    let j = particles.len().max(1) as f64;
    let total: f64 = particles.weight.iter().sum::<f64>().max(f64::MIN_POSITIVE);
    // Weight × J: 1 is the uniform weight, whatever the number of particles.
    let rel: Vec<f64> = particles.weight.iter().map(|w| w / total * j).collect();
    let top = rel.iter().copied().fold(1.0f64, f64::max);
    let mut order: Vec<usize> = (0..particles.len()).collect();
    order.sort_by(|&a, &b| rel[a].total_cmp(&rel[b]));
    let legend = [
        ("particle".to_string(), Mark::Dot(weight_colour(1.0))),
        ("hypothesis (2σ)".to_string(), Mark::Ring(HYPOTHESIS)),
        ("ground truth".to_string(), Mark::Arrow(TRUTH)),
        ("estimate".to_string(), Mark::Arrow(ESTIMATE)),
        ("object".to_string(), Mark::Outline),
    ];
    let shown = window.unwrap_or(view.bounds);
    let dot = if window.is_some() { 3 } else { 2 };
    draw_map_figure(
        path,
        title,
        view,
        window,
        &legend,
        |chart| {
            let dots = order
                .iter()
                .filter(|&&i| in_window([particles.x[i], particles.y[i]], shown, 0.0))
                .map(|&i| {
                    Circle::new(
                        (particles.x[i], particles.y[i]),
                        dot,
                        weight_colour(rel[i] / top).filled(),
                    )
                });
            chart.draw_series(dots).map_err(|e| e.to_string())?;
            for h in hypotheses.iter().filter(|h| h.weight >= MIN_DRAWN_WEIGHT) {
                let ring = ellipse(h);
                if !ring.iter().any(|&p| in_window([p.0, p.1], shown, 0.0)) {
                    continue;
                }
                chart
                    .draw_series(std::iter::once(PathElement::new(
                        ring.clone(),
                        HYPOTHESIS.stroke_width(2),
                    )))
                    .map_err(|e| e.to_string())?;
                let right = ring
                    .iter()
                    .copied()
                    .fold(ring[0], |a, b| if b.0 > a.0 { b } else { a });
                let text = format!("w {:.2}", h.weight);
                chart
                    .draw_series(std::iter::once(
                        EmptyElement::at(right)
                            + Rectangle::new([(4, -9), (56, 9)], WHITE.mix(0.85).filled())
                            + Text::new(
                                text,
                                (6, -8),
                                ("sans-serif", 14).into_font().color(&HYPOTHESIS),
                            ),
                    ))
                    .map_err(|e| e.to_string())?;
            }
            for (pose, color) in [(truth, TRUTH), (estimate, ESTIMATE)] {
                if let Some(p) = pose.filter(|p| in_window([p.x, p.y], shown, 0.0)) {
                    draw_pose(chart, p, color, 24.0)?;
                }
            }
            Ok(())
        },
        |area, y| {
            let y = colour_bar(area, y, top)?;
            match window {
                Some(w) => inset(area, y, view, w, particles),
                None => Ok(()),
            }
        },
    )
}

/// The window around the particles that hold the weight (the 1st to 99th weighted
/// percentiles, and the truth), 1 m of margin, at least 3 m across; `None` when that is
/// most of the map anyway.
fn zoom_window(view: &MapView, p: &Particles, truth: Option<Se2>) -> Option<[[f64; 2]; 2]> {
    if p.is_empty() {
        return None;
    }
    let quantiles = |v: &[f64]| {
        let mut idx: Vec<usize> = (0..v.len()).collect();
        idx.sort_by(|&a, &b| v[a].total_cmp(&v[b]));
        let total: f64 = p.weight.iter().sum();
        let (mut acc, mut lo, mut hi) = (0.0, v[idx[0]], v[idx[idx.len() - 1]]);
        let mut lo_set = false;
        for &i in &idx {
            acc += p.weight[i] / total;
            if !lo_set && acc >= 0.01 {
                lo = v[i];
                lo_set = true;
            }
            if acc >= 0.99 {
                hi = v[i];
                break;
            }
        }
        (lo, hi)
    };
    let (mut x0, mut x1) = quantiles(&p.x);
    let (mut y0, mut y1) = quantiles(&p.y);
    if let Some(t) = truth {
        (x0, x1, y0, y1) = (x0.min(t.x), x1.max(t.x), y0.min(t.y), y1.max(t.y));
    }
    let [lo, hi] = view.bounds;
    let grow = |a: f64, b: f64, min: f64, max: f64| {
        let (c, half) = ((a + b) / 2.0, ((b - a) / 2.0 + 1.0).max(1.5));
        let (mut a, mut b) = (c - half, c + half);
        if a < min {
            (a, b) = (min, (min + 2.0 * half).min(max));
        }
        if b > max {
            (a, b) = ((max - 2.0 * half).max(min), max);
        }
        (a, b)
    };
    let (x0, x1) = grow(x0, x1, lo[0], hi[0]);
    let (y0, y1) = grow(y0, y1, lo[1], hi[1]);
    let share = (x1 - x0) * (y1 - y0) / ((hi[0] - lo[0]) * (hi[1] - lo[1])).max(1e-9);
    (share < 0.5).then_some([[x0, y0], [x1, y1]])
}

/// The 2σ ellipse of a hypothesis' (x, y) covariance, as a closed polyline.
fn ellipse(h: &Hypothesis) -> Vec<(f64, f64)> {
    let (a, b, d) = (h.covariance[0], h.covariance[1], h.covariance[4]);
    // Eigen-decomposition of the symmetric 2 × 2 block.
    let mean = (a + d) / 2.0;
    let r = (((a - d) / 2.0).powi(2) + b * b).sqrt();
    let (l1, l2) = ((mean + r).max(0.0), (mean - r).max(0.0));
    let phi = 0.5 * (2.0 * b).atan2(a - d);
    // At least 5 cm across, so a converged hypothesis stays visible.
    let (s1, s2) = ((2.0 * l1.sqrt()).max(0.05), (2.0 * l2.sqrt()).max(0.05));
    (0..=48)
        .map(|k| {
            let t = f64::from(k) / 48.0 * std::f64::consts::TAU;
            let (u, v) = (s1 * t.cos(), s2 * t.sin());
            (
                h.mean.x + u * phi.cos() - v * phi.sin(),
                h.mean.y + u * phi.sin() + v * phi.cos(),
            )
        })
        .collect()
}

/// The vertical colour bar of weight × J from 0 to `top`; returns the first free row.
fn colour_bar(area: &Pixels<'_>, y: i32, top: f64) -> Result<i32, String> {
    let e = |e: DrawingAreaErrorKind<_>| e.to_string();
    let (x, h) = (14, 160);
    area.draw(&Text::new(
        "weight × J (1 = uniform)",
        (8, y),
        ("sans-serif", 13),
    ))
    .map_err(e)?;
    let y0 = y + 22;
    for k in 0..h {
        let c = weight_colour(1.0 - f64::from(k) / f64::from(h));
        area.draw(&Rectangle::new(
            [(x, y0 + k), (x + 18, y0 + k + 1)],
            c.filled(),
        ))
        .map_err(e)?;
    }
    area.draw(&Rectangle::new(
        [(x, y0), (x + 18, y0 + h)],
        BLACK.stroke_width(1),
    ))
    .map_err(e)?;
    for (f, v) in [(0.0, top), (0.5, top / 2.0), (1.0, 0.0)] {
        let ty = y0 + (f * f64::from(h)) as i32;
        area.draw(&PathElement::new(vec![(x + 18, ty), (x + 23, ty)], BLACK))
            .map_err(e)?;
        area.draw(&Text::new(
            format!("{v:.2}"),
            (x + 27, ty - 7),
            ("sans-serif", 13),
        ))
        .map_err(e)?;
    }
    Ok(y0 + h + 24)
}

/// The whole map, small, with the particles and the zoomed window outlined.
fn inset(
    area: &Pixels<'_>,
    y: i32,
    view: &MapView,
    window: [[f64; 2]; 2],
    p: &Particles,
) -> Result<(), String> {
    let e = |e: DrawingAreaErrorKind<_>| e.to_string();
    let [lo, hi] = view.bounds;
    let w = 170i32;
    let h = ((f64::from(w) * (hi[1] - lo[1]) / (hi[0] - lo[0]).max(1e-9)) as i32).clamp(60, 300);
    area.draw(&Text::new("whole map", (8, y), ("sans-serif", 13)))
        .map_err(e)?;
    let sub = area.clone().shrink((8, y + 18), (w as u32, h as u32));
    let mut chart = ChartBuilder::on(&sub)
        .build_cartesian_2d(lo[0]..hi[0], lo[1]..hi[1])
        .map_err(|e| e.to_string())?;
    draw_world(&mut chart, view, view.bounds)?;
    let step = (p.len() / 2000).max(1);
    chart
        .draw_series(
            (0..p.len())
                .step_by(step)
                .map(|i| Circle::new((p.x[i], p.y[i]), 1, weight_colour(0.5).filled())),
        )
        .map_err(|e| e.to_string())?;
    chart
        .draw_series(std::iter::once(Rectangle::new(
            [(window[0][0], window[0][1]), (window[1][0], window[1][1])],
            ESTIMATE.stroke_width(2),
        )))
        .map_err(|e| e.to_string())?;
    sub.draw(&Rectangle::new(
        [(0, 0), (w - 1, h - 1)],
        BLACK.stroke_width(1),
    ))
    .map_err(e)?;
    Ok(())
}

/// The colour of a weight `t` (a share of the largest, in [0, 1]): viridis reversed, so that
/// heavy particles are dark and stand out on the white map while light ones fade to yellow.
pub(crate) fn weight_colour(t: f64) -> RGBColor {
    viridis(1.0 - t)
}

/// The viridis colour map at `t` in [0, 1] (five of its stops, linearly interpolated).
pub(crate) fn viridis(t: f64) -> RGBColor {
    const STOPS: [[f64; 3]; 5] = [
        [68.0, 1.0, 84.0],
        [59.0, 82.0, 139.0],
        [33.0, 145.0, 140.0],
        [94.0, 201.0, 98.0],
        [253.0, 231.0, 37.0],
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    } * 4.0;
    let k = (t.floor() as usize).min(3);
    let f = t - k as f64;
    let c = |i: usize| (STOPS[k][i] + f * (STOPS[k + 1][i] - STOPS[k][i])).round() as u8;
    RGBColor(c(0), c(1), c(2))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ellipses_follow_the_covariance() {
        let h = Hypothesis {
            weight: 1.0,
            mean: Se2::new(1.0, 2.0, 0.0),
            covariance: [0.04, 0.0, 0.0, 0.0, 0.01, 0.0, 0.0, 0.0, 0.01],
            particles: 10,
        };
        let ring = ellipse(&h);
        let max_dx = ring.iter().map(|p| (p.0 - 1.0).abs()).fold(0.0, f64::max);
        let max_dy = ring.iter().map(|p| (p.1 - 2.0).abs()).fold(0.0, f64::max);
        // 2σ: 0.4 m along x, 0.2 m along y.
        assert!(
            (max_dx - 0.4).abs() < 1e-9 && (max_dy - 0.2).abs() < 1e-3,
            "{max_dx} {max_dy}"
        );
        assert_eq!(viridis(0.0), RGBColor(68, 1, 84));
        assert_eq!(viridis(1.0), RGBColor(253, 231, 37));
    }
}
