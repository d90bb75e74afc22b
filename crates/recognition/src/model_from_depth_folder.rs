//! An object model `D_c` from captured partial views, as GLSOR-3D built its models (Sec. V-A:
//! views acquired around the object, each with the view angle given by markers): a folder of
//! depth PNGs or point clouds listed in `views.json` or `views.csv` ([`crate::view_listing`]).

use crate::RecognitionError;
use crate::view_listing::{ViewEntry, entry_source, read_listing};
use objloc_core::FormatError;
use objloc_mesh::CameraIntrinsics;
use objloc_pvhk::{DistanceConfig, LambdaRule, ObjectModel, Pvhk, PvhkConfig};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// How a model is built from a folder.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct FolderModelConfig {
    /// Class name when the listing has none (else the folder name).
    pub class: Option<String>,
    /// Symmetry order when the listing has none (else 1).
    pub symmetry_order: Option<u32>,
    /// The λ reading; `None`: held-out views if the listing has any, else neighbouring views.
    pub lambda_rule: Option<LambdaRule>,
    /// PVHK parameters.
    pub pvhk: PvhkConfig,
    /// ρ of Eq. 7.
    pub distance: DistanceConfig,
}

/// Reads `dir/views.json` (else `dir/views.csv`) and builds the model; a view whose file is
/// missing or malformed, or whose descriptor fails, is an error naming that file.
pub fn build_model_from_folder(
    dir: &Path,
    cfg: &FolderModelConfig,
) -> Result<ObjectModel, RecognitionError> {
    let listing = read_listing(dir)?;
    let class = listing
        .class
        .clone()
        .or_else(|| cfg.class.clone())
        .or_else(|| dir.file_name().map(|n| n.to_string_lossy().into_owned()))
        .unwrap_or_else(|| "object".into());
    let symmetry = listing.symmetry_order.or(cfg.symmetry_order).unwrap_or(1);
    let stored = describe_entries(dir, &listing.views, listing.intrinsics, &cfg.pvhk)?;
    let mut model =
        ObjectModel::from_descriptors(&class, symmetry, stored, cfg.pvhk.clone(), cfg.distance)?;
    let rule = cfg.lambda_rule.unwrap_or(if listing.held_out.is_empty() {
        LambdaRule::NeighbourViews
    } else {
        LambdaRule::HeldOut
    });
    match rule {
        LambdaRule::NeighbourViews => {}
        LambdaRule::HeldOut => {
            let held = describe_entries(dir, &listing.held_out, listing.intrinsics, &cfg.pvhk)?;
            if held.is_empty() {
                return Err(FormatError::field(
                    &dir.join("views.json"),
                    "held_out",
                    "λ by held-out views needs at least one `held_out` entry",
                )
                .into());
            }
            model.calibrate_lambda(&held)?;
        }
        LambdaRule::WholeLibrary => {
            let mut lib = objloc_pvhk::ModelLibrary::new(vec![model])?;
            lib.set_whole_library_lambda(crate::model_from_mesh::WHOLE_LIBRARY_PAIRS);
            model = lib.models()[0].clone();
        }
    }
    Ok(model)
}

fn describe_entries(
    dir: &Path,
    entries: &[ViewEntry],
    intrinsics: Option<CameraIntrinsics>,
    pvhk: &PvhkConfig,
) -> Result<Vec<(f64, Pvhk)>, RecognitionError> {
    entries
        .par_iter()
        .map(|e| {
            let d = entry_source(dir, e, intrinsics).describe(pvhk, None)?;
            Ok((e.view_angle_deg.to_radians(), d))
        })
        .collect()
}
