//! The knowledge-map part `D = {D_1 … D_K}` of GLSOR-3D (Sec. III-B): object models of several
//! classes, one PVHK library per range band, written as one JSON file plus one Fig. 4(b)-like
//! PNG per model (of the first band), with each class's visible-surface offsets
//! ([`crate::surface_offsets`]) measured on the ring views of all its bands.

use crate::calibration::{TemperatureFit, fit_temperature};
use crate::described_views::derive_seed;
use crate::described_views::describe_views;
use crate::model_from_mesh::{
    BuiltModel, ModelBuildConfig, ModelBuildReport, WHOLE_LIBRARY_PAIRS,
    build_model_from_mesh_with_report, calibration_requests,
};
use crate::range_bands::{BandedLibrary, RangeBand};
use crate::surface_offsets::{SURFACE_OFFSET_BINS, SurfaceOffsets, ViewOffset};
use crate::{ObjectSource, RecognitionError};
use objloc_pvhk::{LambdaRule, ModelLibrary, ObjectModel, Pvhk, write_model_image};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// The library file inside a models directory.
pub const LIBRARY_FILE: &str = "library.json";

/// Stream label of the noise of bands after the first.
const BAND_STREAM: u64 = 0x7265_6304;

/// A built library and the report of each model.
#[derive(Debug, Clone)]
pub struct BuiltLibrary {
    /// The library.
    pub library: BandedLibrary,
    /// One report per band and instance, band after band.
    pub reports: Vec<ModelBuildReport>,
    /// The temperature fitted on the calibration views (`None` without any:
    /// [`ModelBuildConfig::calibration_views`] = 0, and the temperature is 1).
    pub temperature: Option<TemperatureFit>,
}

/// What [`save_library`] wrote.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SavedLibrary {
    /// The library JSON.
    pub library: PathBuf,
    /// One descriptor image per model (rows = views by angle, Fig. 4(b) of GLSOR-3D).
    pub figures: Vec<PathBuf>,
}

/// One calibration view of an instance ([`ModelBuildConfig::calibration_views`]).
#[derive(Debug, Clone, PartialEq)]
pub struct CalibrationView {
    /// Median depth of its pixels (metres), which picks the range band.
    pub view_depth_m: f64,
    /// Its descriptor.
    pub descriptor: Pvhk,
}

/// Everything built of one instance: its model in every band and its calibration views.
/// [`assemble_library`] makes libraries of any subset of instances from these without
/// rendering again (the leave-one-out evaluation, [`crate::leave_one_out()`]).
#[derive(Debug, Clone)]
pub struct InstanceBuild {
    /// The instance.
    pub source: ObjectSource,
    /// Its model in each band, band order.
    pub bands: Vec<BuiltModel>,
    /// Its calibration views.
    pub calibration: Vec<CalibrationView>,
}

/// The ranges of the bands `cfg` asks for.
#[must_use]
pub fn band_ranges(cfg: &ModelBuildConfig) -> Vec<f64> {
    if cfg.band_ranges_m.is_empty() {
        vec![cfg.range_m]
    } else {
        cfg.band_ranges_m.clone()
    }
}

/// The configuration of band `b`: its range, its own noise seed, and held-out views from the
/// part of `held_out_range_m` nearest to it (midway to the neighbouring bands).
#[must_use]
pub fn band_config(cfg: &ModelBuildConfig, b: usize) -> ModelBuildConfig {
    let mut r = band_ranges(cfg);
    let own = r[b.min(r.len() - 1)];
    r.sort_by(f64::total_cmp);
    let i = r.iter().position(|&x| x == own).unwrap_or(0);
    let [lo, hi] = cfg.held_out_range_m;
    let below = if i == 0 {
        lo
    } else {
        (0.5 * (r[i - 1] + own)).clamp(lo, hi)
    };
    let above = if i + 1 == r.len() {
        hi
    } else {
        (0.5 * (own + r[i + 1])).clamp(lo, hi)
    };
    ModelBuildConfig {
        range_m: own,
        held_out_range_m: [below, above.max(below)],
        seed: if b == 0 {
            cfg.seed
        } else {
            derive_seed(cfg.seed, &[BAND_STREAM, b as u64])
        },
        ..cfg.clone()
    }
}

