//! `objloc localize`: run the particle filter over a dataset and write the estimated trajectory.
//! A frames dataset (depth PNGs, see `objloc_core::dataset`) is perceived first: each frame is
//! segmented, and each view's `T̃` and PVHK descriptor computed here.

use objloc_core::dataset::{Dataset, DepthFrames, Frame};
use objloc_core::object_map::ObjectMap;
use objloc_core::tum::{StampedPose, write_tum};
use objloc_glsor3d::appearance::{Calibration, dataset_appearance_with};
use objloc_glsor3d::frame_observations::{FrameObservationConfig, observe_frames};
use objloc_glsor3d::partial_view::PositionEstimator;
use objloc_glsor3d::segmentation::SegmentationConfig;
use objloc_pf::hypotheses::{Hypotheses, HypothesisConfig, cluster_particles};
use objloc_pf::{
    Appearance, Association, FilterConfig, Particles, StepReport, UpdateModel, run_dataset,
};
use objloc_pvhk::ModelLibrary;
use std::path::{Path, PathBuf};

/// Localize globally in a dataset with the GLSOR-3D particle filter.
///
/// Example: `objloc localize --dataset data/lab-7 --update position --particles 2000 --seed 1 --out est.tum`
#[derive(clap::Args)]
pub struct Args {
    /// Dataset directory (see `objloc simulate`).
    #[arg(long)]
    pub dataset: PathBuf,
    /// Object map (JSON); the dataset's own map.json when omitted.
    #[arg(long)]
    pub map: Option<PathBuf>,
    /// Update model: position (Sec. III-A), class (III-B), glsor3d (III-C).
    #[arg(long, default_value = "position")]
    pub update: UpdateModel,
    /// Number of particles J.
    #[arg(long, default_value_t = 2000)]
    pub particles: usize,
    /// Marginal over assignments: auto, enumerate, column-sweep, independent, literal-sum.
    #[arg(long, default_value = "auto", value_parser = parse_association)]
    pub association: Association,
    /// Object-model library (JSON, from `objloc model build`); needed by `class` and `glsor3d`.
    #[arg(long)]
    pub models: Option<PathBuf>,
    /// ε: with the class and glsor3d updates, mix each appearance likelihood with its mean,
    /// (1 − ε)·p + ε·mean, so that no single descriptor is trusted absolutely (0 = Eq. 5 / 7 as
    /// printed); the GLSOR-3D experiment's 0.3 by default.
    #[arg(long, default_value_t = 0.3, value_parser = parse_probability)]
    pub appearance_outlier: f64,
    /// β: with the glsor3d update, blend Eq. 7 with the class level,
    /// (1 − β)·p(d | c, v) + β·p(d | c), so that a misrecognised view cannot lock a wrong mode
    /// (0 = Eq. 7 as printed); the GLSOR-3D experiment's 0.3 by default.
    #[arg(long, default_value_t = 0.3, value_parser = parse_probability)]
    pub class_blend: f64,
    /// σ_T of Eq. 4 (metres); the dataset's sensor σ when omitted.
    #[arg(long)]
    pub sigma: Option<f64>,
    /// Seed of every random draw.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Estimated trajectory (TUM) to write.
    #[arg(long)]
    pub out: PathBuf,
    /// Print the per-step reports (estimate, covariance, weight near it) as JSON.
    #[arg(long)]
    pub json: bool,
    /// Directory for particle snapshots, `particles_stepNNNN.ply` (x, y, z = 0, theta, weight),
    /// which CloudCompare or Open3D open and `objloc report --particles` draws.
    #[arg(long)]
    pub particles_ply: Option<PathBuf>,
    /// Steps to snapshot (comma-separated); the first, quarter, half, three-quarter and last
    /// steps when omitted.
    #[arg(long, value_delimiter = ',', requires = "particles_ply")]
    pub snapshot_steps: Option<Vec<usize>>,
    /// Frames datasets: the smallest segment reported as an object (pixels).
    #[arg(long, default_value_t = 150)]
    pub min_pixels: usize,
    /// Frames datasets: push each `T̃` away from the camera along its ray by this many metres
    /// (0 = the visible surface's centroid).
    #[arg(long, default_value_t = 0.0)]
    pub ray_offset: f64,
}

/// Parses an association method name.
pub fn parse_association(s: &str) -> Result<Association, String> {
    match s {
        "auto" => Ok(Association::Auto),
        "enumerate" => Ok(Association::Enumerate),
        "column-sweep" => Ok(Association::ColumnSweep),
        "independent" => Ok(Association::Independent),
        "literal-sum" => Ok(Association::LiteralSum),
        _ => Err(format!(
            "unknown association `{s}`, expected auto, enumerate, column-sweep, independent or literal-sum"
        )),
    }
}

