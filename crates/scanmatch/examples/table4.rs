//! The hybrid-map paper's Table 4 protocol on the real CARMEN logs.
//!
//! ```text
//! cargo run --release -p objloc-scanmatch --example table4 -- [--trials-csv FILE | --random N]
//!     [--data DIR] [--methods a,b,…] [--seed S] [--json]
//! ```
//! Default: the 400 fixed trials of `DIR/laser/table4-trials-k1.csv` (DIR = `../shared/data`
//! from the workspace root), every method, on both logs. `--random N` instead draws N random
//! consecutive pairs per log with starts within ±0.4 m / ±45°.

use objloc_scanmatch::benchmark::{Method, Row, Table4Config, run_table4, run_trials, scans_of};
use objloc_scanmatch::trials::load_trials;
use objloc_scanmatch::{CarmenOptions, read_carmen};
use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut data = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data");
    let (mut csv, mut random, mut methods, mut seed, mut json) =
        (None, None, Method::ALL.to_vec(), 1u64, false);
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut value = || args.next().ok_or(format!("{a} needs a value"));
        match a.as_str() {
            "--data" => data = PathBuf::from(value()?),
            "--trials-csv" => csv = Some(PathBuf::from(value()?)),
            "--random" => random = Some(value()?.parse::<usize>()?),
            "--seed" => seed = value()?.parse()?,
            "--methods" => {
                methods = value()?
                    .split(',')
                    .map(|n| Method::from_name(n).ok_or(format!("unknown method `{n}`")))
                    .collect::<Result<_, _>>()?
            }
            "--json" => json = true,
            _ => return Err(format!("unknown argument `{a}`").into()),
        }
    }
    let laser = data.join("laser");
    if !laser.is_dir() {
        println!("skipped: {} not present", laser.display());
        return Ok(());
    }
    let trials = match (random, csv.unwrap_or(laser.join("table4-trials-k1.csv"))) {
        (Some(_), _) => Vec::new(),
        (None, path) => load_trials(&path)?,
    };
    let mut rows: Vec<Row> = Vec::new();
    for (name, file) in [
        ("intel", "intel-corrected.log.gz"),
        ("fr079", "freiburg-079-corrected.log.gz"),
    ] {
        let log = read_carmen(&laser.join(file), &CarmenOptions::default())?;
        let (scans, poses) = scans_of(&log);
        let new = match random {
            Some(n) => run_table4(
                name,
                &scans,
                &poses,
                &Table4Config {
                    trials: n,
                    methods: methods.clone(),
                    seed,
                    ..Table4Config::default()
                },
            ),
            None => {
                let mine: Vec<_> = trials.iter().filter(|t| t.log == name).cloned().collect();
                run_trials(
                    name,
                    &scans,
                    &mine,
                    &methods,
                    seed,
                    &objloc_core::progress::Silent,
                )
            }
        };
        for r in &new {
            eprintln!("{r}");
        }
        rows.extend(new);
    }
    if json {
        println!("{}", serde_json::to_string_pretty(&rows)?);
    }
    Ok(())
}
