//! `objloc map`: occupancy grids made from recordings.

use objloc_scanmatch::carmen::{CarmenOptions, read_carmen};
use objloc_scanmatch::occupancy_mapping::{MappingConfig, map_from_log};
use std::path::{Path, PathBuf};

/// Make a map from a recording.
///
/// Example: `objloc map from-carmen fuzz/corpus/carmen/valid.clf --out map.yaml`
#[derive(clap::Args)]
pub struct Args {
    #[command(subcommand)]
    pub which: Which,
}

/// The map makers.
#[derive(clap::Subcommand)]
pub enum Which {
    /// An occupancy grid ray-cast from a CARMEN log's corrected laser poses (log-odds occupancy
    /// mapping: free along each beam, occupied at its end), written as a ROS map_server YAML +
    /// PGM (occupied 0, free 254, unknown 205; thresholds 0.65 / 0.196), atomically.
    ///
    /// Example: `objloc map from-carmen fuzz/corpus/carmen/valid.clf --resolution 0.05 --out map.yaml`
    ///
    /// Example: `objloc map from-carmen ../shared/data/laser/intel-corrected.log.gz --out intel.yaml`
    FromCarmen(FromCarmenArgs),
}

/// Options of `map from-carmen`.
#[derive(clap::Args)]
pub struct FromCarmenArgs {
    /// The CARMEN log (`.log`, `.clf`, or gzip-compressed `.gz`); the FLASER lines' pose
    /// fields are taken as the laser's map poses (the SLAM-corrected ones in `*-corrected`
    /// logs).
    pub log: PathBuf,
    /// Cell side (metres).
    #[arg(long, default_value_t = 0.05)]
    pub resolution: f64,
    /// Beams are used up to this range (metres); longer ones and those without a return clear
    /// the cells up to it and mark nothing occupied.
    #[arg(long, default_value_t = MappingConfig::default().max_range)]
    pub max_range: f64,
    /// The YAML to write; the PGM is written beside it with the same stem.
    #[arg(long)]
    pub out: PathBuf,
}

/// Runs the subcommand.
pub fn run(a: &Args) -> anyhow::Result<()> {
    match &a.which {
        Which::FromCarmen(f) => from_carmen(f),
    }
}

/// Reads a CARMEN log and builds its map.
pub fn carmen_map(
    log: &Path,
    resolution: f64,
    max_range: f64,
) -> anyhow::Result<(
    objloc_scanmatch::carmen::CarmenLog,
    objloc_core::occupancy_grid::OccupancyGrid,
)> {
    let log_data = read_carmen(log, &CarmenOptions::default())?;
    let cfg = MappingConfig {
        resolution,
        max_range,
        ..MappingConfig::default()
    };
    let grid = map_from_log(&log_data, &cfg, |_| true)
        .map_err(|e| anyhow::anyhow!("{}: {e}", log.display()))?;
    Ok((log_data, grid))
}

fn from_carmen(a: &FromCarmenArgs) -> anyhow::Result<()> {
    let (log, grid) = carmen_map(&a.log, a.resolution, a.max_range)?;
    if let Some(dir) = a.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)?;
    }
    grid.save(&a.out)?;
    super::progress::note(format_args!(
        "wrote {} ({} × {} cells at {} m, from {} scans)",
        a.out.display(),
        grid.width,
        grid.height,
        grid.resolution,
        log.scans.len()
    ));
    Ok(())
}
