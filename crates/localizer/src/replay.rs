//! A recorded dataset replayed through the [`Localizer`]: per step, its odometry, then its
//! depth PNG (a frames dataset, perceived by the localizer) or its object observations. Every
//! driver of a dataset — `objloc localize`, `objloc demo`, the Python binding — is this loop.

use crate::error::LocalizerError;
use crate::localizer::{Localizer, LocalizerEstimate};
use objloc_core::FormatError;
use objloc_core::dataset::{Dataset, DepthFrames};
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
/// step (to write particles, draw a bar); an `Err` from it stops the replay.
pub fn replay_dataset(
    ds: &Dataset,
    frames: Option<FramesOnDisk<'_>>,
    localizer: &mut Localizer,
    mut each: impl FnMut(usize, &Localizer, &LocalizerEstimate) -> Result<(), String>,
) -> Result<Vec<LocalizerEstimate>, ReplayError> {
    let camera = frames.map(|f| frame_camera(&f.frames.camera));
    let mut out = Vec::with_capacity(ds.len());
    for (t, frame) in ds.frames.iter().enumerate() {
        let odometry = &ds.odometry[t];
        // A dataset pairs one odometry pose with each frame; its stamp may trail the frame's.
        localizer.odometry(odometry.stamp.min(frame.stamp), odometry.pose)?;
        let estimate = match (frames, &camera) {
            (Some(f), Some(camera)) => {
                let depth = read_depth_png(&f.dir.join(&f.frames.files[t].depth))?;
                localizer
                    .depth(frame.stamp, &depth, camera)
                    .map_err(|e| match e {
                        LocalizerError::BadValue { field, what, .. } if field == "image" => {
                            ReplayError::Format(FormatError::file(
                                &f.dir.join(&f.frames.files[t].depth),
                                what,
                            ))
                        }
                        e => ReplayError::Localizer(e),
                    })?
            }
            _ => localizer.observations(frame.stamp, &frame.objects)?,
        };
        each(t, localizer, &estimate).map_err(ReplayError::Stopped)?;
        out.push(estimate);
    }
    Ok(out)
}
