//! `objloc localize`: a dataset replayed through the one `Localizer` (objloc-localizer), the
//! estimated trajectory written as TUM. A frames dataset (depth PNGs, see
//! `objloc_core::dataset`) is perceived by the localizer itself: segmentation, `T̃`, PVHK.

use objloc_core::dataset::Dataset;
use objloc_core::object_map::ObjectMap;
use objloc_core::occupancy_grid::OccupancyGrid;
use objloc_core::tum::{StampedPose, write_tum};
use objloc_eval::run_steps::{StepRecord, steps_path, write_steps};
use objloc_localizer::replay::{FramesOnDisk, replay_dataset};
use objloc_localizer::{
    Evidence, Localizer, LocalizerConfig, LocalizerEstimate, MapBundle, ObjectUpdate, Preset,
};
use objloc_perception::partial_view::PositionEstimator;
use objloc_pf::{Association, Particles};
use objloc_pvhk::ModelLibrary;
use objloc_recognition::BandedLibrary;
use std::path::{Path, PathBuf};

/// Localize globally in a dataset: odometry and, per step, its depth PNG or its observed
/// objects, through the one localizer that `objloc demo`, the experiments and the Python
/// binding run.
///
/// The configuration is a preset (`objloc` by default: what the README's figures use) or a
/// TOML file (`objloc config show` prints one to start from); the flags below override it.
/// With a preset, the dataset's recorded object sensor sets σ_T and the sensor's range and
/// field of view; a `--config` file is taken as written.
///
/// A robot recording localizes the same way: `--bag` (a ROS 2 MCAP bag or a ROS 1 bag) or
/// `--carmen` (a CARMEN log), with `--grid`; the scan preset is the default there.
///
/// Example: `objloc localize --dataset crates/objloc/tests/data/tiny-dataset --out est.tum`
///
/// Example: `objloc export-map --out map.yaml && objloc localize --bag crates/bag/tests/data/tiny.mcap --grid map.yaml --out bag-est.tum --out-bag bag-est.mcap`
///
/// Example: `objloc export-map --out map.yaml && objloc localize --carmen crates/bag/tests/data/tiny.log --grid map.yaml --out carmen-est.tum --gt-out carmen-gt.tum`
#[derive(clap::Args)]
#[command(group(clap::ArgGroup::new("input").required(true).args(["dataset", "bag", "carmen"])))]
pub struct Args {
    /// Dataset directory (see `objloc simulate`).
    #[arg(long)]
    pub dataset: Option<PathBuf>,
    /// A robot recording: a ROS 2 bag (MCAP) or a ROS 1 bag (v2.0), told apart by its magic
    /// bytes (`objloc bag info` lists its topics).
    #[arg(long)]
    pub bag: Option<PathBuf>,
    /// A CARMEN log (`.log` or `.log.gz`): FLASER scans, odometry from the last ODOM line
    /// before each.
    #[arg(long)]
    pub carmen: Option<PathBuf>,
    #[command(flatten)]
    pub recording: super::recording::RecordingArgs,
    /// Object map (JSON); the dataset's own map.json when omitted.
    #[arg(long)]
    pub map: Option<PathBuf>,
    /// Occupancy grid (ROS map_server YAML): particles start in its free cells; the dataset's
    /// own `grid.yaml` when omitted (what `objloc simulate` writes). With the dataset's scans
    /// (`scans.json`) the `auto` evidence weighs them against it (fused).
    #[arg(long)]
    pub grid: Option<PathBuf>,
    /// Object-model library (a directory or `library.json` from `objloc model build`, or one
    /// model-library JSON); with it the update is glsor3d (Eq. 6–7) unless --update says.
    #[arg(long)]
    pub models: Option<PathBuf>,
    /// Named configuration: objloc, glsor3d-paper (Eq. 4–7 as printed), scan, fused (objloc
    /// for a dataset, scan for a recording when omitted).
    #[arg(long, value_parser = parse_preset, conflicts_with = "config")]
    pub preset: Option<Preset>,
    /// Configuration file (TOML, `version = 1`), instead of a preset.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Evidence: auto (all the dataset holds), objects, scan, fused.
    #[arg(long)]
    pub evidence: Option<Evidence>,
    /// Update model: auto (glsor3d with models, position without), position (Sec. III-A),
    /// class (III-B), glsor3d (III-C).
    #[arg(long)]
    pub update: Option<ObjectUpdate>,
    /// Number of particles J (the configuration's, 2000, when omitted).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=10_000_000))]
    pub particles: Option<u64>,
    /// Marginal over assignments: auto, enumerate, column-sweep, independent, literal-sum.
    #[arg(long, value_parser = parse_association)]
    pub association: Option<Association>,
    /// ε: mix each appearance likelihood with its mean, (1 − ε)·p + ε·mean (0 = Eq. 5 / 7 as
    /// printed; the objloc preset's 0.3 when omitted).
    #[arg(long, value_parser = parse_probability)]
    pub appearance_outlier: Option<f64>,
    /// β: blend Eq. 7 with the class level, (1 − β)·p(d | c, v) + β·p(d | c) (0 = Eq. 7 as
    /// printed; the objloc preset's 0.3 when omitted).
    #[arg(long, value_parser = parse_probability)]
    pub class_blend: Option<f64>,
    /// σ_T of Eq. 4 (metres).
    #[arg(long)]
    pub sigma: Option<f64>,
    /// Seed of every random draw.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Estimated trajectory (TUM) to write; a dataset's run also writes what happened at each
    /// step (health, particles injected, hypotheses) beside it as JSON Lines, `est.tum` →
    /// `est.steps.jsonl`, which `objloc report` draws as the timeline.
    #[arg(long)]
    pub out: PathBuf,
    /// Print every step's estimate (pose, covariance, hypotheses, health, the filter's report)
    /// as JSON.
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
    /// Snapshot every N-th step (and the last), e.g. for `objloc report`'s animation.
    #[arg(long, requires = "particles_ply", conflicts_with = "snapshot_steps",
          value_parser = clap::value_parser!(u64).range(1..))]
    pub snapshot_every: Option<u64>,
    /// Frames datasets: the smallest segment kept, in pixels of a 320 × 240 image (scaled with
    /// the frames' pixel count; the configuration's 150 when omitted).
    #[arg(long)]
    pub min_pixels: Option<usize>,
    /// Frames datasets: push each `T̃` away from the camera along its ray by this many metres
    /// (0 = the visible surface's centroid).
    #[arg(long)]
    pub ray_offset: Option<f64>,
}

