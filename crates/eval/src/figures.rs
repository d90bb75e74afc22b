//! PNG figures of runs and experiments, drawn with `plotters` and the embedded DejaVu Sans font
//! (Bitstream Vera licence, `assets/DejaVuSans.LICENSE`), so no system font is needed:
//!
//! - [`error_per_step`]: error against step for several series (GLSOR-3D's Fig. 7);
//! - [`particle_snapshot`]: the map's objects, the particles, the truth and the estimate
//!   (Fig. 6 and Fig. 9).

use objloc_core::Se2;
use objloc_core::object_map::ObjectMap;
use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};
use std::path::Path;
use std::sync::Once;

static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

/// Why a figure could not be drawn.
#[derive(Debug, thiserror::Error)]
#[error("{path}: cannot draw figure: {message}")]
pub struct FigureError {
    /// The figure file.
    pub path: String,
    /// What went wrong.
    pub message: String,
}

fn fail(path: &Path) -> impl Fn(String) -> FigureError + '_ {
    move |message| FigureError {
        path: path.display().to_string(),
        message,
    }
}

fn register() {
    REGISTER.call_once(|| {
        // The bytes are a valid TTF; a failure here would be a build defect, not bad input.
        let _ = register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// One named curve: a value per step.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend label.
    pub name: String,
    /// Values, one per step.
    pub values: Vec<f64>,
}

const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(90, 90, 90),
];

/// Two stacked charts, position and heading error per step, one line per series.
pub fn error_per_step(
    path: &Path,
    title: &str,
    position: &[Series],
    heading: &[Series],
) -> Result<(), FigureError> {
    register();
    let err = fail(path);
    let (w, h) = (900u32, 700u32);
    let mut buf = vec![0u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
        let (top, bottom) = root.split_vertically(350);
        for (area, series, label) in [
            (top, position, "position error (m)"),
            (bottom, heading, "heading error (°)"),
        ] {
            let steps = series
                .iter()
                .map(|s| s.values.len())
                .max()
                .unwrap_or(1)
                .max(2);
            let ymax = series
                .iter()
                .flat_map(|s| s.values.iter().copied())
                .filter(|v| v.is_finite())
                .fold(0.0f64, f64::max)
                .max(1e-3)
                * 1.05;
            let mut chart = ChartBuilder::on(&area)
                .caption(
                    if label.starts_with("position") {
                        title
                    } else {
                        ""
                    },
                    ("sans-serif", 20),
                )
                .margin(10)
                .x_label_area_size(35)
                .y_label_area_size(55)
                .build_cartesian_2d(0f64..(steps - 1) as f64, 0f64..ymax)
                .map_err(|e| err(e.to_string()))?;
            chart
                .configure_mesh()
                .x_desc("step")
                .y_desc(label)
                .label_style(("sans-serif", 13))
                .draw()
                .map_err(|e| err(e.to_string()))?;
            for (i, s) in series.iter().enumerate() {
                let color = PALETTE[i % PALETTE.len()];
                let points = s
                    .values
                    .iter()
                    .enumerate()
                    .filter(|(_, v)| v.is_finite())
                    .map(|(t, v)| (t as f64, *v));
                chart
                    .draw_series(LineSeries::new(points, color.stroke_width(2)))
                    .map_err(|e| err(e.to_string()))?
                    .label(s.name.clone())
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                    });
            }
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .label_font(("sans-serif", 13))
                .draw()
                .map_err(|e| err(e.to_string()))?;
        }
        root.present().map_err(|e| err(e.to_string()))?;
    }
    write_rgb_png(path, w, h, &buf)
}

