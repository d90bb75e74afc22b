//! `objloc scanmatch-bench`: the hybrid-map paper's Table 4 protocol on pairs of real scans.

use objloc_scanmatch::benchmark::{
    Method, Row, Table4Config, run_table4_with, run_trials, scans_of,
};
use objloc_scanmatch::trials::load_trials;
use objloc_scanmatch::{CarmenOptions, read_carmen};
use std::path::{Path, PathBuf};

/// Scan-match consecutive pairs of a CARMEN log from perturbed starts (Table 4 of the
/// hybrid-map paper): success = error under 0.1 m and 2° against the corrected relative pose.
///
/// Example: `objloc scanmatch-bench --log fuzz/corpus/carmen/valid.clf --trials 20 --methods ssm-tuned,icp-p2p --seed 1 --json`
///
/// The paper's protocol runs on the shared real data (not in the repository):
/// `--log ../shared/data/laser/intel-corrected.log.gz --trials 500`.
#[derive(clap::Args)]
pub struct Args {
    /// CARMEN log (`.log` or `.log.gz`).
    #[arg(long)]
    pub log: PathBuf,
    /// Random consecutive pairs to draw.
    #[arg(long, default_value_t = 500)]
    pub trials: usize,
    /// Run the fixed trials of this CSV (e.g. ../shared/data/laser/table4-trials-k1.csv) instead.
    #[arg(long)]
    pub trials_csv: Option<PathBuf>,
    /// Largest start error: metres per axis, degrees.
    #[arg(long, default_value = "0.4,45", value_parser = parse_max_init)]
    pub max_init: (f64, f64),
    /// Comma-separated matchers: icp-p2p (alias icp), icp-p2l, correlative+icp, ssm, ssm+icp,
    /// ssm-tuned, ssm-tuned+icp, icp-p2p@reference.
    #[arg(long, default_value = "ssm,ssm-tuned,icp-p2p,icp-p2l,correlative+icp")]
    pub methods: String,
    /// Seed of the trials and of the matchers' samples.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Print the rows as JSON.
    #[arg(long)]
    pub json: bool,
}

fn parse_max_init(s: &str) -> Result<(f64, f64), String> {
    let parts: Vec<&str> = s.split(',').collect();
    let num = |v: &str| {
        v.trim()
            .parse::<f64>()
            .ok()
            .filter(|x| x.is_finite() && *x >= 0.0)
    };
    match parts.as_slice() {
        [a, b] => Ok((num(a).ok_or("bad metres")?, num(b).ok_or("bad degrees")?)),
        _ => Err(format!("`{s}` is not `metres,degrees`, e.g. 0.4,45")),
    }
}

/// Parses the method list.
pub fn parse_methods(s: &str) -> anyhow::Result<Vec<Method>> {
    s.split(',')
        .map(|n| {
            let n = if n.trim() == "icp" {
                "icp-p2p"
            } else {
                n.trim()
            };
            Method::from_name(n).ok_or_else(|| {
                let known: Vec<String> = Method::ALL.iter().map(Method::name).collect();
                anyhow::anyhow!("unknown method `{n}`, expected one of {}", known.join(", "))
            })
        })
        .collect()
}

/// The name the trials CSV uses for a log file.
fn log_name(path: &Path) -> String {
    let file = path
        .file_name()
        .map(|f| f.to_string_lossy().to_lowercase())
        .unwrap_or_default();
    if file.contains("intel") {
        "intel".into()
    } else if file.contains("freiburg-079") || file.contains("fr079") {
        "fr079".into()
    } else {
        file.split('.').next().unwrap_or("log").to_string()
    }
}

/// Runs the subcommand.
pub fn run(a: &Args) -> anyhow::Result<()> {
    let methods = parse_methods(&a.methods)?;
    let log = read_carmen(&a.log, &CarmenOptions::default())?;
    let (scans, poses) = scans_of(&log);
    if scans.len() < 2 {
        let problem = format!(
            "has {} laser scans, expected a CARMEN log with FLASER lines",
            scans.len()
        );
        return Err(objloc_core::FormatError::file(&a.log, problem).into());
    }
    let name = log_name(&a.log);
    let bar = super::progress::Bar::new();
    let rows: Vec<Row> = match &a.trials_csv {
        Some(csv) => {
            let trials: Vec<_> = load_trials(csv)?
                .into_iter()
                .filter(|t| t.log == name)
                .collect();
            if trials.is_empty() {
                anyhow::bail!("{}: no trials for log `{name}`", csv.display());
            }
            run_trials(&name, &scans, &trials, &methods, a.seed, &bar)
        }
        None => {
            let cfg = Table4Config {
                trials: a.trials,
                max_init_xy_m: a.max_init.0,
                max_init_theta_deg: a.max_init.1,
                methods,
                seed: a.seed,
                ..Table4Config::default()
            };
            run_table4_with(&name, &scans, &poses, &cfg, &bar)
        }
    };
    drop(bar);
    if a.json {
        return super::print_json(&rows);
    }
    for r in &rows {
        outln!("{r}");
    }
    Ok(())
}
