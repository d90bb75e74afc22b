//! `objloc hybrid`: build a hybrid map (nodes of horizontal depth maps and object location
//! maps, Park et al. 2009) and localize in it from one observation.

use super::render::parse_pose;
use super::simulate::load_world;
use objloc_core::Se2;
use objloc_hybrid::environments::{self, Environment};
use objloc_hybrid::features::{FeatureConfig, sample_feature_objects};
use objloc_hybrid::{
    BuildConfig, HybridMap, LocalizeConfig, SensorConfig, SsmPreset, build_hybrid_map, localize,
    observe,
};
use objloc_render::Scene;
use std::path::PathBuf;

/// Hybrid maps (Park et al. 2009): build one, or localize in one.
///
/// Example: `objloc hybrid build --env home --out home.json && objloc hybrid localize --map home.json --env home --pose 2.0,1.5,0.3 --json`
#[derive(clap::Args)]
pub struct Args {
    #[command(subcommand)]
    pub action: Action,
}

/// What to do.
#[derive(clap::Subcommand)]
pub enum Action {
    /// Build a hybrid map of a world with nodes at the given poses; arcs and their transforms
    /// come from node alignment by stochastic scan matching (Sec. 3.2).
    ///
    /// Example: `objloc hybrid build --env home --out home-map.json`
    Build(BuildArgs),
    /// Observe from a pose of the world and localize globally in a hybrid map (Sec. 4):
    /// recognition, candidate nodes, coarse pose, fine pose by SSM, confidence.
    ///
    /// Example: `objloc hybrid localize --map home-map.json --env home --pose 2.0,1.5,0.3 --json`
    Localize(LocalizeArgs),
}

/// Where the scene comes from.
#[derive(clap::Args)]
pub struct SceneArgs {
    /// A world file whose objects all carry features.
    #[arg(long, conflicts_with = "env")]
    pub world: Option<PathBuf>,
    /// One of the paper's environments: home (10 × 5 m, 5 nodes) or office (17 × 7 m, 22 nodes).
    #[arg(long, value_parser = parse_env)]
    pub env: Option<Environment>,
    /// Seed of features and sensor noise.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
}

/// Options of `hybrid build`.
#[derive(clap::Args)]
pub struct BuildArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Node poses `x,y,theta;x,y,theta;…` (required with --world; the environment's own with --env).
    #[arg(long)]
    pub nodes: Option<String>,
    /// The map file to write (JSON).
    #[arg(long)]
    pub out: PathBuf,
}

/// Options of `hybrid localize`.
#[derive(clap::Args)]
pub struct LocalizeArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// The hybrid map (from `objloc hybrid build` with the same scene and seed).
    #[arg(long)]
    pub map: PathBuf,
    /// The robot's true pose `x,y,theta`, where the observation is made.
    #[arg(long, value_parser = parse_pose, allow_hyphen_values = true)]
    pub pose: Se2,
    /// The fine pose's SSM: tuned (default), paper or fast.
    #[arg(long, default_value = "tuned", value_parser = parse_preset)]
    pub ssm: SsmPreset,
    /// Print the whole result as JSON.
    #[arg(long)]
    pub json: bool,
}

fn parse_env(s: &str) -> Result<Environment, String> {
    match s {
        "home" => Ok(Environment::Home),
        "office" => Ok(Environment::Office),
        _ => Err(format!(
            "unknown environment `{s}`, expected home or office"
        )),
    }
}

/// Parses an SSM preset name.
pub fn parse_preset(s: &str) -> Result<SsmPreset, String> {
    match s {
        "tuned" => Ok(SsmPreset::Tuned),
        "paper" => Ok(SsmPreset::Paper),
        "fast" => Ok(SsmPreset::Fast),
        _ => Err(format!(
            "unknown SSM preset `{s}`, expected tuned, paper or fast"
        )),
    }
}

/// The scene, its landmark instances and default node poses.
fn scene(a: &SceneArgs) -> anyhow::Result<(Scene, Vec<u16>, Vec<Se2>)> {
    if let Some(env) = a.env {
        let w = environments::world(env);
        return Ok((w.scene, w.landmarks, w.node_poses));
    }
    let world = load_world(a.world.as_ref())?;
    let scene = objloc_sim::scene3d::build_scene(&world, &world.base_dir)?;
    Ok((scene, Vec::new(), Vec::new()))
}

fn parse_nodes(s: &str) -> anyhow::Result<Vec<Se2>> {
    s.split(';')
        .filter(|p| !p.trim().is_empty())
        .map(|p| parse_pose(p).map_err(|e| anyhow::anyhow!("--nodes: {e}")))
        .collect()
}

/// Runs the subcommand.
pub fn run(a: &Args) -> anyhow::Result<()> {
    match &a.action {
        Action::Build(b) => {
            let (scene, landmarks, default_nodes) = scene(&b.scene)?;
            let nodes = match &b.nodes {
                Some(s) => parse_nodes(s)?,
                None if !default_nodes.is_empty() => default_nodes,
                None => {
                    anyhow::bail!("--nodes is required with --world (e.g. --nodes \"1,1,0;4,1,0\")")
                }
            };
            let objects =
                sample_feature_objects(&scene, &landmarks, &FeatureConfig::default(), b.scene.seed);
            let map = build_hybrid_map(
                &scene,
                &nodes,
                &objects,
                &BuildConfig::default(),
                b.scene.seed,
            );
            map.save(&b.out)?;
            eprintln!(
                "wrote {} nodes, {} arcs to {}",
                map.nodes.len(),
                map.arcs.len(),
                b.out.display()
            );
            Ok(())
        }
        Action::Localize(l) => {
            let map = HybridMap::load(&l.map)?;
            let (scene, landmarks, _) = scene(&l.scene)?;
            let objects =
                sample_feature_objects(&scene, &landmarks, &FeatureConfig::default(), l.scene.seed);
            let obs = observe(
                &scene,
                &objects,
                l.pose,
                &SensorConfig::default(),
                l.scene.seed.wrapping_add(1),
            );
            let r = localize(
                &map,
                &obs,
                &LocalizeConfig::with_preset(l.ssm),
                l.scene.seed,
            )?;
            if l.json {
                return super::print_json(&r);
            }
            let w = r.pose_in_world;
            let n = r.pose_in_node;
            outln!(
                "node {} (id {}); pose in node ({:.3}, {:.3}, {:.2}°); in world ({:.3}, {:.3}, {:.2}°)",
                r.node,
                r.node_id,
                n.x,
                n.y,
                n.theta.to_degrees(),
                w.x,
                w.y,
                w.theta.to_degrees()
            );
            outln!(
                "confidence {:.3}{}; error against the true pose {:.3} m, {:.2}°",
                r.confidence,
                if r.fell_back {
                    " (fell back to the coarse pose)"
                } else {
                    ""
                },
                w.distance(&l.pose),
                w.heading_error(&l.pose).to_degrees()
            );
            Ok(())
        }
    }
}
