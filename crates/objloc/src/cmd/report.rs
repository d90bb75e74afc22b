//! `objloc report`: one self-contained HTML page (`index.html`, figures embedded, and also
//! written beside it as PNG) of a localization run or of an experiment's output directory.

use objloc_core::Se2;
use objloc_core::dataset::Dataset;
use objloc_core::tum::read_tum;
use objloc_eval::figures::{Series, error_per_step, particle_snapshot, trajectory_map};
use objloc_eval::html_report::{Figure, Report, Section, Table};
use objloc_eval::{SuccessBounds, trajectory_errors};
use std::path::{Path, PathBuf};

/// Write an HTML report of a localization run or of an experiment's output directory.
///
/// Example: `objloc report --dataset crates/objloc/tests/data/tiny-dataset --est est.tum --out report/`
/// (`est.tum`: `objloc localize`'s example; add `--particles DIR` of `localize --particles-ply DIR`)
///
/// Example: `objloc report --experiment results/glsor3d --out report-glsor3d/` (the output of
/// `objloc experiment glsor3d`'s example)
#[derive(clap::Args)]
#[command(group(clap::ArgGroup::new("input").required(true).args(["dataset", "experiment"])))]
pub struct Args {
    /// The dataset that was localized (map, ground truth); use with --est.
    #[arg(long, requires = "est")]
    pub dataset: Option<PathBuf>,
    /// The estimated trajectory (TUM) of `objloc localize`.
    #[arg(long)]
    pub est: Option<PathBuf>,
    /// Directory of particle snapshots (`particles_stepNNNN.ply`, from `localize --particles-ply`).
    #[arg(long, requires = "dataset")]
    pub particles: Option<PathBuf>,
    /// An experiment's output directory: every PNG and JSON in it (and its subdirectories).
    #[arg(long, conflicts_with_all = ["dataset", "est", "particles"])]
    pub experiment: Option<PathBuf>,
    /// Output directory; `index.html` is written there.
    #[arg(long)]
    pub out: PathBuf,
}

/// Runs the subcommand.
pub fn run(a: &Args) -> anyhow::Result<()> {
    let report = match (&a.dataset, &a.est, &a.experiment) {
        (Some(ds), Some(est), _) => run_report(ds, est, a.particles.as_deref(), &a.out)?,
        (_, _, Some(dir)) => experiment_report(dir)?,
        _ => anyhow::bail!("give --dataset and --est, or --experiment"),
    };
    let page = report.write(&a.out)?;
    super::progress::note(format_args!("wrote {}", page.display()));
    Ok(())
}

/// The report of one localization run: errors, the map with both trajectories, error per
/// step, and the particle snapshots found in `particles`.
fn run_report(
    dataset: &Path,
    est: &Path,
    particles: Option<&Path>,
    out: &Path,
) -> anyhow::Result<Report> {
    let ds = Dataset::load(dataset)?;
    let estimate = read_tum(est)?;
    let truth = ds.ground_truth.clone().ok_or_else(|| {
        anyhow::anyhow!(
            "{}: the dataset has no groundtruth.tum, so there is nothing to compare with",
            dataset.display()
        )
    })?;
    let e = trajectory_errors(&truth, &estimate, 0.01, SuccessBounds::default())?;
    std::fs::create_dir_all(out)?;
    let gt: Vec<Se2> = truth.iter().map(|p| p.pose).collect();
    let es: Vec<Se2> = estimate.iter().map(|p| p.pose).collect();
    let f_map = out.join("trajectories.png");
    trajectory_map(&f_map, &ds.meta.name, &ds.map, &gt, &es)?;
    let f_err = out.join("error.png");
    let series = |f: fn(&objloc_eval::trajectory_error::StepError) -> f64| {
        vec![Series {
            name: "estimate".into(),
            values: e.per_step.iter().map(f).collect(),
        }]
    };
    error_per_step(
        &f_err,
        "error per step",
        &series(|s| s.position_m),
        &series(|s| s.heading_deg),
    )?;
    let converged = e
        .steps_to_converge
        .map_or("never".to_string(), |s| format!("step {s}"));
    let summary = Table {
        caption: "errors against ground truth (success: within 0.3 m and 10°)".into(),
        header: vec!["measure".into(), "value".into()],
        rows: [
            ("matched steps", e.steps.to_string()),
            (
                "final position error",
                format!("{:.3} m", e.final_position_error_m),
            ),
            (
                "final heading error",
                format!("{:.2}°", e.final_heading_error_deg),
            ),
            ("RMSE position", format!("{:.3} m", e.rmse_position_m)),
            ("RMSE heading", format!("{:.2}°", e.rmse_heading_deg)),
            ("converged from", converged),
        ]
        .into_iter()
        .map(|(k, v)| vec![k.to_string(), v])
        .collect(),
    };
    let mut sections = vec![
        Section {
            heading: "Errors".into(),
            tables: vec![summary],
            ..Section::default()
        },
        Section {
            heading: "Map and trajectories".into(),
            paragraphs: vec![format!(
                "{} objects; ground truth in green, estimate in red (arrows at both ends).",
                ds.map.objects.len()
            )],
            figures: vec![Figure::from_file(&f_map, "ground truth and estimate")?],
            ..Section::default()
        },
        Section {
            heading: "Error per step".into(),
            figures: vec![Figure::from_file(
                &f_err,
                "position and heading error per step",
            )?],
            ..Section::default()
        },
    ];
    if let Some(dir) = particles {
        sections.push(particle_section(dir, &ds, &gt, &es, out)?);
    }
    Ok(Report {
        title: format!("objloc localization report: {}", ds.meta.name),
        intro: vec![
            format!("dataset {}", dataset.display()),
            format!("estimate {}", est.display()),
        ],
        sections,
    })
}

