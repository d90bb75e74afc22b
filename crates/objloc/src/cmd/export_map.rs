//! `objloc export-map`: a world as a ROS map_server YAML + PGM occupancy grid.

use objloc_sim::occupancy_export::{ExportConfig, occupancy_grid};
use std::path::PathBuf;

/// Write a world's walls and object outlines as a ROS map_server map (YAML + PGM), for AMCL,
/// nav2, RViz, or objloc's own scan update.
///
/// Example: `objloc export-map --world crates/sim/worlds/default.toml --resolution 0.05 --out maps/default.yaml`
#[derive(clap::Args)]
pub struct Args {
    /// World file (TOML); the embedded default world when omitted.
    #[arg(long)]
    pub world: Option<PathBuf>,
    /// Cell side (metres).
    #[arg(long, default_value_t = 0.05)]
    pub resolution: f64,
    /// Only the walls, no object outlines.
    #[arg(long)]
    pub walls_only: bool,
    /// The YAML to write; the PGM is written beside it with the same stem.
    #[arg(long)]
    pub out: PathBuf,
}

/// Runs the subcommand.
pub fn run(a: &Args) -> anyhow::Result<()> {
    let world = super::simulate::load_world(a.world.as_ref())?;
    let cfg = ExportConfig {
        resolution: a.resolution,
        objects: !a.walls_only,
        ..ExportConfig::default()
    };
    let grid = occupancy_grid(&world, &cfg)?;
    if let Some(dir) = a.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)?;
    }
    grid.save(&a.out)?;
    super::progress::note(format_args!(
        "wrote {} ({} × {} cells at {} m)",
        a.out.display(),
        grid.width,
        grid.height,
        grid.resolution
    ));
    Ok(())
}