/// The map's objects (squares, labelled by class), particles (dots), the true pose (green
/// arrow) and the estimate (red arrow), seen from above.
pub fn particle_snapshot(
    path: &Path,
    title: &str,
    map: &ObjectMap,
    particles: &[[f64; 2]],
    truth: Option<Se2>,
    estimate: Option<Se2>,
) -> Result<(), FigureError> {
    register();
    let err = fail(path);
    let b = map.bounds;
    let (w, h) = (b.max[0] - b.min[0], b.max[1] - b.min[1]);
    let px = 700u32;
    let py = ((f64::from(px) * h / w) as u32).clamp(200, 1400) + 40;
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
            .label_style(("sans-serif", 12))
            .draw()
            .map_err(|e| err(e.to_string()))?;
        let dots = particles
            .iter()
            .map(|p| Circle::new((p[0], p[1]), 1, RGBColor(60, 60, 200).mix(0.35).filled()));
        chart.draw_series(dots).map_err(|e| err(e.to_string()))?;
        for o in &map.objects {
            let r = o.radius.unwrap_or(0.15).max(0.1);
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(o.x - r, o.y - r), (o.x + r, o.y + r)],
                    BLACK.stroke_width(2),
                )))
                .map_err(|e| err(e.to_string()))?;
            chart
                .draw_series(std::iter::once(Text::new(
                    o.class.clone(),
                    (o.x - r, o.y + r + 0.05),
                    ("sans-serif", 12),
                )))
                .map_err(|e| err(e.to_string()))?;
        }
        for (pose, color) in [
            (truth, RGBColor(20, 150, 20)),
            (estimate, RGBColor(210, 30, 30)),
        ] {
            if let Some(p) = pose {
                let tip = (p.x + 0.4 * p.theta.cos(), p.y + 0.4 * p.theta.sin());
                chart
                    .draw_series(std::iter::once(PathElement::new(
                        vec![(p.x, p.y), tip],
                        color.stroke_width(3),
                    )))
                    .map_err(|e| err(e.to_string()))?;
                chart
                    .draw_series(std::iter::once(Circle::new((p.x, p.y), 5, color.filled())))
                    .map_err(|e| err(e.to_string()))?;
            }
        }
        root.present().map_err(|e| err(e.to_string()))?;
    }
    write_rgb_png(path, px, py, &buf)
}

/// Encodes an RGB8 buffer with the `png` crate (plotters' own encoder would pull in `image`).
fn write_rgb_png(path: &Path, w: u32, h: u32, rgb: &[u8]) -> Result<(), FigureError> {
    let err = fail(path);
    let mut bytes = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut bytes, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut writer = enc.write_header().map_err(|e| err(e.to_string()))?;
        writer
            .write_image_data(rgb)
            .map_err(|e| err(e.to_string()))?;
    }
    objloc_core::error::write_atomic(path, &bytes).map_err(|e| err(e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use objloc_core::object_map::{Bounds, MAP_VERSION, MapObject};

    fn decode(path: &Path) -> (u32, u32, Vec<u8>) {
        let dec = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
        let mut reader = dec.read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size().unwrap()];
        let info = reader.next_frame(&mut buf).unwrap();
        (info.width, info.height, buf)
    }

    #[test]
    fn figures_are_written_and_not_blank() {
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("err.png");
        let s = |n: &str, k: f64| Series {
            name: n.into(),
            values: (0..20).map(|t| k / (1.0 + f64::from(t))).collect(),
        };
        error_per_step(
            &f,
            "error per step",
            &[s("a", 2.0), s("b", 1.0)],
            &[s("a", 90.0)],
        )
        .unwrap();
        let (w, h, px) = decode(&f);
        assert_eq!((w, h), (900, 700));
        assert!(
            px.iter().filter(|&&v| v < 128).count() > 2000,
            "the figure has lines and text"
        );

        let map = ObjectMap {
            version: MAP_VERSION,
            bounds: Bounds {
                min: [0.0, 0.0],
                max: [5.0, 4.0],
            },
            free_space: None,
            objects: vec![MapObject {
                id: 1,
                class: "sofa".into(),
                x: 2.0,
                y: 2.0,
                theta: 0.0,
                radius: Some(0.4),
            }],
        };
        let g = dir.path().join("p.png");
        let parts: Vec<[f64; 2]> = (0..500)
            .map(|i| [f64::from(i % 50) * 0.1, f64::from(i / 50) * 0.4])
            .collect();
        particle_snapshot(
            &g,
            "particles",
            &map,
            &parts,
            Some(Se2::new(1.0, 1.0, 0.0)),
            Some(Se2::new(1.1, 1.0, 0.1)),
        )
        .unwrap();
        let (w, _, px) = decode(&g);
        assert_eq!(w, 700);
        // The estimate is drawn in red.
        assert!(px.chunks(3).any(|c| c[0] > 180 && c[1] < 60 && c[2] < 60));
    }
}
