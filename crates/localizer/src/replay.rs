//! A recorded dataset replayed through the [`Localizer`]: per step, its odometry, then its
//! depth PNG (a frames dataset, perceived by the localizer) or its object observations, and
//! the step's planar scan when the dataset has scans (one filter step weighs both). Every
//! driver of a dataset — `objloc localize`, `objloc demo`, the experiments, the Python
//! binding — is this loop.

use crate::error::LocalizerError;
use crate::localizer::{Localizer, LocalizerEstimate};
use objloc_core::FormatError;
use objloc_core::dataset::{Dataset, DepthFrames};
use objloc_core::planar_scan::PlanarScan;
use objloc_mesh::png16::read_depth_png;
use objloc_perception::frame_perception::frame_camera;
use std::path::Path;

/// Why a replay stopped.
#[derive(Debug, thiserror::Error)]
pub enum ReplayError {
    /// A depth PNG could not be read.
    #[error(transparent)]
    Format(#[from] FormatError),
    /// The localizer refused an input.
    #[error(transparent)]
    Localizer(#[from] LocalizerError),
    /// The caller's callback stopped the replay.
    #[error("{0}")]
    Stopped(String),
}

/// The depth PNGs of a frames dataset and the directory they are relative to.
#[derive(Debug, Clone, Copy)]
pub struct FramesOnDisk<'a> {
    /// The `camera` and per-frame file names of `dataset.json` / `observations.json`.
    pub frames: &'a DepthFrames,
    /// The dataset directory.
    pub dir: &'a Path,
}

/// Replays `ds` through `localizer`, calling `each(t, &localizer, &estimate)` after every
/// step (to write particles, draw a bar); an `Err` from it stops the replay. With `scans` (one
/// per frame, `Dataset::load_scans`), frame `t`'s objects and scan `t` are one filter step
/// ([`Localizer::observations_and_scan`]).
pub fn replay_dataset(
    ds: &Dataset,
    frames: Option<FramesOnDisk<'_>>,
    scans: Option<&[PlanarScan]>,
    localizer: &mut Localizer,
    mut each: impl FnMut(usize, &Localizer, &LocalizerEstimate) -> Result<(), String>,
) -> Result<Vec<LocalizerEstimate>, ReplayError> {
    let camera = frames.map(|f| frame_camera(&f.frames.camera));
    let mut out = Vec::with_capacity(ds.len());
    for (t, frame) in ds.frames.iter().enumerate() {
        let odometry = &ds.odometry[t];
        // A dataset pairs one odometry pose with each frame; its stamp may trail the frame's.
        localizer.odometry(odometry.stamp.min(frame.stamp), odometry.pose)?;
        let scan = scans.and_then(|s| s.get(t));
        let estimate = match (frames, &camera) {
            (Some(f), Some(camera)) => {
                let path = f.dir.join(&f.frames.files[t].depth);
                let depth = read_depth_png(&path)?;
                let bad_image = |e| match e {
                    LocalizerError::BadValue { field, what, .. } if field == "image" => {
                        ReplayError::Format(FormatError::file(&path, what))
                    }
                    e => ReplayError::Localizer(e),
                };
                match scan {
                    Some(scan) => {
                        // Perceived as `depth` perceives it, then weighed with the scan.
                        let objects = localizer
                            .perceive(frame.stamp, &depth, camera)
                            .map_err(bad_image)?;
                        localizer.observations_and_scan(frame.stamp, &objects, scan)?
                    }
                    None => localizer
                        .depth(frame.stamp, &depth, camera)
                        .map_err(bad_image)?,
                }
            }
            _ => match scan {
                Some(scan) => localizer.observations_and_scan(frame.stamp, &frame.objects, scan)?,
                None => localizer.observations(frame.stamp, &frame.objects)?,
            },
        };
        each(t, localizer, &estimate).map_err(ReplayError::Stopped)?;
        out.push(estimate);
    }
    Ok(out)
}
