//! `objloc simulate`: a world file (or the embedded default world) to a dataset directory.

use anyhow::Context;
use objloc_sim::World;
use std::path::PathBuf;

/// Simulate a robot in a world and write a dataset directory.
///
/// Example: `objloc simulate --world worlds/lab.toml --seed 7 --out data/lab-7`
#[derive(clap::Args)]
pub struct Args {
    /// World file (TOML); the embedded default world when omitted.
    #[arg(long)]
    pub world: Option<PathBuf>,
    /// Seed of every random draw (odometry and observation noise).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Output dataset directory (created; existing files in it are replaced atomically).
    #[arg(long)]
    pub out: PathBuf,
    /// Observe with a depth camera: render every frame, cut it into the objects' partial views
    /// and describe each by PVHK (GLSOR-3D); without it, objects are seen as noisy points.
    #[arg(long)]
    pub depth_camera: bool,
}

/// Loads `--world`, or the embedded default world.
pub fn load_world(path: Option<&PathBuf>) -> anyhow::Result<World> {
    match path {
        Some(p) => Ok(World::load(p)?),
        None => Ok(World::default_world()),
    }
}

/// Runs the subcommand.
pub fn run(a: &Args) -> anyhow::Result<()> {
    let world = load_world(a.world.as_ref())?;
    let ds = if a.depth_camera {
        objloc_glsor3d::simulate_depth(&world, &objloc_glsor3d::DepthSimConfig::default(), a.seed)?
    } else {
        objloc_sim::simulate(&world, a.seed)?
    };
    ds.save(&a.out)
        .with_context(|| format!("writing dataset {}", a.out.display()))?;
    if !super::progress::quiet() {
        let seen: usize = ds.frames.iter().map(|f| f.objects.len()).sum();
        let described = ds
            .frames
            .iter()
            .flat_map(|f| &f.objects)
            .filter(|o| o.descriptor.is_some())
            .count();
        eprintln!(
            "wrote {} steps, {seen} object observations ({described} with descriptors) to {}",
            ds.len(),
            a.out.display()
        );
    }
    Ok(())
}
