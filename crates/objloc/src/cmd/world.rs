//! `objloc world`: generated houses and real Gazebo building worlds, as world files.

use anyhow::Context;
use objloc_worlds::gazebo;
use objloc_worlds::house::{self, HouseConfig};
use std::path::{Path, PathBuf};

/// Make world files: generated houses, or real Gazebo building worlds imported.
///
/// Example: `objloc world generate --seed 1 --rooms 3 --meshes ../shared/data/meshes --out house-1.toml`
#[derive(clap::Args)]
pub struct Args {
    #[command(subcommand)]
    action: Action,
}

#[derive(clap::Subcommand)]
enum Action {
    /// Generate a house: rooms joined by doors, furniture from a mesh folder placed as people
    /// furnish rooms, a collision-free tour of the rooms; also writes `<out>-map.yaml` (walls
    /// and furniture outlines) for `localize --grid`. The same seed writes the same file.
    ///
    /// Example: `objloc world generate --seed 3 --rooms 4 --meshes ../shared/data/meshes --out house-3.toml`
    Generate(GenerateArgs),
    /// Import a Gazebo world folder (objects.csv, meshes/, the laser map): writes the world
    /// file, `<out>-meshes/` (meshes re-centred at their footprints), `<out>-map.yaml` (the grid
    /// as it is, for `localize --grid`) and `<out>-walls.yaml` (the grid with the furniture
    /// cells recognized as the map's objects removed: the floor plan the renderer extrudes).
    ///
    /// Example: `objloc world import-gazebo ../shared/data/worlds/bookstore --out bookstore.toml`
    ImportGazebo(ImportArgs),
}

#[derive(clap::Args)]
struct GenerateArgs {
    /// Seed of every draw (layout, doors, furniture, tour).
    #[arg(long)]
    seed: u64,
    /// Number of rooms (1–12).
    #[arg(long, default_value_t = 4, value_parser = clap::value_parser!(u64).range(1..=12))]
    rooms: u64,
    /// Mesh folder; furniture classes are recognized by file name (bed, nightstand, table,
    /// chair, sofa, cabinet/refrigerator, trash/bin).
    #[arg(long, default_value = "../shared/data/meshes")]
    meshes: PathBuf,
    /// The robot radius the tour keeps clear (metres).
    #[arg(long, default_value_t = objloc_sim::path_check::DEFAULT_ROBOT_RADIUS)]
    robot_radius: f64,
    /// The world file to write.
    #[arg(long)]
    out: PathBuf,
}

#[derive(clap::Args)]
struct ImportArgs {
    /// The world folder (`objects.csv`, `meshes/`, `map.yaml` or `map_walls.yaml`).
    dir: PathBuf,
    /// The robot radius the path keeps clear (metres).
    #[arg(long, default_value_t = objloc_sim::path_check::DEFAULT_ROBOT_RADIUS)]
    robot_radius: f64,
    /// The world file to write.
    #[arg(long)]
    out: PathBuf,
}

fn parent(out: &Path) -> anyhow::Result<()> {
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    Ok(())
}

/// Runs the subcommand.
pub fn run(a: &Args) -> anyhow::Result<()> {
    match &a.action {
        Action::Generate(g) => {
            if !(g.robot_radius > 0.0 && g.robot_radius < 1.0) {
                anyhow::bail!("--robot-radius must be in (0, 1) metres");
            }
            parent(&g.out)?;
            let cfg = HouseConfig {
                seed: g.seed,
                rooms: g.rooms as usize,
                meshes_dir: g.meshes.clone(),
                robot_radius: g.robot_radius,
            };
            let h = house::generate(&cfg)?;
            let header = format!(
                "# objloc world generate --seed {} --rooms {}: {} rooms, {} doors, {} objects.\n\
                 # path.reversible: odd simulation seeds drive the tour backwards; path.jitter\n\
                 # moves each waypoint by a seeded draw.\n",
                g.seed,
                g.rooms,
                h.rooms.len(),
                h.doors.len(),
                h.footprints.len()
            );
            let text = house::to_toml(&h.world, &header)?;
            objloc_core::error::write_atomic(&g.out, text.as_bytes())?;
            let map_yaml = sibling(&g.out, "-map.yaml");
            let mut world = h.world.clone();
            world.base_dir = g.out.parent().unwrap_or(Path::new(".")).to_path_buf();
            let grid = objloc_sim::occupancy_export::occupancy_grid(
                &world,
                &objloc_sim::occupancy_export::ExportConfig::default(),
            )?;
            grid.save(&map_yaml)?;
            super::progress::note(format_args!(
                "wrote {} ({} rooms, {} doors, {} objects, {} waypoints) and {}",
                g.out.display(),
                h.rooms.len(),
                h.doors.len(),
                h.footprints.len(),
                h.world.path.waypoints.len(),
                map_yaml.display()
            ));
        }
        Action::ImportGazebo(i) => {
            parent(&i.out)?;
            let imp = gazebo::import(&i.dir, &i.out, i.robot_radius)?;
            let header = format!(
                "# objloc world import-gazebo {}: {} objects; {} of the grid's {} occupied cells\n\
                 # recognized as furniture and removed from the floor plan's walls.\n",
                i.dir.display(),
                imp.footprints.len(),
                imp.furniture_cells,
                imp.occupied_cells
            );
            let text = house::to_toml(&imp.world, &header)?;
            objloc_core::error::write_atomic(&i.out, text.as_bytes())?;
            super::progress::note(format_args!(
                "wrote {} ({} objects, {} waypoints; {} of {} occupied cells are furniture)",
                i.out.display(),
                imp.footprints.len(),
                imp.world.path.waypoints.len(),
                imp.furniture_cells,
                imp.occupied_cells
            ));
        }
    }
    Ok(())
}

/// `dir/stem<suffix>` beside `out`.
fn sibling(out: &Path, suffix: &str) -> PathBuf {
    let stem = out.file_stem().and_then(|s| s.to_str()).unwrap_or("world");
    out.with_file_name(format!("{stem}{suffix}"))
}