/// One figure per `particles_stepNNNN.ply` in `dir`, drawn with the truth and the estimate
/// of that step.
fn particle_section(
    dir: &Path,
    ds: &Dataset,
    truth: &[Se2],
    estimate: &[Se2],
    out: &Path,
) -> anyhow::Result<Section> {
    let mut files: Vec<(usize, PathBuf)> = std::fs::read_dir(dir)
        .map_err(|e| anyhow::anyhow!("{}: {e}", dir.display()))?
        .filter_map(Result::ok)
        .filter_map(|d| {
            let name = d.file_name().to_string_lossy().to_string();
            let step = name
                .strip_prefix("particles_step")?
                .strip_suffix(".ply")?
                .parse()
                .ok()?;
            Some((step, d.path()))
        })
        .collect();
    files.sort();
    if files.is_empty() {
        anyhow::bail!(
            "{}: no particles_stepNNNN.ply files (write them with `objloc localize --particles-ply DIR`)",
            dir.display()
        );
    }
    let mut figures = Vec::new();
    for (step, path) in files {
        let cloud = objloc_pvhk::cloud_io::read_ply_cloud(&path)?;
        let xy: Vec<[f64; 2]> = cloud.points.iter().map(|p| [p[0], p[1]]).collect();
        let png = out.join(format!("particles_{step}.png"));
        let title = format!("step {step}: {} particles", xy.len());
        particle_snapshot(
            &png,
            &title,
            &ds.map,
            &xy,
            truth.get(step).copied(),
            estimate.get(step).copied(),
        )?;
        figures.push(Figure::from_file(&png, title)?);
    }
    Ok(Section {
        heading: "Particles".into(),
        paragraphs: vec!["truth in green, estimate in red".into()],
        figures,
        ..Section::default()
    })
}

/// Every PNG under `dir` as a figure and every JSON file as tables.
fn experiment_report(dir: &Path) -> anyhow::Result<Report> {
    let mut files = Vec::new();
    collect_files(dir, 0, &mut files)?;
    files.sort();
    let mut sections = Vec::new();
    let mut tables = Vec::new();
    for f in files
        .iter()
        .filter(|f| f.extension().is_some_and(|e| e == "json"))
    {
        let text = objloc_core::error::read_text_limited(f, 256 << 20)?;
        let value: serde_json::Value = serde_json::from_str(&text)
            .map_err(|e| objloc_core::FormatError::file(f, format!("not JSON: {e}")))?;
        tables.extend(json_tables(&relative(dir, f), &value));
    }
    if !tables.is_empty() {
        sections.push(Section {
            heading: "Results".into(),
            tables,
            ..Section::default()
        });
    }
    let figures = files
        .iter()
        .filter(|f| f.extension().is_some_and(|e| e == "png"))
        .map(|f| Figure::from_file(f, caption(&relative(dir, f))))
        .collect::<Result<Vec<_>, _>>()?;
    if !figures.is_empty() {
        sections.push(Section {
            heading: "Figures".into(),
            figures,
            ..Section::default()
        });
    }
    if sections.is_empty() {
        anyhow::bail!(
            "{}: no PNG or JSON files (run an experiment with --out {} first)",
            dir.display(),
            dir.display()
        );
    }
    Ok(Report {
        title: format!("objloc experiment report: {}", dir.display()),
        intro: vec![format!("every figure and table under {}", dir.display())],
        sections,
    })
}

/// Files under `dir`, at most four levels deep, so a link loop cannot run forever.
fn collect_files(dir: &Path, depth: usize, out: &mut Vec<PathBuf>) -> anyhow::Result<()> {
    let entries = std::fs::read_dir(dir).map_err(|e| anyhow::anyhow!("{}: {e}", dir.display()))?;
    for entry in entries.filter_map(Result::ok) {
        let path = entry.path();
        if path.is_dir() {
            if depth < 4 {
                collect_files(&path, depth + 1, out)?;
            }
        } else {
            out.push(path);
        }
    }
    Ok(())
}

