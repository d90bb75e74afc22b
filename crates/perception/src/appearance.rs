//! Appearance evidence for the particle filter from PVHK descriptors: each observation's
//! descriptor is compared with every class and stored view **once per frame**, and the filter
//! looks the result up per particle (GLSOR-3D Sec. III-B, III-C).
//!
//! - update `class` (Eq. 5): `log p(d_n | D_c) = max_v log p(d_n | c, v)`, the classifier
//!   DESIGN.md recommends (the max over views, not their sum);
//! - update `glsor3d` (Eq. 6–7): `log p(d_n | c, v)` on 360 one-degree bins of the view angle,
//!   interpolated between stored views (symmetry-aware) by the object model.
//!
//! An observation without a descriptor gets a flat row: it informs only through its position.

use objloc_pf::{Appearance, UpdateModel};
use objloc_pvhk::{LikelihoodTable, ModelLibrary, Pvhk, PvhkError};
use objloc_recognition::BandedLibrary;

use crate::view_robust::blend_class_level;

/// View-angle bins of the `glsor3d` table.
pub const VIEW_BINS: usize = 360;

/// Why appearance evidence could not be computed.
#[derive(Debug, thiserror::Error)]
pub enum AppearanceError {
    /// No map class has an object model: the library is of other objects.
    #[error("no map class has an object model in the library (map classes: {0}; library: {1})")]
    NoClassModelled(String, String),
    /// A descriptor could not be compared.
    #[error("{0}")]
    Pvhk(#[from] PvhkError),
}

/// For each map class (in the order of the filter's `LandmarkIndex::classes`), its model's
/// index, or `None` for a class the library has no model of (an object PVHK cannot describe,
/// such as an 18 m warehouse rack): such a class's appearance is neutral ([`neutral_log`]).
///
/// # Errors
/// [`AppearanceError::NoClassModelled`] when no map class has a model.
pub fn class_models(
    library: &ModelLibrary,
    map_classes: &[String],
) -> Result<Vec<Option<usize>>, AppearanceError> {
    let models: Vec<Option<usize>> = map_classes
        .iter()
        .map(|c| library.models().iter().position(|m| &m.class == c))
        .collect();
    if !map_classes.is_empty() && models.iter().all(Option::is_none) {
        let have: Vec<&str> = library.models().iter().map(|m| m.class.as_str()).collect();
        return Err(AppearanceError::NoClassModelled(
            map_classes.join(", "),
            have.join(", "),
        ));
    }
    Ok(models)
}

/// The log-likelihood a class without a model gets: `log mean exp(l)` over `values`, the
/// modelled classes' log-likelihoods of the same observation (all view bins for Eq. 7), so
/// that the class is as likely as the modelled classes are on average — neither chosen nor
/// ruled out by the view. 0 when nothing is modelled.
#[must_use]
pub fn neutral_log(values: impl Iterator<Item = f64>) -> f64 {
    let v: Vec<f64> = values.collect();
    let m = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if !m.is_finite() {
        return if v.is_empty() { 0.0 } else { m };
    }
    m + (v.iter().map(|l| (l - m).exp()).sum::<f64>() / v.len() as f64).ln()
}

/// The appearance tables of one frame for `update`.
pub fn frame_appearance(
    library: &ModelLibrary,
    models: &[Option<usize>],
    descriptors: &[Option<&Pvhk>],
    update: UpdateModel,
) -> Result<Appearance, AppearanceError> {
    let tables = descriptors
        .iter()
        .map(|d| d.map(|d| library.likelihoods(d)).transpose())
        .collect::<Result<Vec<_>, _>>()?;
    Ok(appearance_from_tables(models, &tables, update))
}

/// The appearance tables of one frame from each observation's Eq. 7 table (`None`: no
/// descriptor, a flat row).
fn appearance_from_tables(
    models: &[Option<usize>],
    tables: &[Option<LikelihoodTable>],
    update: UpdateModel,
) -> Appearance {
    let classes = models.len();
    let modelled = || models.iter().flatten().copied();
    match update {
        UpdateModel::Position => Appearance::None,
        UpdateModel::Class => {
            let mut log_p = vec![0.0; tables.len() * classes];
            for (n, table) in tables.iter().enumerate() {
                if let Some(table) = table {
                    let neutral = neutral_log(modelled().map(|k| table.best_log_likelihood(k)));
                    for (c, k) in models.iter().enumerate() {
                        log_p[n * classes + c] =
                            k.map_or(neutral, |k| table.best_log_likelihood(k));
                    }
                }
            }
            Appearance::Class { classes, log_p }
        }
        UpdateModel::Glsor3d => {
            let bin_angle = |b: usize| b as f64 * std::f64::consts::TAU / VIEW_BINS as f64;
            let mut log_p = vec![0.0; tables.len() * classes * VIEW_BINS];
            for (n, table) in tables.iter().enumerate() {
                if let Some(table) = table {
                    let neutral = || {
                        neutral_log(modelled().flat_map(|k| {
                            (0..VIEW_BINS).map(move |b| table.log_likelihood(k, bin_angle(b)))
                        }))
                    };
                    let mut unmodelled = None;
                    for (c, k) in models.iter().enumerate() {
                        let row = &mut log_p
                            [(n * classes + c) * VIEW_BINS..(n * classes + c + 1) * VIEW_BINS];
                        match k {
                            Some(k) => {
                                for (b, v) in row.iter_mut().enumerate() {
                                    *v = table.log_likelihood(*k, bin_angle(b));
                                }
                            }
                            None => row.fill(*unmodelled.get_or_insert_with(neutral)),
                        }
                    }
                }
            }
            Appearance::View {
                classes,
                bins: VIEW_BINS,
                log_p,
            }
        }
    }
}

/// The appearance tables of every frame of `ds`, from its observations' descriptors, each mixed
/// with its mean by [`robustify`] (`epsilon = 0` keeps Eq. 7 as it is).
pub fn dataset_appearance(
    ds: &objloc_core::dataset::Dataset,
    library: &ModelLibrary,
    update: UpdateModel,
    epsilon: f64,
) -> Result<Vec<Appearance>, AppearanceError> {
    dataset_appearance_with(
        ds,
        library,
        update,
        &Calibration {
            outlier: epsilon,
            ..Calibration::default()
        },
    )
}

/// How Eq. 7's likelihoods are adjusted before the filter sees them.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Calibration {
    /// ε of [`robustify`] (0: none).
    pub outlier: f64,
    /// σ (degrees) of [`blur_views`] (0: none).
    pub view_blur_deg: f64,
    /// β of [`blend_class_level`] (0: Eq. 7 as it is; 1: the class update's Eq. 5).
    pub class_blend: f64,
}

