//! `objloc experiment worlds`: global localization in generated houses and the real Gazebo
//! buildings, with position, glsor3d, scan and fused evidence (`objloc_worlds::experiment`).

use super::experiment::{SeedRange, parse_seed_range};
use objloc_worlds::experiment::{Mode, WorldsConfig, WorldsReport, run_worlds};
use std::path::PathBuf;

/// Options of `experiment worlds`.
#[derive(clap::Args)]
pub struct Args {
    /// Generated houses (their seeds count up from the first of `--seeds`).
    #[arg(long, default_value_t = 20)]
    pub count: usize,
    /// The houses' seeds, `A..B` inclusive; overrides `--count`. Parameters are chosen on seeds
    /// below 1000 only; 1000..1019 are the held-out houses.
    #[arg(long, value_parser = parse_seed_range)]
    pub seeds: Option<SeedRange>,
    /// Rooms per house.
    #[arg(long, default_value_t = 4)]
    pub rooms: usize,
    /// The furniture meshes the houses are furnished from.
    #[arg(long, default_value = "../shared/data/meshes")]
    pub meshes: PathBuf,
    /// The real Gazebo worlds' folder (each sub-folder with an `objects.csv` is a world);
    /// `none` for generated houses only.
    #[arg(long, default_value = "../shared/data/worlds")]
    pub real_worlds: PathBuf,
    /// Simulation seeds of each real world, `A..B`.
    #[arg(long, value_parser = parse_seed_range, default_value = "1..3")]
    pub real_seeds: SeedRange,
    /// The modes, comma-separated: position, glsor3d, scan, fused.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "position,glsor3d,scan,fused"
    )]
    pub modes: Vec<String>,
    /// The localizer configuration each mode starts from (a TOML file, `objloc config show`);
    /// the `objloc` preset when omitted. Each run's own is written under `--out`
    /// (`configs/<world>-seed<seed>-<mode>.toml`), and its command names it.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Two 2-room houses and one seed of each real world.
    #[arg(long)]
    pub quick: bool,
    /// Print the report as JSON.
    #[arg(long)]
    pub json: bool,
    /// Where the worlds, datasets, models, runs, figures and runs.json go.
    #[arg(long, default_value = "results/worlds")]
    pub out: PathBuf,
}

fn parse_mode(s: &str) -> anyhow::Result<Mode> {
    Mode::ALL
        .into_iter()
        .find(|m| m.name() == s)
        .ok_or_else(|| {
            anyhow::anyhow!(
                "--modes: unknown mode `{s}`, expected position, glsor3d, scan or fused"
            )
        })
}

/// Runs the experiment and prints its table.
pub fn run(a: &Args) -> anyhow::Result<()> {
    let modes = a
        .modes
        .iter()
        .map(|m| parse_mode(m.trim()))
        .collect::<anyhow::Result<Vec<_>>>()?;
    if !(1..=12).contains(&a.rooms) {
        anyhow::bail!("--rooms must be 1–12");
    }
    let house_seeds: Vec<u64> = match (&a.seeds, a.quick) {
        (Some(s), _) => s.0.clone(),
        (None, true) => vec![1, 2],
        (None, false) => (1..=a.count as u64).collect(),
    };
    let real_worlds: Vec<PathBuf> = if a.real_worlds.as_os_str() == "none" {
        Vec::new()
    } else {
        let mut dirs: Vec<PathBuf> = std::fs::read_dir(&a.real_worlds)
            .map_err(|e| objloc_core::FormatError::io(&a.real_worlds, e))?
            .flatten()
            .map(|e| e.path())
            .filter(|p| p.join("objects.csv").is_file())
            .collect();
        dirs.sort();
        dirs
    };
    let cfg = WorldsConfig {
        house_seeds,
        rooms: if a.quick { 2 } else { a.rooms },
        meshes_dir: a.meshes.clone(),
        real_worlds,
        real_seeds: if a.quick {
            a.real_seeds.0.iter().take(1).copied().collect()
        } else {
            a.real_seeds.0.clone()
        },
        modes,
        base: match &a.config {
            Some(p) => objloc_localizer::LocalizerConfig::load(p)?,
            None => objloc_localizer::LocalizerConfig::default(),
        },
        out: a.out.clone(),
    };
    let report = run_worlds(&cfg, &super::progress::Bar::new())?;
    if a.json {
        return super::print_json(&report);
    }
    print_table(&report);
    Ok(())
}

fn print_table(r: &WorldsReport) {
    outln!("| world | mode | runs | success | median steps to converge | median final error |");
    outln!("|---|---|---|---|---|---|");
    for row in &r.rows {
        outln!(
            "| {} | {} | {} | {:.0} % | {} | {:.3} m, {:.1}° |",
            row.kind,
            row.mode.name(),
            row.runs,
            100.0 * row.success_rate,
            row.median_steps_to_converge
                .map_or("-".to_string(), |s| format!("{s:.1}")),
            row.median_final_position_m,
            row.median_final_heading_deg
        );
    }
    for s in &r.skipped {
        outln!(
            "skipped: {}{}: {}",
            s.world,
            s.mode.map_or(String::new(), |m| format!(" {}", m.name())),
            s.reason
        );
    }
    for n in &r.notes {
        outln!("note: {n}");
    }
}