/// A probability in [0, 1] (ε, β).
pub fn parse_probability(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if (0.0..=1.0).contains(&v) => Ok(v),
        _ => Err(format!("`{s}` is not a number in [0, 1]")),
    }
}

/// Runs the filter over a dataset and returns its per-step reports; `models` are needed by the
/// `class` and `glsor3d` updates, whose evidence comes from the observations' descriptors,
/// adjusted by `cal`.
pub fn localize(
    ds: &Dataset,
    cfg: FilterConfig,
    update: UpdateModel,
    models: Option<(&ModelLibrary, &Calibration)>,
    seed: u64,
) -> anyhow::Result<Vec<StepReport>> {
    localize_with(ds, cfg, update, models, seed, |_, _| Ok(()))
}

/// [`localize`], calling `snapshot(step, particles)` after every step (e.g. to write them).
pub fn localize_with(
    ds: &Dataset,
    cfg: FilterConfig,
    update: UpdateModel,
    models: Option<(&ModelLibrary, &Calibration)>,
    seed: u64,
    mut snapshot: impl FnMut(usize, &Particles) -> anyhow::Result<()>,
) -> anyhow::Result<Vec<StepReport>> {
    let tables = match (update, models) {
        (UpdateModel::Position, _) => vec![Appearance::None; ds.len()],
        (_, None) => anyhow::bail!(
            "update `{update:?}` needs object models: pass --models LIBRARY.json (see `objloc model build`)"
        ),
        (_, Some((lib, cal))) => dataset_appearance_with(ds, lib, update, cal)?,
    };
    let bar = super::progress::bar(ds.len(), "localizing");
    let mut failed = None;
    let reports = run_dataset(
        ds,
        cfg,
        seed,
        |t| tables[t].clone(),
        |t, pf, _| {
            bar.inc(1);
            if failed.is_none() {
                failed = snapshot(t, pf.particles()).err();
            }
        },
    )?;
    bar.finish_and_clear();
    failed.map_or(Ok(reports), Err)
}

/// The estimates as a TUM trajectory stamped like the dataset's frames.
#[must_use]
pub fn trajectory(ds: &Dataset, reports: &[StepReport]) -> Vec<StampedPose> {
    reports
        .iter()
        .zip(&ds.frames)
        .map(|(r, f)| StampedPose {
            stamp: f.stamp,
            pose: r.estimate.pose,
        })
        .collect()
}

/// A frames dataset's observations, perceived from its depth PNGs: segmentation, the object
/// sensor's range and field of view, and (when `library` is given) PVHK descriptors with the
/// library's parameters.
pub fn perceive(
    ds: &Dataset,
    frames: &DepthFrames,
    dir: &Path,
    library: Option<&ModelLibrary>,
    min_pixels: usize,
    ray_offset: f64,
) -> anyhow::Result<Vec<Frame>> {
    if !(ray_offset.is_finite() && ray_offset >= 0.0) {
        anyhow::bail!("--ray-offset must be a finite, non-negative distance");
    }
    let estimator = if ray_offset == 0.0 {
        PositionEstimator::SurfaceCentroid
    } else {
        PositionEstimator::RayOffset(ray_offset)
    };
    let cfg = FrameObservationConfig {
        segmentation: SegmentationConfig {
            min_points: min_pixels,
            estimator,
            ..SegmentationConfig::default()
        },
        pvhk: library
            .and_then(|l| l.models().first())
            .map(|m| m.pvhk.clone()),
        describe_border_views: false,
    };
    Ok(observe_frames(ds, frames, dir, &cfg)?)
}