impl Default for Calibration {
    fn default() -> Self {
        Calibration {
            outlier: 0.0,
            view_blur_deg: 0.0,
            class_blend: 0.0,
        }
    }
}

/// [`dataset_appearance`] with every adjustment of `cal`: the view blur first, then the
/// class-level blend, then the outlier mixing.
pub fn dataset_appearance_with(
    ds: &objloc_core::dataset::Dataset,
    library: &ModelLibrary,
    update: UpdateModel,
    cal: &Calibration,
) -> Result<Vec<Appearance>, AppearanceError> {
    dataset_appearance_by_range(ds, &[(f64::NAN, library)], update, cal)
}

/// [`dataset_appearance_with`] for a library of range bands: each observation is compared
/// with the band whose camera range is nearest its own range `|T̃|` (by ratio). Models built
/// at 2 m describe a chair seen from 1 m poorly: the view fills more of the image and shows
/// more of the seat, and the view angle it is mistaken for misleads Eq. 6–7.
pub fn dataset_appearance_banded(
    ds: &objloc_core::dataset::Dataset,
    library: &BandedLibrary,
    update: UpdateModel,
    cal: &Calibration,
) -> Result<Vec<Appearance>, AppearanceError> {
    let bands: Vec<(f64, &ModelLibrary)> = library
        .bands()
        .iter()
        .map(|b| (b.range_m, &b.library))
        .collect();
    dataset_appearance_by_range(ds, &bands, update, cal)
}

/// The band of `bands` (`(camera range, models)`) nearest `range` by ratio; the first when the
/// ranges are unknown.
fn nearest_band(bands: &[(f64, &ModelLibrary)], range: f64) -> usize {
    let gap = |r: f64| {
        if r > 0.0 && range > 0.0 {
            (range / r).ln().abs()
        } else {
            f64::INFINITY
        }
    };
    (0..bands.len())
        .min_by(|&a, &b| gap(bands[a].0).total_cmp(&gap(bands[b].0)))
        .unwrap_or(0)
}

fn dataset_appearance_by_range(
    ds: &objloc_core::dataset::Dataset,
    bands: &[(f64, &ModelLibrary)],
    update: UpdateModel,
    cal: &Calibration,
) -> Result<Vec<Appearance>, AppearanceError> {
    let index = objloc_pf::landmark_index::LandmarkIndex::new(&ds.map, 1.0);
    // Bands share their classes and order ([`BandedLibrary`]), so one index serves all.
    let models = class_models(bands[0].1, &index.classes)?;
    ds.frames
        .iter()
        .map(|f| frame_appearance_by_range(bands, &models, &f.objects, update, cal))
        .collect()
}

