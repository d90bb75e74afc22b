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

use objloc_core::Se2;
use objloc_core::dataset::Dataset;
use objloc_core::occupancy_grid::OccupancyGrid;
use objloc_core::planar_scan::PlanarScan;
use objloc_localizer::replay::{ReplayError, replay_dataset};
use objloc_localizer::{Evidence, Localizer, LocalizerConfig, MapBundle};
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

    /// The mode's name, as the tables and file names write it.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Mode::Objects => "objects",
            Mode::Scan => "scan",
            Mode::Fused => "fused",
        }
    }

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

/// Runs `mode` over a dataset and its scans (one per frame) through one [`Localizer`] of the
/// dataset's objects, `grid` and `models`, configured by `cfg` with its evidence set by `mode`:
/// each step's objects and scan together, [`replay_dataset`] — the loop `objloc localize
/// --dataset` runs.
pub fn localize_run(
    ds: &Dataset,
    scans: &[PlanarScan],
    models: &BandedLibrary,
    grid: &OccupancyGrid,
    mode: Mode,
    cfg: &LocalizerConfig,
    seed: u64,
) -> Result<Vec<LocalizedStep>, ReplayError> {
    let bundle = MapBundle::objects(ds.map.clone())
        .with_grid(grid.clone())
        .with_models(models.clone());
    let mut localizer = Localizer::new(bundle, mode_config(cfg, mode), seed)?;
    let estimates = replay_dataset(ds, None, Some(scans), &mut localizer, |_, _, _| Ok(()))?;
    Ok(estimates
        .into_iter()
        .map(|e| LocalizedStep {
            estimate: e.pose,
            hypotheses: e.hypotheses,
            scan_used: e.scan_used,
        })
        .collect())
}

/// `cfg` with its evidence set by `mode`: the configuration file of a run.
#[must_use]
pub fn mode_config(cfg: &LocalizerConfig, mode: Mode) -> LocalizerConfig {
    let mut lc = cfg.clone();
    lc.evidence = mode.evidence();
    lc
}