/// Runs the subcommand.
pub fn run(a: &Args) -> anyhow::Result<()> {
    let (mut ds, frames) = Dataset::load_with_frames(&a.dataset)?;
    if let Some(m) = &a.map {
        ds.map = ObjectMap::load(m)?;
    }
    let mut cfg = FilterConfig {
        particles: a.particles,
        ..FilterConfig::default()
    };
    cfg.update.sigma_position = a.sigma.unwrap_or(ds.meta.sensor.sigma_position);
    cfg.health.view.sensor = ds.meta.sensor;
    cfg.update.association = a.association;
    let models = a
        .models
        .as_deref()
        .map(|p| load_models(p, &ds))
        .transpose()?;
    if let Some(f) = &frames {
        let library = models
            .as_ref()
            .filter(|_| a.update != UpdateModel::Position);
        ds.frames = perceive(&ds, f, &a.dataset, library, a.min_pixels, a.ray_offset)?;
    }
    let steps = snapshot_steps(a.snapshot_steps.as_deref(), ds.len());
    let mut hypotheses = Vec::with_capacity(ds.len());
    let cal = Calibration {
        outlier: a.appearance_outlier,
        class_blend: a.class_blend,
        ..Calibration::default()
    };
    let with_models = models.as_ref().map(|m| (m, &cal));
    let reports = localize_with(&ds, cfg, a.update, with_models, a.seed, |t, p| {
        hypotheses.push(cluster_particles(p, &HypothesisConfig::default()));
        match &a.particles_ply {
            Some(dir) if steps.contains(&t) => write_particles(dir, t, p),
            _ => Ok(()),
        }
    })?;
    write_tum(&a.out, &trajectory(&ds, &reports))?;
    if a.json {
        // Each step's report with the places still possible, heaviest first.
        #[derive(serde::Serialize)]
        struct StepJson<'a> {
            #[serde(flatten)]
            report: &'a StepReport,
            hypotheses: &'a Hypotheses,
        }
        let steps: Vec<StepJson> = reports
            .iter()
            .zip(&hypotheses)
            .map(|(report, hypotheses)| StepJson { report, hypotheses })
            .collect();
        super::print_json(&steps)?;
    }
    Ok(())
}

/// The steps to snapshot: those asked for, or five spread over the run.
fn snapshot_steps(asked: Option<&[usize]>, len: usize) -> Vec<usize> {
    match asked {
        Some(s) => s.to_vec(),
        None if len == 0 => Vec::new(),
        None => (0..5).map(|k| k * (len - 1) / 4).collect(),
    }
}

/// Writes `dir/particles_stepNNNN.ply`: one vertex per particle at z = 0, with its heading and
/// normalized weight as scalar channels.
fn write_particles(dir: &std::path::Path, step: usize, p: &Particles) -> anyhow::Result<()> {
    std::fs::create_dir_all(dir)?;
    let points: Vec<[f64; 3]> = p.x.iter().zip(&p.y).map(|(&x, &y)| [x, y, 0.0]).collect();
    objloc_mesh::ply::write_point_cloud_ply(
        &dir.join(format!("particles_step{step:04}.ply")),
        &points,
        &[("theta", &p.theta), ("weight", &p.weight)],
    )?;
    Ok(())
}

/// The object models of `objloc model build` (a directory or its `library.json`, one
/// `ModelLibrary` per range band), or a single `ModelLibrary` file. Of a banded library, the
/// band whose camera range is nearest (in ratio) to the dataset's median observation range
/// serves the whole run; band 0 when the dataset has no observations yet (frames datasets).
fn load_models(path: &std::path::Path, ds: &Dataset) -> anyhow::Result<ModelLibrary> {
    let banded = match objloc_recognition::load_library(path) {
        Ok(b) => b,
        Err(banded_error) => {
            return ModelLibrary::load(path).or(Err(banded_error.into()));
        }
    };
    let mut ranges: Vec<f64> = ds
        .frames
        .iter()
        .flat_map(|f| &f.objects)
        .map(|o| o.position[0].hypot(o.position[1]))
        .filter(|r| r.is_finite() && *r > 0.0)
        .collect();
    ranges.sort_by(f64::total_cmp);
    let band = match ranges.get(ranges.len() / 2) {
        Some(&median) => banded
            .bands()
            .iter()
            .enumerate()
            .filter(|(_, b)| b.range_m.is_finite() && b.range_m > 0.0)
            .min_by(|(_, a), (_, b)| {
                (a.range_m / median)
                    .ln()
                    .abs()
                    .total_cmp(&(b.range_m / median).ln().abs())
            })
            .map_or(0, |(i, _)| i),
        None => 0,
    };
    Ok(banded.bands()[band].library.clone())
}

#[cfg(test)]
mod tests {
    use super::parse_probability;

    #[test]
    fn probabilities_outside_the_unit_interval_are_refused() {
        for ok in ["0", "0.3", "1"] {
            assert!(parse_probability(ok).is_ok(), "{ok}");
        }
        for bad in ["-0.1", "1.5", "NaN", "inf", "abc", ""] {
            let e = parse_probability(bad).unwrap_err();
            assert!(e.contains("[0, 1]"), "{bad}: {e}");
        }
    }
}
