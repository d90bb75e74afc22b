//! `objloc experiment fused`: objects only, scan only and both in one filter, in rooms of the
//! real Willow Garage floor plan furnished with real meshes.

use objloc_fused::experiment::{FusedExperimentConfig, run_experiment};
use objloc_fused::{ExperimentOutput, ScanModel};
use std::path::PathBuf;

/// Options of `experiment fused`.
#[derive(clap::Args)]
pub struct Args {
    /// Two paths and one seed instead of three paths × three seeds (under two minutes).
    #[arg(long)]
    pub quick: bool,
    /// First seed (the full protocol uses N, N+1, N+2).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Particles J (the filter's default, 2000, when omitted).
    #[arg(long, value_parser = super::particle_count())]
    pub particles: Option<usize>,
    /// Scan model: field (likelihood field) or beam.
    #[arg(long, default_value = "field", value_parser = parse_scan_model)]
    pub scan_model: ScanModel,
    /// When the fused mode starts using the scan: narrowed (once the objects have narrowed the
    /// posterior to a few hypotheses) or always.
    #[arg(long, default_value = "narrowed", value_parser = parse_gate)]
    pub scan_gate: String,
    /// ε of the object update's appearance (`objects.appearance.outlier`); the fused
    /// preset's 0.3 when omitted.
    #[arg(long, value_parser = super::localize::parse_probability)]
    pub appearance_outlier: Option<f64>,
    /// β of the view-robust Eq. 7 (`objects.appearance.class_blend`); the fused preset's 0.3
    /// when omitted.
    #[arg(long, value_parser = super::localize::parse_probability)]
    pub class_blend: Option<f64>,
    /// The shared real data (maps/, meshes/).
    #[arg(long, default_value = "../shared/data")]
    pub data: PathBuf,
    /// Where the rooms' map_server files and every run are written: runs.json (each run with
    /// the `objloc localize` command that reproduces it, run in this directory), the models,
    /// each run's dataset (with its scans and grid) and configuration.
    #[arg(long, default_value = "results/fused")]
    pub out: PathBuf,
    /// Drive only the first N steps of each path (a shorter protocol, for tests).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    pub max_steps: Option<u64>,
    /// Print the rows and the papers' figures as JSON.
    #[arg(long)]
    pub json: bool,
}

/// Parses a scan model name.
pub fn parse_scan_model(s: &str) -> Result<ScanModel, String> {
    match s {
        "field" => Ok(ScanModel::LikelihoodField),
        "beam" => Ok(ScanModel::Beam),
        _ => Err(format!("unknown scan model `{s}`, expected field or beam")),
    }
}

/// Checks a gate name.
pub fn parse_gate(s: &str) -> Result<String, String> {
    match s {
        "narrowed" | "always" => Ok(s.to_string()),
        _ => Err(format!(
            "unknown scan gate `{s}`, expected narrowed or always"
        )),
    }
}

/// Runs the subcommand.
pub fn run(a: &Args) -> anyhow::Result<()> {
    let mut cfg = if a.quick {
        FusedExperimentConfig::quick(&a.data, &a.out, a.seed)
    } else {
        FusedExperimentConfig::full(&a.data, &a.out, a.seed)
    };
    if let Some(j) = a.particles {
        cfg.localizer.filter.particles = j;
    }
    if let Some(n) = a.max_steps {
        cfg.max_steps = Some(usize::try_from(n)?);
    }
    cfg.localizer.scan.model = a.scan_model;
    if let Some(e) = a.appearance_outlier {
        cfg.localizer.objects.appearance.outlier = e;
    }
    if let Some(b) = a.class_blend {
        cfg.localizer.objects.appearance.class_blend = b;
    }
    if a.scan_gate == "always" {
        cfg.localizer.scan.gate = objloc_fused::ScanGate::Always;
    }
    let out = run_experiment(&cfg, &super::progress::Bar::new())?;
    objloc_core::error::write_atomic(
        &a.out.join("runs.json"),
        serde_json::to_string_pretty(&out)?.as_bytes(),
    )?;
    if a.json {
        #[derive(serde::Serialize)]
        struct Table<'a> {
            rows: &'a [objloc_fused::Row],
            papers: &'a [objloc_fused::experiment::PaperFigure],
        }
        return super::print_json(&Table {
            rows: &out.rows,
            papers: &out.papers,
        });
    }
    print_table(&out, &cfg);
    Ok(())
}

fn print_table(out: &ExperimentOutput, cfg: &FusedExperimentConfig) {
    outln!(
        "fused experiment: Willow Garage rooms, {} real-mesh objects, {} path(s) × {} seed(s), {} particles",
        out.objects,
        cfg.paths.len(),
        cfg.seeds.len(),
        cfg.localizer.filter.particles
    );
    outln!(
        "{:<8} {:>5} {:>8} {:>7} {:>9} {:>9} {:>9} {:>9}",
        "mode",
        "runs",
        "success",
        "steps",
        "median m",
        "median °",
        "mean m",
        "mean °"
    );
    for r in &out.rows {
        let steps = r
            .median_steps_to_converge
            .map_or("-".to_string(), |s| format!("{s:.0}"));
        outln!(
            "{:<8} {:>5} {:>7.0}% {:>7} {:>9.3} {:>9.2} {:>9.3} {:>9.2}",
            format!("{:?}", r.mode).to_lowercase(),
            r.runs,
            100.0 * r.success_rate,
            steps,
            r.median_final_position_m,
            r.median_final_heading_deg,
            r.mean_final_position_m,
            r.mean_final_heading_deg
        );
    }
    for p in &out.papers {
        outln!("paper: {}", p.source);
    }
}
