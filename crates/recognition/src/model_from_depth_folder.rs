//! An object model `D_c` from captured partial views, as GLSOR-3D built its models (Sec. V-A:
//! views acquired around the object, each with the view angle given by markers): a folder of
//! depth PNGs (TUM convention) or PLY / PCD clouds listed with their view angles.
//!
//! The listing is `views.json`:
//! ```json
//! { "version": 1, "class": "chair", "symmetry_order": 1,
//!   "intrinsics": { "width": 640, "height": 480, "fx": 525, "fy": 525, "cx": 319.5, "cy": 239.5 },
//!   "views": [ { "file": "d000.png", "view_angle_deg": 0, "label": "l000.png", "label_id": 3 },
//!              { "file": "d005.png", "view_angle_deg": 5, "mask": "m005.png" },
//!              { "file": "c010.ply", "view_angle_deg": 10 } ],
//!   "held_out": [ { "file": "h000.png", "view_angle_deg": 2.5 } ] }
//! ```
//! (`class`, `symmetry_order`, `intrinsics`, `label`/`label_id`/`mask` and `held_out` are
//! optional), or `views.csv` with the header `file,view_angle_deg` and optional `mask`,
//! `label`, `label_id` columns. Paths are relative to the folder.

use crate::RecognitionError;
use crate::view_input::{PixelSelection, ViewSource};
use objloc_core::FormatError;
use objloc_core::error::{TEXT_LIMIT, read_text_limited};
use objloc_mesh::CameraIntrinsics;
use objloc_pvhk::{DistanceConfig, LambdaRule, ObjectModel, Pvhk, PvhkConfig};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The version of `views.json` this reader accepts.
pub const VIEWS_VERSION: u32 = 1;

/// One listed view.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ViewEntry {
    /// Depth PNG, PLY or PCD file.
    pub file: PathBuf,
    /// View angle v (degrees, object frame, Eq. 6 of GLSOR-3D).
    pub view_angle_deg: f64,
    /// Instance-label PNG (with `label_id`).
    #[serde(default)]
    pub label: Option<PathBuf>,
    /// The object's id in `label`.
    #[serde(default)]
    pub label_id: Option<u16>,
    /// Mask PNG (non-zero = object).
    #[serde(default)]
    pub mask: Option<PathBuf>,
}

/// The `views.json` listing.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ViewListing {
    /// Must be [`VIEWS_VERSION`].
    pub version: u32,
    /// The class (default: [`FolderModelConfig::class`], else the folder name).
    #[serde(default)]
    pub class: Option<String>,
    /// Symmetry order (default: [`FolderModelConfig::symmetry_order`]).
    #[serde(default)]
    pub symmetry_order: Option<u32>,
    /// Intrinsics of the depth PNGs (default: the Kinect's, scaled to the image width).
    #[serde(default)]
    pub intrinsics: Option<CameraIntrinsics>,
    /// The stored views.
    pub views: Vec<ViewEntry>,
    /// Views that calibrate λ ([`LambdaRule::HeldOut`]).
    #[serde(default)]
    pub held_out: Vec<ViewEntry>,
}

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

/// Reads and checks `dir/views.json`, or `dir/views.csv` when there is no JSON listing.
pub fn read_listing(dir: &Path) -> Result<ViewListing, RecognitionError> {
    let json = dir.join("views.json");
    let csv = dir.join("views.csv");
    let listing = if json.is_file() || !csv.is_file() {
        let text = read_text_limited(&json, TEXT_LIMIT)?;
        let l: ViewListing =
            serde_json::from_str(&text).map_err(|e| FormatError::json(&json, &e))?;
        if l.version != VIEWS_VERSION {
            return Err(FormatError::field(
                &json,
                "version",
                format!("{} (expected {VIEWS_VERSION})", l.version),
            )
            .into());
        }
        check_entries(&json, &l.views, "views")?;
        check_entries(&json, &l.held_out, "held_out")?;
        l
    } else {
        read_csv_listing(&csv)?
    };
    if listing.views.len() < 2 {
        let file = if json.is_file() { json } else { csv };
        return Err(FormatError::field(&file, "views", "at least 2 views are needed").into());
    }
    Ok(listing)
}

