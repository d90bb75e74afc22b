//! PNG figures of runs and experiments, drawn with `plotters` and the embedded DejaVu Sans font
//! (Bitstream Vera licence, `assets/DejaVuSans.LICENSE`), so no system font is needed:
//!
//! - [`error_per_step`]: error against step for several series (GLSOR-3D's Fig. 7);
//! - [`trajectory_map`]: the world ([`MapView`]: walls, object outlines turned by their
//!   heading, labels clear of them) with the ground-truth and estimated trajectories;
//! - [`belief_panel`]: the particles coloured by weight, the hypotheses as covariance
//!   ellipses, zoomed to the weight with the whole map as an inset (Fig. 6 and Fig. 9);
//! - [`timeline`]: errors, the failure flag, particles injected and hypotheses per step;
//! - [`particle_animation`]: the particle cloud over a run, as an animated PNG;
//! - [`recognition_panels`]: per observation, the class and view-angle posteriors vs the truth;
//! - [`confusion_matrix`]: recognition counts of (true class, predicted class);
//! - [`reliability_diagram`]: how often recognition is right at each confidence;
//! - [`hybrid_figures`]: the hybrid-map paper's Fig. 13 ([`alignment_map`]), Fig. 16
//!   ([`sample_convergence`]) and Fig. 20 ([`localization_results`]).

mod animation;
mod belief;
mod confusion_matrix;
mod error_per_step;
mod hybrid;
mod map_canvas;
mod recognition;
mod reliability_diagram;
mod timeline;
mod trajectory_map;

pub use animation::{AnimationFrame, particle_animation};
pub use belief::belief_panel;
pub use confusion_matrix::confusion_matrix;
pub use error_per_step::error_per_step;
pub use hybrid::{
    alignment_map, hybrid_figures, localization_results, sample_convergence, world_view,
};
pub use map_canvas::{MapView, ObjectOutline};
pub use recognition::{RecognitionColumn, recognition_panels};
pub use reliability_diagram::reliability_diagram;
pub use timeline::{TimelineStep, timeline};
pub use trajectory_map::trajectory_map;

use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};
use std::path::Path;
use std::sync::Once;

static FONT: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");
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

pub(crate) fn fail(path: &Path) -> impl Fn(String) -> FigureError + '_ {
    move |message| FigureError {
        path: path.display().to_string(),
        message,
    }
}

pub(crate) fn register() {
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

pub(crate) const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(90, 90, 90),
];

/// The chart's series labels in a black-bordered box at `position`, 13 px, on white mixed to
/// `opacity` (so data behind the box still shows).
pub(crate) fn series_legend<'a, DB, CT>(
    chart: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
    opacity: f64,
) -> Result<(), String>
where
    DB: DrawingBackend + 'a,
    CT: plotters::coord::CoordTranslate,
{
    chart
        .configure_series_labels()
        .position(position)
        .background_style(WHITE.mix(opacity))
        .border_style(BLACK)
        .label_font(("sans-serif", 13))
        .draw()
        .map_err(|e| e.to_string())
}

/// Encodes an RGB8 buffer with the `png` crate (plotters' own encoder would pull in `image`).
pub(crate) fn write_rgb_png(path: &Path, w: u32, h: u32, rgb: &[u8]) -> Result<(), FigureError> {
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
    use objloc_core::Se2;
    use objloc_core::object_map::{Bounds, MAP_VERSION, MapObject, ObjectMap};
    use objloc_pf::Particles;

    /// A written PNG's width, height and pixels, for the figure tests of every module.
    pub(super) fn decode(path: &Path) -> (u32, u32, Vec<u8>) {
        let dec = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
        let mut reader = dec.read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size().unwrap()];
        let info = reader.next_frame(&mut buf).unwrap();
        buf.truncate(info.buffer_size());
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
        let parts = Particles {
            x: (0..500).map(|i| f64::from(i % 50) * 0.1).collect(),
            y: (0..500).map(|i| f64::from(i / 50) * 0.4).collect(),
            theta: vec![0.0; 500],
            weight: (0..500).map(|i| f64::from(i % 7)).collect(),
        };
        let view = MapView::new(&map);
        belief_panel(
            &g,
            "particles",
            &view,
            &parts,
            &[],
            Some(Se2::new(1.0, 1.0, 0.0)),
            Some(Se2::new(1.1, 1.0, 0.1)),
        )
        .unwrap();
        let (w, _, px) = decode(&g);
        assert_eq!(w, 720 + 68 + map_canvas::LEGEND_WIDTH);
        // The estimate is drawn in red, the heaviest particles in dark viridis purple.
        assert!(px.chunks(3).any(|c| c[0] > 180 && c[1] < 60 && c[2] < 60));
        assert!(px.chunks(3).any(|c| c == [68, 1, 84]));
    }

    #[test]
    fn trajectories_and_confusion_are_drawn() {
        let dir = tempfile::tempdir().unwrap();
        let map = ObjectMap {
            version: MAP_VERSION,
            bounds: Bounds {
                min: [0.0, 0.0],
                max: [6.0, 3.0],
            },
            free_space: None,
            objects: vec![],
        };
        let gt: Vec<Se2> = (0..30)
            .map(|i| Se2::new(0.5 + 0.15 * f64::from(i), 1.5, 0.0))
            .collect();
        let est: Vec<Se2> = gt.iter().map(|p| Se2::new(p.x, p.y + 0.5, 0.0)).collect();
        let f = dir.path().join("traj.png");
        trajectory_map(&f, "run", &MapView::new(&map), &gt, &est).unwrap();
        let (_, _, px) = decode(&f);
        assert!(
            px.chunks(3).any(|c| c[0] > 180 && c[1] < 60 && c[2] < 60),
            "estimate in red"
        );
        assert!(
            px.chunks(3).any(|c| c[1] > 120 && c[0] < 60 && c[2] < 60),
            "truth in green"
        );

        let names: Vec<String> = ["chair", "sofa"].iter().map(|s| s.to_string()).collect();
        let g = dir.path().join("confusion.png");
        confusion_matrix(&g, "confusion", &names, &names, &[vec![9, 1], vec![0, 10]]).unwrap();
        let (w, h, px) = decode(&g);
        assert_eq!((w, h), (140 + 140 + 20, 60 + 140 + 110));
        // The full-row cell is dark blue, the empty one white.
        assert!(px.chunks(3).any(|c| c[0] < 10 && c[1] < 10 && c[2] > 240));
        let bad = confusion_matrix(&g, "c", &names, &names, &[vec![1, 2, 3], vec![0, 1]]);
        assert!(
            bad.unwrap_err()
                .to_string()
                .contains("row 0 has 3 counts, expected 2")
        );
    }
}
