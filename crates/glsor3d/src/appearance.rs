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
use objloc_pvhk::{ModelLibrary, Pvhk, PvhkError};

/// View-angle bins of the `glsor3d` table.
pub const VIEW_BINS: usize = 360;

/// Why appearance evidence could not be computed.
#[derive(Debug, thiserror::Error)]
pub enum AppearanceError {
    /// A map class has no object model.
    #[error("map class `{0}` has no object model in the library (classes: {1})")]
    MissingModel(String, String),
    /// A descriptor could not be compared.
    #[error(transparent)]
    Pvhk(#[from] PvhkError),
}

/// For each map class (in the order of the filter's `LandmarkIndex::classes`), its model's index.
pub fn class_models(
    library: &ModelLibrary,
    map_classes: &[String],
) -> Result<Vec<usize>, AppearanceError> {
    map_classes
        .iter()
        .map(|c| {
            library
                .models()
                .iter()
                .position(|m| &m.class == c)
                .ok_or_else(|| {
                    let have: Vec<&str> =
                        library.models().iter().map(|m| m.class.as_str()).collect();
                    AppearanceError::MissingModel(c.clone(), have.join(", "))
                })
        })
        .collect()
}

/// The appearance tables of one frame for `update`.
pub fn frame_appearance(
    library: &ModelLibrary,
    models: &[usize],
    descriptors: &[Option<&Pvhk>],
    update: UpdateModel,
) -> Result<Appearance, AppearanceError> {
    let classes = models.len();
    match update {
        UpdateModel::Position => Ok(Appearance::None),
        UpdateModel::Class => {
            let mut log_p = vec![0.0; descriptors.len() * classes];
            for (n, d) in descriptors.iter().enumerate() {
                if let Some(d) = d {
                    let table = library.likelihoods(d)?;
                    for (c, &k) in models.iter().enumerate() {
                        log_p[n * classes + c] = table.best_log_likelihood(k);
                    }
                }
            }
            Ok(Appearance::Class { classes, log_p })
        }
        UpdateModel::Glsor3d => {
            let mut log_p = vec![0.0; descriptors.len() * classes * VIEW_BINS];
            for (n, d) in descriptors.iter().enumerate() {
                if let Some(d) = d {
                    let table = library.likelihoods(d)?;
                    for (c, &k) in models.iter().enumerate() {
                        let row = &mut log_p
                            [(n * classes + c) * VIEW_BINS..(n * classes + c + 1) * VIEW_BINS];
                        for (b, v) in row.iter_mut().enumerate() {
                            *v = table.log_likelihood(
                                k,
                                b as f64 * std::f64::consts::TAU / VIEW_BINS as f64,
                            );
                        }
                    }
                }
            }
            Ok(Appearance::View {
                classes,
                bins: VIEW_BINS,
                log_p,
            })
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
    let index = objloc_pf::landmark_index::LandmarkIndex::new(&ds.map, 1.0);
    let models = class_models(library, &index.classes)?;
    ds.frames
        .iter()
        .map(|f| {
            let d: Vec<Option<Pvhk>> = f
                .objects
                .iter()
                .map(|o| o.descriptor.clone().map(|values| Pvhk { values }))
                .collect();
            let refs: Vec<Option<&Pvhk>> = d.iter().map(Option::as_ref).collect();
            let mut app = frame_appearance(library, &models, &refs, update)?;
            robustify(&mut app, epsilon);
            Ok(app)
        })
        .collect()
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

#[cfg(test)]
mod tests {
    use super::*;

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
}
