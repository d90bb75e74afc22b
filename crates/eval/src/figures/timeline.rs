//! A run on one step axis: position and heading error, the failure flag, particles injected by
//! recovery and the number of hypotheses, so convergence, a kidnap and the recovery after it
//! read at a glance.

use super::{FigureError, PALETTE, fail, register, write_rgb_png};
use plotters::prelude::*;
use std::path::Path;

/// One step of the timeline.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimelineStep {
    /// Position error (metres), when the step has ground truth.
    pub position_m: Option<f64>,
    /// Heading error (degrees), when the step has ground truth.
    pub heading_deg: Option<f64>,
    /// The failure flag.
    pub failure: bool,
    /// Particles injected by recovery.
    pub injected: usize,
    /// Hypotheses reported.
    pub hypotheses: usize,
}

const FAILURE_BAND: RGBColor = RGBColor(250, 215, 215);

/// Four stacked panels over steps `0..steps.len()` (integer ticks): position error with the
/// success bound `bounds.0` (metres), heading error with `bounds.1` (degrees), particles
/// injected, hypotheses; every panel shades the steps whose failure flag is raised.
pub fn timeline(
    path: &Path,
    title: &str,
    steps: &[TimelineStep],
    bounds: (f64, f64),
) -> Result<(), FigureError> {
    register();
    let err = fail(path);
    let (w, h) = (960u32, 760u32);
    let n = steps.len().max(2) as i32;
    let mut buf = vec![0u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
        let (head, body) = root.split_vertically(48);
        draw_header(&head, title).map_err(&err)?;
        let panels = body.split_by_breakpoints([] as [u32; 0], [200, 390, 540]);
        let max_of = |f: &dyn Fn(&TimelineStep) -> f64, floor: f64| {
            steps
                .iter()
                .map(f)
                .filter(|v| v.is_finite())
                .fold(floor, f64::max)
                * 1.08
        };
        let specs: [(&str, f64, Option<f64>); 4] = [
            (
                "position error (m)",
                max_of(&|s| s.position_m.unwrap_or(0.0), bounds.0 * 1.5),
                Some(bounds.0),
            ),
            (
                "heading error (°)",
                max_of(&|s| s.heading_deg.unwrap_or(0.0), bounds.1 * 1.5),
                Some(bounds.1),
            ),
            (
                "particles injected",
                max_of(&|s| s.injected as f64, 1.0),
                None,
            ),
            (
                "hypotheses",
                max_of(&|s| s.hypotheses as f64, 2.0).ceil(),
                None,
            ),
        ];
        for (k, (area, (label, ymax, bound))) in panels.iter().zip(specs).enumerate() {
            let last = k == 3;
            let mut chart = ChartBuilder::on(area)
                .margin_left(10)
                .margin_right(20)
                .margin_top(6)
                .x_label_area_size(if last { 42 } else { 22 })
                .y_label_area_size(70)
                .build_cartesian_2d(0..n, 0f64..ymax)
                .map_err(|e| err(e.to_string()))?;
            let mut mesh = chart.configure_mesh();
            mesh.light_line_style(RGBColor(240, 240, 240))
                .y_desc(label)
                .y_labels(if k >= 2 { 4 } else { 6 })
                .label_style(("sans-serif", 13));
            if last {
                mesh.x_desc("step");
            }
            if k >= 2 {
                // Counts (particles injected, hypotheses) are whole numbers.
                mesh.y_label_formatter(&|v| format!("{v:.0}"));
            }
            mesh.draw().map_err(|e| err(e.to_string()))?;
            let bands = steps.iter().enumerate().filter(|(_, s)| s.failure);
            chart
                .draw_series(bands.map(|(t, _)| {
                    Rectangle::new(
                        [(t as i32, 0.0), (t as i32 + 1, ymax)],
                        FAILURE_BAND.filled(),
                    )
                }))
                .map_err(|e| err(e.to_string()))?;
            if let Some(b) = bound {
                chart
                    .draw_series(DashedLineSeries::new(
                        [(0, b), (n, b)],
                        6,
                        4,
                        BLACK.mix(0.6).stroke_width(1),
                    ))
                    .map_err(|e| err(e.to_string()))?;
            }
            let color = PALETTE[k % PALETTE.len()];
            let value = |s: &TimelineStep| match k {
                0 => s.position_m,
                1 => s.heading_deg,
                2 => Some(s.injected as f64),
                _ => Some(s.hypotheses as f64),
            };
            if k == 2 {
                let bars = steps.iter().enumerate().filter(|(_, s)| s.injected > 0);
                chart
                    .draw_series(bars.map(|(t, s)| {
                        Rectangle::new(
                            [(t as i32, 0.0), (t as i32 + 1, s.injected as f64)],
                            color.filled(),
                        )
                    }))
                    .map_err(|e| err(e.to_string()))?;
                continue;
            }
            // A step plot for counts, a polyline for errors; gaps where a step has no truth.
            let mut run: Vec<(i32, f64)> = Vec::new();
            let mut runs = Vec::new();
            for (t, s) in steps.iter().enumerate() {
                match value(s).filter(|v| v.is_finite()) {
                    Some(v) if k == 3 => {
                        run.push((t as i32, v));
                        run.push((t as i32 + 1, v));
                    }
                    Some(v) => run.push((t as i32, v)),
                    None => runs.push(std::mem::take(&mut run)),
                }
            }
            runs.push(run);
            for r in runs.into_iter().filter(|r| !r.is_empty()) {
                chart
                    .draw_series(LineSeries::new(r, color.stroke_width(2)))
                    .map_err(|e| err(e.to_string()))?;
            }
        }
        root.present().map_err(|e| err(e.to_string()))?;
    }
    write_rgb_png(path, w, h, &buf)
}

/// The title and the key to the shading and the dashed lines, above the panels.
fn draw_header(
    area: &DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>,
    title: &str,
) -> Result<(), String> {
    let e = |e: DrawingAreaErrorKind<_>| e.to_string();
    area.draw(&Text::new(title.to_string(), (80, 6), ("sans-serif", 18)))
        .map_err(e)?;
    area.draw(&Rectangle::new(
        [(80, 30), (100, 44)],
        FAILURE_BAND.filled(),
    ))
    .map_err(e)?;
    area.draw(&Text::new(
        "failure flag raised (estimate not trusted)",
        (106, 30),
        ("sans-serif", 13),
    ))
    .map_err(e)?;
    area.draw(&PathElement::new(
        vec![(420, 37), (440, 37)],
        BLACK.mix(0.6).stroke_width(1),
    ))
    .map_err(e)?;
    area.draw(&Text::new("success bound", (446, 30), ("sans-serif", 13)))
        .map_err(e)?;
    Ok(())
}
