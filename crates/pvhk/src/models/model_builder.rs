//! Building object models from partial views: one descriptor per view angle (Sec. IV-B of
//! GLSOR-3D), λ from neighbouring views or from held-out views. The renderer-driven builder
//! (views of a mesh from a circle of poses) is glued on top of these by the CLI.

use crate::distance::DistanceConfig;
use crate::{ObjectModel, OrganizedCloud, PvhkConfig, PvhkError, compute_descriptor};

/// Computes the descriptor of every view and builds a model with λ by [`LambdaRule::NeighbourViews`](crate::object_model::LambdaRule::NeighbourViews).
/// Strict: the first view whose descriptor fails is returned as [`PvhkError::View`].
pub fn build_model(
    class: &str,
    symmetry_order: u32,
    views: &[(f64, OrganizedCloud)],
    pvhk: &PvhkConfig,
    distance: &DistanceConfig,
) -> Result<ObjectModel, PvhkError> {
    let described = views
        .iter()
        .enumerate()
        .map(|(index, (angle, cloud))| {
            compute_descriptor(cloud, pvhk)
                .map(|d| (*angle, d))
                .map_err(|e| PvhkError::View {
                    index,
                    angle: *angle,
                    source: Box::new(e),
                })
        })
        .collect::<Result<Vec<_>, _>>()?;
    ObjectModel::from_descriptors(class, symmetry_order, described, pvhk.clone(), *distance)
}

/// [`build_model`], then λ by [`LambdaRule::HeldOut`](crate::object_model::LambdaRule::HeldOut) on `held_out` views (other angles,
/// ranges or heights than the stored ones) — the reading that also works for symmetric objects,
/// whose neighbouring views are identical and give λ ≈ 0.
pub fn build_model_calibrated(
    class: &str,
    symmetry_order: u32,
    views: &[(f64, OrganizedCloud)],
    held_out: &[(f64, OrganizedCloud)],
    pvhk: &PvhkConfig,
    distance: &DistanceConfig,
) -> Result<ObjectModel, PvhkError> {
    let mut model = build_model(class, symmetry_order, views, pvhk, distance)?;
    let held = held_out
        .iter()
        .enumerate()
        .map(|(index, (angle, cloud))| {
            compute_descriptor(cloud, pvhk)
                .map(|d| (*angle, d))
                .map_err(|e| PvhkError::View {
                    index: views.len() + index,
                    angle: *angle,
                    source: Box::new(e),
                })
        })
        .collect::<Result<Vec<_>, _>>()?;
    model.calibrate_lambda(&held)?;
    Ok(model)
}
