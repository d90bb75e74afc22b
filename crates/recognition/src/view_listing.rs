//! The listing of a folder of captured partial views: `views.json` (versioned) or `views.csv`,
//! each view a depth PNG (TUM convention) or PLY / PCD cloud with its view angle (Eq. 6 of
//! GLSOR-3D) and an optional label image + id or mask. Every error names the listing and the
//! entry (`views[3].label`) or line.
//!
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
    /// The class (default: [`crate::FolderModelConfig::class`], else the folder name).
    #[serde(default)]
    pub class: Option<String>,
    /// Symmetry order (default: [`crate::FolderModelConfig::symmetry_order`]).
    #[serde(default)]
    pub symmetry_order: Option<u32>,
    /// Intrinsics of the depth PNGs (default: the Kinect's, scaled to the image width).
    #[serde(default)]
    pub intrinsics: Option<CameraIntrinsics>,
    /// The stored views.
    pub views: Vec<ViewEntry>,
    /// Views that calibrate λ ([`objloc_pvhk::LambdaRule::HeldOut`]).
    #[serde(default)]
    pub held_out: Vec<ViewEntry>,
}

/// Reads and checks `dir/views.json`, or `dir/views.csv` when there is no JSON listing.
pub fn read_listing(dir: &Path) -> Result<ViewListing, RecognitionError> {
    let json = dir.join("views.json");
    let csv = dir.join("views.csv");
    let listing = if json.is_file() || !csv.is_file() {
        let text = read_text_limited(&json, TEXT_LIMIT)?;
        let l: ViewListing = objloc_core::error::from_json_str(&text, &json)?;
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
        return ViewSource::PointCloud {
            path: file,
            optical_from_cloud: None,
        };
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