/// Builds the model of every source in every band. With [`LambdaRule::WholeLibrary`] λ is the
/// mean ρ over pairs of descriptors of the band's models (the literal reading of Eq. 7); with
/// `pool_lambda` every class gets the band's mean λ.
///
/// **Category-level models**: sources of the same `class` (and different `instance`s) make
/// one model of that class holding the views of all of them
/// ([`objloc_pvhk::ObjectModel::from_instances`]): each instance keeps its own view angles and
/// symmetry order, λ is the instances' held-out λ pooled, and Eq. 7 of the class is the best of
/// its instances. Classes are in the order of their first source.
///
/// Each class's surface offsets ([`BandedLibrary::surface_offsets`]) pool the stored ring views
/// of all bands (at the defaults 3 × 72 views of an asymmetric object, 6 per 10° bin, at 1.6,
/// 2.1 and 2.7 m) and of all its instances (the footprint is its first instance's): the offset
/// changes little with the range, and a robot sees objects over that whole interval. No view
/// is rendered for them beyond the models' own.
///
/// The temperature of the class posterior is fitted on the calibration views of every
/// instance ([`crate::calibration`]) and set in every model.
///
/// Tells `progress` as each model of each band is built.
pub fn build_library(
    sources: &[ObjectSource],
    cfg: &ModelBuildConfig,
    progress: &dyn objloc_core::progress::Progress,
) -> Result<BuiltLibrary, RecognitionError> {
    let builds = build_instances(sources, cfg, progress)?;
    assemble_library(&builds.iter().collect::<Vec<_>>(), cfg)
}

/// Renders and describes every instance's models (every band) and calibration views.
pub fn build_instances(
    sources: &[ObjectSource],
    cfg: &ModelBuildConfig,
    progress: &dyn objloc_core::progress::Progress,
) -> Result<Vec<InstanceBuild>, RecognitionError> {
    check_unique(sources.iter().map(|s| {
        if s.instance == s.class {
            format!("class `{}`", s.class)
        } else {
            format!("class `{}` instance `{}`", s.class, s.instance)
        }
    }))?;
    let bands = band_ranges(cfg).len();
    progress.start(bands * sources.len(), "object models");
    let mut builds: Vec<InstanceBuild> = sources
        .iter()
        .map(|s| InstanceBuild {
            source: s.clone(),
            bands: Vec::with_capacity(bands),
            calibration: Vec::new(),
        })
        .collect();
    for b in 0..bands {
        let bc = band_config(cfg, b);
        for build in &mut builds {
            build
                .bands
                .push(build_model_from_mesh_with_report(&build.source, &bc)?);
            progress.advance(1);
        }
    }
    for build in &mut builds {
        let requests = calibration_requests(&build.source, cfg);
        for v in describe_views(&build.source, &requests, &cfg.sensor, &cfg.pvhk)?
            .into_iter()
            .flatten()
        {
            build.calibration.push(CalibrationView {
                view_depth_m: v.view_depth_m,
                descriptor: v.descriptor,
            });
        }
    }
    Ok(builds)
}

/// The library of `builds` (any subset of [`build_instances`]' answer): one model per class
/// per band (category-level where a class has several instances), λ by `cfg`'s rule, the
/// surface offsets, and the temperature fitted on these instances' calibration views.
pub fn assemble_library(
    builds: &[&InstanceBuild],
    cfg: &ModelBuildConfig,
) -> Result<BuiltLibrary, RecognitionError> {
    let mut classes: Vec<&str> = Vec::new();
    for b in builds {
        if !classes.contains(&b.source.class.as_str()) {
            classes.push(&b.source.class);
        }
    }
    let members: Vec<Vec<&InstanceBuild>> = classes
        .iter()
        .map(|c| {
            builds
                .iter()
                .copied()
                .filter(|b| b.source.class == *c)
                .collect()
        })
        .collect();
    let n_bands = builds.first().map_or(0, |b| b.bands.len());
    if n_bands == 0 || builds.iter().any(|b| b.bands.len() != n_bands) {
        return Err(RecognitionError::InvalidConfig(
            "a library needs instances built in the same bands".into(),
        ));
    }
    let mut bands = Vec::new();
    let mut reports = Vec::new();
    for b in 0..n_bands {
        let bc = band_config(cfg, b);
        let mut models = Vec::with_capacity(classes.len());
        let mut depths = Vec::with_capacity(classes.len());
        let first_report = reports.len();
        for (class, group) in classes.iter().zip(&members) {
            let single = group.len() == 1 && group[0].source.instance == *class;
            let model = if single {
                group[0].bands[b].model.clone()
            } else {
                let parts = group
                    .iter()
                    .map(|i| (i.source.instance.clone(), i.bands[b].model.clone()))
                    .collect();
                let weights: Vec<f64> = group
                    .iter()
                    .map(|i| i.bands[b].report.held_out_views.max(1) as f64)
                    .collect();
                ObjectModel::from_instances(class, parts, &weights)?
            };
            let d: Vec<f64> = group
                .iter()
                .map(|i| i.bands[b].report.view_depth_m)
                .collect();
            depths.push(crate::recognition_stats::median(d).unwrap_or(f64::NAN));
            models.push(model);
            reports.extend(group.iter().map(|i| i.bands[b].report.clone()));
        }
        let library = finish_lambda(models, &bc)?;
        for r in &mut reports[first_report..] {
            if let Some(m) = library.models().iter().find(|m| m.class == r.class) {
                r.lambda = m.lambda;
            }
        }
        bands.push(RangeBand {
            range_m: bc.range_m,
            view_depth_m: depths,
            library,
        });
    }
    let mut library = BandedLibrary::new(bands, cfg.band_selection)?;
    library.focal_px = Some(cfg.sensor.intrinsics().fx);
    library.sensor = cfg.sensor.preset;
    for ((class, group), m) in classes.iter().zip(&members).zip(library.models().to_vec()) {
        let offsets: Vec<ViewOffset> = group
            .iter()
            .flat_map(|i| i.bands.iter().flat_map(|b| b.view_offsets.iter().copied()))
            .collect();
        let table = SurfaceOffsets::from_views(
            &offsets,
            m.symmetry_order,
            SURFACE_OFFSET_BINS,
            &group
                .iter()
                .map(|i| i.source.mesh.as_ref())
                .collect::<Vec<_>>(),
        );
        library.set_surface_offsets(class, table)?;
    }
    let temperature = fit_library_temperature(&mut library, &members)?;
    Ok(BuiltLibrary {
        library,
        reports,
        temperature,
    })
}

