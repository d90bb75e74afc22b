//! One localizer, three ways of feeding it — the runtime's `objloc_localizer::Localizer` with
//! its evidence set to:
//!
//! - `objects`: GLSOR-3D as objloc runs it (Eq. 4–7 with PVHK appearance, observation seeding,
//!   augmented MCL); the anchor estimate.
//! - `scan`: Monte Carlo localization from the horizontal scan alone (likelihood field or beam
//!   model), uniform start, the anchor estimate: ROS AMCL's global localization.
//! - `fused`, coarse to fine: the object update and observation seeding propose hypotheses;
//!   the scan update is switched on once they have narrowed the posterior to a few clusters
//!   (`objloc_localizer::config::ScanGate`), and each hypothesis is refined by scan matching
//!   against the walls (`objloc_localizer::scan_refinement`). The answer is the heaviest
//!   refined hypothesis; all of them are reported.

use crate::fused_dataset::FusedRun;
use objloc_core::Se2;
use objloc_core::occupancy_grid::OccupancyGrid;
use objloc_localizer::{Evidence, Localizer, LocalizerConfig, LocalizerError, MapBundle};
use objloc_pf::hypotheses::Hypotheses;
use objloc_recognition::BandedLibrary;
use serde::{Deserialize, Serialize};

/// What the filter is fed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    /// Objects only.
    Objects,
    /// Scan only.
    Scan,
    /// Objects, then scan, coarse to fine.
    Fused,
}

impl Mode {
    /// Every mode, in table order.
    pub const ALL: [Mode; 3] = [Mode::Objects, Mode::Scan, Mode::Fused];

    /// The localizer's evidence for the mode.
    #[must_use]
    pub fn evidence(self) -> Evidence {
        match self {
            Mode::Objects => Evidence::Objects,
            Mode::Scan => Evidence::Scan,
            Mode::Fused => Evidence::Fused,
        }
    }
}

/// The answer at one step.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LocalizedStep {
    /// The pose reported.
    pub estimate: Se2,
    /// Every place still possible, heaviest first.
    pub hypotheses: Hypotheses,
    /// Whether the scan weighed the particles at this step.
    pub scan_used: bool,
}

/// Runs `mode` over `run` through one [`Localizer`] of the map's objects, `grid` and `models`,
/// configured by `cfg` with its evidence set by `mode`: each step's objects and scan together.
pub fn localize_run(
    run: &FusedRun,
    models: &BandedLibrary,
    grid: &OccupancyGrid,
    mode: Mode,
    cfg: &LocalizerConfig,
    seed: u64,
) -> Result<Vec<LocalizedStep>, LocalizerError> {
    let ds = &run.dataset;
    let bundle = MapBundle::objects(ds.map.clone())
        .with_grid(grid.clone())
        .with_models(models.clone());
    let mut lc = cfg.clone();
    lc.evidence = mode.evidence();
    let mut localizer = Localizer::new(bundle, lc, seed)?;
    let mut out = Vec::with_capacity(ds.len());
    for (t, frame) in ds.frames.iter().enumerate() {
        let odometry = &ds.odometry[t];
        localizer.odometry(odometry.stamp.min(frame.stamp), odometry.pose)?;
        let e = localizer.observations_and_beams(frame.stamp, &frame.objects, &run.scans[t])?;
        out.push(LocalizedStep {
            estimate: e.pose,
            hypotheses: e.hypotheses,
            scan_used: e.scan_used,
        });
    }
    Ok(out)
}