/// The appearance tables of one frame's observations: each descriptor against the band
/// nearest its range (`models` from [`class_models`] of the map's classes), then adjusted by
/// `cal` in the documented order: view blur, class-level blend ([`blend_class_level`]),
/// outlier mixture ([`robustify`]).
pub fn frame_appearance_banded(
    library: &BandedLibrary,
    models: &[Option<usize>],
    objects: &[objloc_core::dataset::ObjectObservation],
    update: UpdateModel,
    cal: &Calibration,
) -> Result<Appearance, AppearanceError> {
    let bands: Vec<(f64, &ModelLibrary)> = library
        .bands()
        .iter()
        .map(|b| (b.range_m, &b.library))
        .collect();
    frame_appearance_by_range(&bands, models, objects, update, cal)
}

fn frame_appearance_by_range(
    bands: &[(f64, &ModelLibrary)],
    models: &[Option<usize>],
    objects: &[objloc_core::dataset::ObjectObservation],
    update: UpdateModel,
    cal: &Calibration,
) -> Result<Appearance, AppearanceError> {
    let tables = objects
        .iter()
        .map(|o| {
            let Some(values) = o.descriptor.clone() else {
                return Ok(None);
            };
            let band = nearest_band(bands, o.position[0].hypot(o.position[1]));
            bands[band].1.likelihoods(&Pvhk { values }).map(Some)
        })
        .collect::<Result<Vec<_>, _>>()?;
    let mut app = appearance_from_tables(models, &tables, update);
    blur_views(&mut app, cal.view_blur_deg);
    blend_class_level(&mut app, cal.class_blend);
    robustify(&mut app, cal.outlier);
    Ok(app)
}

/// Mixes each observation's appearance likelihoods with their mean:
/// `p' = (1 − ε)·p + ε·mean(p)`, so that one misrecognised view (DESIGN.md: ~20 % in situ)
/// cannot wipe out the particles at the true pose. `ε = 0` leaves Eq. 7 as it is.
pub fn robustify(app: &mut Appearance, epsilon: f64) {
    if epsilon <= 0.0 {
        return;
    }
    let (row_len, log_p) = match app {
        Appearance::None => return,
        Appearance::Class { classes, log_p } => (*classes, log_p),
        Appearance::View {
            classes,
            bins,
            log_p,
        } => (*classes * *bins, log_p),
    };
    for row in log_p.chunks_mut(row_len.max(1)) {
        let m = row.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        if !m.is_finite() {
            continue;
        }
        let mean = row.iter().map(|l| (l - m).exp()).sum::<f64>() / row.len() as f64;
        for l in row.iter_mut() {
            *l = m + ((1.0 - epsilon) * (*l - m).exp() + epsilon * mean).ln();
        }
    }
}