fn check_entries(file: &Path, entries: &[ViewEntry], field: &str) -> Result<(), FormatError> {
    for (i, e) in entries.iter().enumerate() {
        let at = |f: &str| format!("{field}[{i}].{f}");
        if !e.view_angle_deg.is_finite() {
            return Err(FormatError::field(
                file,
                at("view_angle_deg"),
                "must be finite",
            ));
        }
        if e.label.is_some() != e.label_id.is_some() {
            return Err(FormatError::field(
                file,
                at("label"),
                "`label` and `label_id` go together",
            ));
        }
        if e.label.is_some() && e.mask.is_some() {
            return Err(FormatError::field(
                file,
                at("mask"),
                "give `mask` or `label`, not both",
            ));
        }
    }
    Ok(())
}

/// Reads `file,view_angle_deg[,mask][,label,label_id]` rows (columns named by the header).
fn read_csv_listing(path: &Path) -> Result<ViewListing, RecognitionError> {
    let text = read_text_limited(path, TEXT_LIMIT)?;
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    let header: Vec<&str> = lines
        .next()
        .map(|(_, l)| l.split(',').map(str::trim).collect())
        .unwrap_or_default();
    let col = |name: &str| header.iter().position(|h| *h == name);
    let (Some(fc), Some(ac)) = (col("file"), col("view_angle_deg")) else {
        return Err(FormatError::line(
            path,
            1,
            "header must name `file` and `view_angle_deg` columns",
        )
        .into());
    };
    let mut views = Vec::new();
    for (i, line) in lines {
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        let bad = |what: String| FormatError::line(path, i + 1, what);
        let cell = |c: Option<usize>| c.and_then(|c| cells.get(c)).filter(|s| !s.is_empty());
        let file = cell(Some(fc)).ok_or_else(|| bad("empty `file`".into()))?;
        let angle = cell(Some(ac))
            .and_then(|s| s.parse::<f64>().ok())
            .filter(|a| a.is_finite())
            .ok_or_else(|| bad("`view_angle_deg` must be a finite number".into()))?;
        let label_id = match cell(col("label_id")) {
            Some(s) => Some(
                s.parse::<u16>()
                    .map_err(|_| bad(format!("label_id `{s}` is not 0–65535")))?,
            ),
            None => None,
        };
        views.push(ViewEntry {
            file: PathBuf::from(file),
            view_angle_deg: angle,
            label: cell(col("label")).map(PathBuf::from),
            label_id,
            mask: cell(col("mask")).map(PathBuf::from),
        });
    }
    check_entries(path, &views, "row")?;
    Ok(ViewListing {
        version: VIEWS_VERSION,
        class: None,
        symmetry_order: None,
        intrinsics: None,
        views,
        held_out: Vec::new(),
    })
}

/// The source of one listed view, paths resolved against `dir`.
#[must_use]
pub fn entry_source(dir: &Path, e: &ViewEntry, intrinsics: Option<CameraIntrinsics>) -> ViewSource {
    let file = dir.join(&e.file);
    let is_png = file
        .extension()
        .is_some_and(|x| x.eq_ignore_ascii_case("png"));
    if !is_png {
        return ViewSource::PointCloud { path: file };
    }
    let selection = match (&e.label, e.label_id, &e.mask) {
        (Some(l), Some(id), _) => PixelSelection::Label {
            file: dir.join(l),
            id,
        },
        (_, _, Some(m)) => PixelSelection::Mask { file: dir.join(m) },
        _ => PixelSelection::All,
    };
    ViewSource::DepthPng {
        depth: file,
        intrinsics,
        selection,
    }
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