/// Parses a preset name.
pub fn parse_preset(s: &str) -> Result<Preset, String> {
    s.parse()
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

/// The configuration `a` asks for on dataset `ds`: the file or the preset (with the dataset's
/// sensor), then every flag given.
pub fn configuration(a: &Args, ds: Option<&Dataset>) -> anyhow::Result<LocalizerConfig> {
    let mut cfg = match &a.config {
        Some(path) => LocalizerConfig::load(path)?,
        None => {
            let default = if ds.is_some() {
                Preset::Objloc
            } else {
                Preset::Scan
            };
            let mut cfg = LocalizerConfig::preset(a.preset.unwrap_or(default));
            if let Some(ds) = ds {
                apply_sensor(&mut cfg, ds);
            }
            cfg
        }
    };
    if let Some(e) = a.evidence {
        cfg.evidence = e;
    }
    if let Some(u) = a.update {
        cfg.objects.update = u;
    }
    if let Some(j) = a.particles {
        cfg.filter.particles = usize::try_from(j)?;
    }
    if let Some(m) = a.association {
        cfg.filter.update.association = m;
    }
    if let Some(e) = a.appearance_outlier {
        cfg.objects.appearance.outlier = e;
    }
    if let Some(b) = a.class_blend {
        cfg.objects.appearance.class_blend = b;
    }
    if let Some(s) = a.sigma {
        cfg.filter.update.sigma_position = s;
    }
    if let Some(n) = a.min_pixels {
        cfg.perception.segmentation.min_points = n;
    }
    if let Some(d) = a.ray_offset {
        if !(d.is_finite() && d >= 0.0) {
            anyhow::bail!("--ray-offset must be a finite, non-negative distance");
        }
        cfg.perception.segmentation.estimator = if d == 0.0 {
            PositionEstimator::SurfaceCentroid
        } else {
            PositionEstimator::RayOffset(d)
        };
    }
    cfg.validate()?;
    Ok(cfg)
}

/// The dataset's recorded object sensor: σ_T of Eq. 4, and the range and field of view in
/// which objects are looked for (perception) and expected (the failure flag).
pub fn apply_sensor(cfg: &mut LocalizerConfig, ds: &Dataset) {
    cfg.filter.update.sigma_position = ds.meta.sensor.sigma_position;
    cfg.filter.health.view.sensor = ds.meta.sensor;
}

/// The estimates as a TUM trajectory.
#[must_use]
pub fn trajectory(estimates: &[LocalizerEstimate]) -> Vec<StampedPose> {
    estimates
        .iter()
        .map(|e| StampedPose {
            stamp: e.stamp,
            pose: e.pose,
        })
        .collect()
}

/// Replays a dataset (its depth PNGs, for a frames dataset in `dir`, and its scans) through `localizer`
/// with a progress bar, calling `snapshot(step, particles)` after every step.
pub fn replay(
    ds: &Dataset,
    frames: Option<FramesOnDisk<'_>>,
    scans: Option<&[objloc_core::planar_scan::PlanarScan]>,
    localizer: &mut Localizer,
    mut snapshot: impl FnMut(usize, &Particles) -> anyhow::Result<()>,
) -> anyhow::Result<Vec<LocalizerEstimate>> {
    let bar = super::progress::bar(ds.len(), "localizing");
    let estimates = replay_dataset(ds, frames, scans, localizer, |t, loc, _| {
        bar.inc(1);
        snapshot(t, loc.particles()).map_err(|e| super::one_line(&e))
    })?;
    bar.finish_and_clear();
    Ok(estimates)
}

/// Runs the subcommand.
pub fn run(a: &Args) -> anyhow::Result<()> {
    let Some(dataset) = &a.dataset else {
        return super::recording::localize(a);
    };
    let (mut ds, frames) = Dataset::load_with_frames(dataset)?;
    let scans = Dataset::load_scans(dataset, ds.len())?;
    if let Some(m) = &a.map {
        ds.map = ObjectMap::load(m)?;
    }
    let mut cfg = configuration(a, Some(&ds))?;
    if cfg.evidence == Evidence::Auto && scans.is_none() && frames.is_none() {
        // All the evidence the dataset holds: without scans or depth frames (whose planar
        // scan `objloc_localizer::depth_scan` takes) a grid is where the particles start, not
        // evidence to weigh.
        cfg.evidence = Evidence::Objects;
    }
    let mut bundle = MapBundle::objects(ds.map.clone());
    bundle.grid = match &a.grid {
        Some(g) => Some(OccupancyGrid::load(g)?),
        None => Dataset::load_grid(dataset)?,
    };
    if let Some(m) = &a.models {
        bundle.models = Some(load_models(m)?);
    }
    let mut localizer = Localizer::new(bundle, cfg, a.seed)?;
    warn_model_gaps(&localizer);
    let steps = snapshot_plan(a, ds.len())?;
    let on_disk = frames.as_ref().map(|frames| FramesOnDisk {
        frames,
        dir: dataset,
    });
    let estimates = replay(
        &ds,
        on_disk,
        scans.as_deref(),
        &mut localizer,
        |t, p| match &a.particles_ply {
            Some(dir) if steps.contains(&t) => write_particles(dir, t, p),
            _ => Ok(()),
        },
    )?;
    write_tum(&a.out, &trajectory(&estimates))?;
    let records: Vec<StepRecord> = estimates.iter().map(StepRecord::from).collect();
    write_steps(&steps_path(&a.out), &records)?;
    if a.json {
        super::print_json(&estimates)?;
    }
    Ok(())
}

/// The steps of a `len`-step run to snapshot: every `--snapshot-every`-th and the last, those
/// `--snapshot-steps` lists, or five spread over the run.
pub(super) fn snapshot_plan(a: &Args, len: usize) -> anyhow::Result<Vec<usize>> {
    Ok(match (a.snapshot_every, &a.snapshot_steps) {
        (Some(n), _) => {
            let mut s: Vec<usize> = (0..len).step_by(usize::try_from(n)?).collect();
            s.extend(len.checked_sub(1).filter(|l| !s.contains(l)));
            s
        }
        (None, Some(asked)) => asked.clone(),
        (None, None) if len == 0 => Vec::new(),
        (None, None) => (0..5).map(|k| k * (len - 1) / 4).collect(),
    })
}

/// Writes `dir/particles_stepNNNN.ply`: one vertex per particle at z = 0, with its heading and
/// normalized weight as scalar channels.
pub(super) fn write_particles(dir: &Path, step: usize, p: &Particles) -> anyhow::Result<()> {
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
/// `ModelLibrary` per range band; each observation is compared with the band nearest its
/// range), or a single `ModelLibrary` file (one band).
pub fn load_models(path: &Path) -> anyhow::Result<BandedLibrary> {
    match objloc_recognition::load_library(path) {
        Ok(b) => Ok(b),
        Err(banded_error) => match ModelLibrary::load(path) {
            Ok(single) => Ok(BandedLibrary::single(single)),
            Err(_) => Err(banded_error.into()),
        },
    }
}

/// One line on standard error for each thing the models cannot do that was asked of them:
/// `objects.footprints` set when the library measured no footprint (a plain band library, or
/// models from depth folders), and map classes the library has no model of.
pub(crate) fn warn_model_gaps(localizer: &Localizer) {
    if localizer.config().objects.footprints && !localizer.uses_footprints() {
        eprintln!(
            "warning: objects.footprints is set, but no model library with footprints was given \
             (--models from `objloc model build` on meshes); views are weighed by Eq. 4"
        );
    }
    let missing = localizer.unmodelled_classes();
    if !missing.is_empty() {
        eprintln!(
            "warning: the model library has no model of map class{} {}: {} appearance is \
             neutral (as likely as the modelled classes on average), {} position still counts",
            if missing.len() > 1 { "es" } else { "" },
            missing.join(", "),
            if missing.len() > 1 { "their" } else { "its" },
            if missing.len() > 1 { "their" } else { "its" },
        );
    }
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