/// Fits the temperature on the calibration views of the classes' instances (`members`, one
/// list per library class in library order) and sets it; `None` without calibration views.
fn fit_library_temperature(
    library: &mut BandedLibrary,
    members: &[Vec<&InstanceBuild>],
) -> Result<Option<TemperatureFit>, RecognitionError> {
    let mut views = Vec::new();
    for (k, group) in members.iter().enumerate() {
        for v in group.iter().flat_map(|i| &i.calibration) {
            let table = library.likelihoods(&v.descriptor, Some(v.view_depth_m))?;
            let z: Vec<f64> = (0..table.classes.len())
                .map(|c| table.best_log_likelihood(c))
                .collect();
            views.push((z, k));
        }
    }
    let fit = fit_temperature(&views);
    if let Some(f) = &fit {
        library.set_calibration(f.temperature, f.outlier_share)?;
    }
    Ok(fit)
}

/// The library-wide λ steps: the whole-library reading, or pooling.
fn finish_lambda(
    models: Vec<ObjectModel>,
    cfg: &ModelBuildConfig,
) -> Result<ModelLibrary, RecognitionError> {
    let mut library = ModelLibrary::new(models)?;
    if cfg.lambda_rule == LambdaRule::WholeLibrary {
        library.set_whole_library_lambda(WHOLE_LIBRARY_PAIRS);
    } else if cfg.pool_lambda {
        library = pooled(&library)?;
    }
    Ok(library)
}

/// `library` with every class's λ set to the mean λ of its classes.
pub fn pooled(library: &ModelLibrary) -> Result<ModelLibrary, RecognitionError> {
    let mut models = library.models().to_vec();
    let mean = models.iter().map(|m| m.lambda).sum::<f64>() / models.len().max(1) as f64;
    models.iter_mut().for_each(|m| m.lambda = mean);
    Ok(ModelLibrary::new(models)?)
}

/// A single-band library of already built models (e.g. from depth folders), without surface
/// offsets: a depth folder gives no pose of the object, so no offset can be measured (set them
/// with [`BandedLibrary::set_surface_offsets`] when they are known otherwise).
pub fn library_of(models: Vec<ObjectModel>) -> Result<BandedLibrary, RecognitionError> {
    check_unique(models.iter().map(|m| format!("class `{}`", m.class)))?;
    Ok(BandedLibrary::single(ModelLibrary::new(models)?))
}

/// Writes `dir/library.json` and `dir/<class>.png` for each model (creating `dir`).
pub fn save_library(library: &BandedLibrary, dir: &Path) -> Result<SavedLibrary, RecognitionError> {
    std::fs::create_dir_all(dir).map_err(|e| objloc_core::FormatError::io(dir, e))?;
    let path = dir.join(LIBRARY_FILE);
    library.save(&path)?;
    let mut figures = Vec::new();
    for m in library.models() {
        let png = dir.join(format!("{}.png", file_safe(&m.class)));
        write_model_image(m, &png)?;
        figures.push(png);
    }
    Ok(SavedLibrary {
        library: path,
        figures,
    })
}

/// Reads a library from a models directory (its `library.json`) or a library JSON file (banded,
/// or a plain PVHK library as one band).
pub fn load_library(path: &Path) -> Result<BandedLibrary, RecognitionError> {
    let file = if path.is_dir() {
        path.join(LIBRARY_FILE)
    } else {
        path.to_path_buf()
    };
    BandedLibrary::load(&file)
}

fn check_unique(classes: impl Iterator<Item = String>) -> Result<(), RecognitionError> {
    let mut seen = std::collections::HashSet::new();
    for c in classes {
        if !seen.insert(c.clone()) {
            return Err(RecognitionError::InvalidConfig(format!(
                "{c} appears twice in the library"
            )));
        }
    }
    Ok(())
}

/// A class name as a file name: anything but letters, digits, `-` and `_` becomes `_`.
fn file_safe(class: &str) -> String {
    class
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect()
}
