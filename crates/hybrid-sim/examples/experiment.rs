//! Runs the hybrid-map experiment of Sec. 5 and prints its summary as JSON.
//!
//! `cargo run --release -p objloc-hybrid --example experiment -- home [dynamic] [quick] [paper|tuned|fast] [n=<positions>] [trials]`
//!
//! The figures (Fig. 13, 16, 20) are `objloc experiment hybrid --out DIR`'s.

use objloc_hybrid::localize::SsmPreset;
use objloc_hybrid_sim::environments::Environment;
use objloc_hybrid_sim::experiment::{HybridExperimentConfig, run_experiment};

fn main() -> Result<(), objloc_localizer::LocalizerError> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let has = |s: &str| args.iter().any(|a| a == s);
    let env = if has("office") {
        Environment::Office
    } else {
        Environment::Home
    };
    let mut cfg = HybridExperimentConfig::new(env, has("dynamic"), has("quick"), 1);
    cfg.ssm = if has("paper") {
        SsmPreset::Paper
    } else if has("fast") {
        SsmPreset::Fast
    } else {
        SsmPreset::Tuned
    };
    if let Some(n) = args.iter().find_map(|a| a.strip_prefix("n=")) {
        cfg.positions = n.parse().expect("n=<positions>");
    }
    if let Some(x) = args.iter().find_map(|a| a.strip_prefix("share=")) {
        cfg.min_inlier_share = x.parse().expect("share=<fraction>");
    }
    let t = std::time::Instant::now();
    let (mut result, _) = run_experiment(&cfg, &objloc_core::progress::Silent)?;
    let per_trial = std::mem::take(&mut result.per_trial);
    println!(
        "{}",
        serde_json::to_string_pretty(&result).expect("serializable")
    );
    if has("trials") {
        for r in &per_trial {
            println!("{}", serde_json::to_string(r).expect("serializable"));
        }
    }
    eprintln!("total {:.1} s", t.elapsed().as_secs_f64());
    Ok(())
}