/// Smooths each `glsor3d` row over the view angle: `p'(v) = Σ_u K(v − u)·p(u)` with a wrapped
/// Gaussian `K` of σ `sigma_deg`. A descriptor pins its view only to the recognition's view error
/// (median 9° in situ, `glsor3d_diagnose`), but Eq. 7 with a small λ tells views a few degrees
/// apart by nats: a particle 0.3 m off the truth, whose view angle differs by ~8°, could win on
/// appearance alone. The blur keeps what the descriptor does know — which side of a pair or of
/// a symmetric object is seen — and drops the precision it does not have.
pub fn blur_views(app: &mut Appearance, sigma_deg: f64) {
    let Appearance::View { bins, log_p, .. } = app else {
        return;
    };
    let bins = *bins;
    if sigma_deg <= 0.0 || bins == 0 {
        return;
    }
    let step = 360.0 / bins as f64;
    let reach = ((3.0 * sigma_deg / step).ceil() as usize).min(bins / 2);
    let kernel: Vec<f64> = (0..=reach)
        .map(|i| (-0.5 * (i as f64 * step / sigma_deg).powi(2)).exp())
        .collect();
    let norm = kernel[0] + 2.0 * kernel[1..].iter().sum::<f64>();
    let mut p = vec![0.0; bins];
    for row in log_p.chunks_mut(bins) {
        let m = row.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        if !m.is_finite() {
            continue;
        }
        for (b, v) in p.iter_mut().enumerate() {
            *v = kernel[0] * (row[b] - m).exp();
            for (i, k) in kernel.iter().enumerate().skip(1) {
                *v +=
                    k * ((row[(b + i) % bins] - m).exp() + (row[(b + bins - i) % bins] - m).exp());
            }
        }
        for (l, v) in row.iter_mut().zip(&p) {
            *l = m + (v / norm).ln();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A table of two models whose ρ per stored view (four views, 90° apart) is `rho[k]`.
    fn table(rho: [[f64; 4]; 2]) -> LikelihoodTable {
        let row = |class: &str, rho: [f64; 4]| objloc_pvhk::soft_classifier::ClassLikelihoods {
            class: class.into(),
            symmetry_order: 1,
            lambda: 0.5,
            view_angles: (0..4)
                .map(|v| f64::from(v) * std::f64::consts::FRAC_PI_2)
                .collect(),
            rho: rho.to_vec(),
            instances: Vec::new(),
            temperature: 1.0,
            outlier_share: 0.0,
        };
        LikelihoodTable {
            classes: vec![row("chair", rho[0]), row("table", rho[1])],
        }
    }

    #[test]
    fn a_class_without_a_model_is_as_likely_as_the_modelled_ones_on_average() {
        let t = table([[0.1, 0.4, 0.8, 0.4], [1.0, 1.2, 1.4, 1.2]]);
        // Map classes: chair (model 0), a rack (no model), table (model 1).
        let models = [Some(0), None, Some(1)];
        let Appearance::Class { classes, log_p } =
            appearance_from_tables(&models, &[Some(t.clone())], UpdateModel::Class)
        else {
            unreachable!()
        };
        assert_eq!(classes, 3);
        let (chair, table) = (t.best_log_likelihood(0), t.best_log_likelihood(1));
        assert_eq!((log_p[0], log_p[2]), (chair, table));
        let mean = ((chair.exp() + table.exp()) / 2.0).ln();
        assert!((log_p[1] - mean).abs() < 1e-12, "{} vs {mean}", log_p[1]);
        assert!(log_p[1] < chair && log_p[1] > table);
        // Eq. 7: one value over every view bin, the log of the mean over both models' bins.
        let Appearance::View { log_p, bins, .. } =
            appearance_from_tables(&models, &[Some(t.clone())], UpdateModel::Glsor3d)
        else {
            unreachable!()
        };
        let rack = &log_p[bins..2 * bins];
        assert!(rack.iter().all(|&v| v == rack[0]));
        let all: Vec<f64> = (0..2)
            .flat_map(|k| {
                let t = &t;
                (0..bins).map(move |b| {
                    t.log_likelihood(k, b as f64 * std::f64::consts::TAU / bins as f64)
                })
            })
            .collect();
        let mean = (all.iter().map(|l| l.exp()).sum::<f64>() / all.len() as f64).ln();
        assert!((rack[0] - mean).abs() < 1e-9);
    }

    #[test]
    fn a_library_of_none_of_the_map_classes_is_refused() {
        let lib = ModelLibrary::new(Vec::new()).unwrap();
        let e = class_models(&lib, &["chair".into(), "rack".into()]).unwrap_err();
        assert!(e.to_string().contains("chair, rack"), "{e}");
    }

    #[test]
    fn robustify_bounds_the_likelihood_ratio() {
        let mut app = Appearance::Class {
            classes: 2,
            log_p: vec![0.0, -20.0, -3.0, -3.0],
        };
        robustify(&mut app, 0.2);
        let Appearance::Class { log_p, .. } = app else {
            unreachable!()
        };
        // Row 0: p = (1, e^-20), mean ≈ 0.5: p' = (0.8 + 0.1, 0.1), the ratio falls from e^20 to 9.
        let ratio = (log_p[0] - log_p[1]).exp();
        assert!((ratio - 9.0).abs() < 1e-6, "{ratio}");
        // A flat row stays flat.
        assert!((log_p[2] - log_p[3]).abs() < 1e-12 && (log_p[2] + 3.0).abs() < 1e-12);
    }

    #[test]
    fn blur_spreads_a_peak_and_keeps_far_views_apart() {
        let mut row = vec![-30.0; 360];
        row[10] = 0.0;
        let mut app = Appearance::View {
            classes: 1,
            bins: 360,
            log_p: row,
        };
        blur_views(&mut app, 10.0);
        let Appearance::View { log_p, .. } = app else {
            unreachable!()
        };
        // 10° off the peak is one σ: e^{-1/2} of the peak; across the circle stays ~e^-30.
        assert!(
            ((log_p[20] - log_p[10]) + 0.5).abs() < 1e-3,
            "{}",
            log_p[20] - log_p[10]
        );
        assert!((log_p[0] - log_p[20]).abs() < 1e-9, "wraps symmetrically");
        assert!(log_p[190] - log_p[10] < -25.0);
    }
}
