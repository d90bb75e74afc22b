//! `objloc hybrid`: build a hybrid map (nodes of horizontal depth maps and object location
//! maps, Park et al. 2009) and localize in it from one observation.

use super::render::parse_pose;
use super::simulate::load_world;
use objloc_core::Se2;
use objloc_hybrid::{HybridMap, LocalizeConfig, Observation, SsmPreset};
use objloc_hybrid_sim::environments::{self, Environment};
use objloc_hybrid_sim::features::{FeatureConfig, sample_feature_objects};
use objloc_hybrid_sim::{BuildConfig, SensorConfig, build_hybrid_map, observe};
use objloc_localizer::{Localizer, LocalizerConfig, MapBundle};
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
    /// Localize globally in a hybrid map (Sec. 4) from one observation — made at `--pose` of
    /// the world, or read from `--observation FILE` (a robot's own, or one that `objloc
    /// experiment hybrid --out` wrote): recognition, candidate nodes, coarse pose, fine pose by
    /// SSM, confidence.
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
    /// The robot's true pose `x,y,theta`: where the observation is made, or with
    /// `--observation` the pose the error is reported against.
    #[arg(long, value_parser = parse_pose, allow_hyphen_values = true, required_unless_present = "observation")]
    pub pose: Option<Se2>,
    /// An observation file (JSON, `objloc_hybrid::observation_file`) to localize from instead
    /// of observing the scene; `--seed` is then the seed of the fine pose's sampling.
    #[arg(long, conflicts_with_all = ["world", "env"])]
    pub observation: Option<PathBuf>,
    /// The fine pose's SSM: tuned (default), paper or fast.
    #[arg(long, default_value = "tuned", value_parser = parse_preset)]
    pub ssm: SsmPreset,
    /// Candidates whose coarse pose has fewer inliers than this share of the best one's do not
    /// enter the fine pose (0 is the paper).
    #[arg(long, default_value_t = LocalizeConfig::default().min_inlier_share)]
    pub min_inlier_share: f64,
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
            let obs = match (&l.observation, l.pose) {
                (Some(path), _) => Observation::load(path)?,
                (None, Some(pose)) => {
                    let (scene, landmarks, _) = scene(&l.scene)?;
                    let objects = sample_feature_objects(
                        &scene,
                        &landmarks,
                        &FeatureConfig::default(),
                        l.scene.seed,
                    );
                    observe(
                        &scene,
                        &objects,
                        pose,
                        &SensorConfig::default(),
                        l.scene.seed.wrapping_add(1),
                    )
                }
                (None, None) => anyhow::bail!("--pose or --observation is required"),
            };
            if !(0.0..=1.0).contains(&l.min_inlier_share) {
                anyhow::bail!(
                    "--min-inlier-share is {}, expected a share in [0, 1]",
                    l.min_inlier_share
                );
            }
            // The one Localizer: a robot switched on here, odometry at rest, one place
            // observation (its first is localized with the Localizer's seed).
            let mut cfg = LocalizerConfig::default();
            cfg.place.ssm = l.ssm;
            cfg.place.min_inlier_share = l.min_inlier_share;
            let mut robot = Localizer::new(MapBundle::hybrid(map), cfg, l.scene.seed)?;
            robot.odometry(0.0, Se2::IDENTITY)?;
            let r = robot.place(0.0, &obs)?.fix?;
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
            let fell_back = if r.fell_back {
                " (fell back to the coarse pose)"
            } else {
                ""
            };
            match l.pose {
                Some(pose) => outln!(
                    "confidence {:.3}{fell_back}; error against the true pose {:.3} m, {:.2}°",
                    r.confidence,
                    w.distance(&pose),
                    w.heading_error(&pose).to_degrees()
                ),
                None => outln!("confidence {:.3}{fell_back}", r.confidence),
            }
            Ok(())
        }
    }
}
