//! `objloc experiment carmen-global`: global localization on real CARMEN logs (issue #18,
//! item 6), windows of scans from a uniform start, tuning and held-out windows apart.

use objloc_eval::carmen_global::{
    CarmenGlobalConfig, CarmenGlobalResult, Source, WindowSummary, run_carmen_global,
};
use objloc_localizer::config::ScanModel;
use std::path::PathBuf;

/// Options of `experiment carmen-global`.
#[derive(clap::Args)]
pub struct Args {
    /// The logs, comma-separated: `intel`, `fr079` (the shared data's corrected logs) or paths.
    #[arg(long, default_value = "intel,fr079", value_delimiter = ',')]
    pub log: Vec<String>,
    /// Windows per log, starting at evenly spaced scans; even-numbered ones are the tuning set,
    /// odd-numbered ones are held out.
    #[arg(long, default_value_t = 10)]
    pub windows: usize,
    /// Scans per window.
    #[arg(long, default_value_t = 60)]
    pub window_scans: usize,
    /// Particles.
    #[arg(long, default_value_t = 2000, value_parser = super::particle_count())]
    pub particles: usize,
    /// The scan models, comma-separated: likelihood-field, beam.
    #[arg(long, default_value = "likelihood-field,beam", value_delimiter = ',', value_parser = parse_model)]
    pub model: Vec<ScanModel>,
    /// Four windows per log instead of ten.
    #[arg(long)]
    pub quick: bool,
    /// Seed of window w is seed + w.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// The localizer configuration to run instead of the `scan` preset (a TOML file, `objloc
    /// config show --preset scan`); `--particles`, `--model` and the overrides below still
    /// apply on top of it.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Override the scan model's σ_hit (metres).
    #[arg(long)]
    pub sigma_hit: Option<f64>,
    /// Override the scan model's maximum range (metres).
    #[arg(long)]
    pub scan_range: Option<f64>,
    /// Override the beams weighed per scan.
    #[arg(long)]
    pub beams: Option<usize>,
    /// Write each window to a ROS 2 MCAP with the bag writer and localize it through the bag
    /// reader and driver (the same estimates as without, bit for bit).
    #[arg(long)]
    pub through_bag: bool,
    /// Print the results (every window included) as JSON.
    #[arg(long)]
    pub json: bool,
}

fn parse_model(s: &str) -> Result<ScanModel, String> {
    match s {
        "likelihood-field" | "field" => Ok(ScanModel::LikelihoodField),
        "beam" => Ok(ScanModel::Beam),
        _ => Err(format!(
            "unknown scan model `{s}`, expected likelihood-field or beam"
        )),
    }
}

/// The shared data's log for a short name, or the path itself.
fn log_path(name: &str) -> PathBuf {
    let shared = PathBuf::from("../shared/data/laser");
    match name {
        "intel" => shared.join("intel-corrected.log.gz"),
        "fr079" => shared.join("freiburg-079-corrected.log.gz"),
        p => PathBuf::from(p),
    }
}

/// Runs the experiment and prints its tables.
pub fn run(a: &Args) -> anyhow::Result<()> {
    let mut results: Vec<CarmenGlobalResult> = Vec::new();
    for name in &a.log {
        let path = log_path(name);
        if !path.exists() {
            anyhow::bail!(
                "{}: no such log (the shared data's `intel` and `fr079` are read from ../shared/data/laser)",
                path.display()
            );
        }
        // The map is the log's own, ray-cast from its corrected poses (`objloc map from-carmen`).
        let (log, grid) = super::map::carmen_map(&path, 0.05, 30.0)?;
        for &model in &a.model {
            let mut cfg = CarmenGlobalConfig::new(a.particles, model, a.seed);
            if let Some(p) = &a.config {
                let mut lc = objloc_localizer::LocalizerConfig::load(p)?;
                lc.filter.particles = a.particles;
                lc.scan.model = model;
                cfg.localizer = lc;
            }
            cfg.windows = if a.quick { 4 } else { a.windows };
            cfg.window_scans = a.window_scans;
            if a.through_bag {
                cfg.source = Source::Bag;
            }
            let scan = &mut cfg.localizer.scan;
            if let Some(v) = a.sigma_hit {
                (scan.likelihood_field.sigma_hit, scan.beam.sigma_hit) = (v, v);
            }
            if let Some(v) = a.scan_range {
                (scan.likelihood_field.max_range, scan.beam.max_range) = (v, v);
            }
            if let Some(v) = a.beams {
                (scan.likelihood_field.beams, scan.beam.beams) = (v, v);
            }
            let bar = super::progress::bar(cfg.windows, &format!("{name} {model:?}"));
            let r = run_carmen_global(name, &log, &grid, &cfg, |_, _| bar.inc(1))?;
            bar.finish_and_clear();
            results.push(r);
        }
    }
    if a.json {
        return super::print_json(&results);
    }
    outln!(
        "| log | model | source | windows | success | median scans to converge | median error after (m / °) |"
    );
    outln!("|---|---|---|---|---|---|---|");
    for r in &results {
        for (set, s) in [("tuning", &r.tuning), ("held out", &r.held_out)] {
            outln!("{}", row(r, set, s));
        }
    }
    Ok(())
}

fn row(r: &CarmenGlobalResult, set: &str, s: &WindowSummary) -> String {
    let f = |v: Option<f64>, p: usize| v.map_or("-".to_string(), |v| format!("{v:.p$}"));
    format!(
        "| {} | {} | {} | {} {} | {:.0} % | {} | {} / {} |",
        r.log,
        r.model,
        match r.source {
            Source::Log => "log",
            Source::Bag => "MCAP",
        },
        s.windows,
        set,
        100.0 * s.success_rate,
        f(s.median_scans_to_converge, 1),
        f(s.median_error_after_m, 3),
        f(s.median_heading_error_after_deg, 2)
    )
}