fn relative(dir: &Path, f: &Path) -> String {
    f.strip_prefix(dir).unwrap_or(f).display().to_string()
}

/// A caption from a figure's file name: the papers' figure numbers spelled out.
fn caption(name: &str) -> String {
    let known = [
        ("fig7_", "GLSOR-3D Fig. 7: "),
        ("fig13_", "Hybrid maps Fig. 13: "),
        ("fig16_", "Hybrid maps Fig. 16: "),
        ("fig20_", "Hybrid maps Fig. 20: "),
    ];
    let file = name.rsplit('/').next().unwrap_or(name);
    let stem = file.strip_suffix(".png").unwrap_or(file);
    for (prefix, label) in known {
        if let Some(rest) = stem.strip_prefix(prefix) {
            return format!("{label}{} ({name})", rest.replace('_', " "));
        }
    }
    format!("{} ({name})", stem.replace('_', " "))
}

/// Largest number of rows shown per table; the JSON file has them all.
const MAX_ROWS: usize = 200;

/// Tables from a JSON value: a list of flat objects is one table; an object gives a table of
/// its scalar fields plus one table per field that is a list of flat objects.
pub fn json_tables(name: &str, value: &serde_json::Value) -> Vec<Table> {
    use serde_json::Value;
    match value {
        Value::Array(items) => list_table(name, items).into_iter().collect(),
        Value::Object(map) => {
            let mut out = Vec::new();
            let scalars: Vec<Vec<String>> = map
                .iter()
                .filter_map(|(k, v)| scalar(v).map(|s| vec![k.clone(), s]))
                .collect();
            if !scalars.is_empty() {
                out.push(Table {
                    caption: name.to_string(),
                    header: vec!["field".into(), "value".into()],
                    rows: scalars,
                });
            }
            for (k, v) in map {
                if let Value::Array(items) = v {
                    out.extend(list_table(&format!("{name}: {k}"), items));
                }
            }
            out
        }
        _ => Vec::new(),
    }
}

fn list_table(caption: &str, items: &[serde_json::Value]) -> Option<Table> {
    let first = items.first()?.as_object()?;
    let header: Vec<String> = first
        .iter()
        .filter(|(_, v)| scalar(v).is_some())
        .map(|(k, _)| k.clone())
        .collect();
    if header.is_empty() {
        return None;
    }
    let rows = items
        .iter()
        .take(MAX_ROWS)
        .filter_map(serde_json::Value::as_object)
        .map(|o| {
            header
                .iter()
                .map(|k| o.get(k).and_then(scalar).unwrap_or_default())
                .collect()
        })
        .collect();
    let caption = if items.len() > MAX_ROWS {
        format!("{caption} (first {MAX_ROWS} of {})", items.len())
    } else {
        caption.to_string()
    };
    Some(Table {
        caption,
        header,
        rows,
    })
}

fn scalar(v: &serde_json::Value) -> Option<String> {
    use serde_json::Value;
    match v {
        Value::Null => Some("-".into()),
        Value::Bool(b) => Some(b.to_string()),
        Value::Number(n) => Some(match n.as_f64() {
            Some(x) if n.is_f64() => format!("{x:.4}")
                .trim_end_matches('0')
                .trim_end_matches('.')
                .to_string(),
            _ => n.to_string(),
        }),
        Value::String(s) => Some(s.clone()),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn json_becomes_tables() {
        let v: serde_json::Value = serde_json::from_str(
            r#"{"trials": 30, "success_rate": 0.96666, "rows": [{"method": "ssm", "ms": 1.5, "trace": [1, 2]}], "nested": {"a": 1}}"#,
        )
        .unwrap();
        let t = json_tables("r.json", &v);
        assert_eq!(t.len(), 2);
        assert_eq!(
            t[0].rows,
            vec![
                vec!["success_rate".to_string(), "0.9667".into()],
                vec!["trials".into(), "30".into()]
            ]
        );
        assert_eq!(t[1].header, vec!["method".to_string(), "ms".into()]);
        assert_eq!(t[1].rows, vec![vec!["ssm".to_string(), "1.5".into()]]);
        assert!(json_tables("x", &serde_json::json!(3)).is_empty());
    }

    #[test]
    fn captions_name_the_papers_figures() {
        assert_eq!(
            caption("home-static/fig13_alignment_map.png"),
            "Hybrid maps Fig. 13: alignment map (home-static/fig13_alignment_map.png)"
        );
        assert_eq!(
            caption("particles_all_step3.png"),
            "particles all step3 (particles_all_step3.png)"
        );
    }
}
