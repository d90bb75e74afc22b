//! `objloc report`: one self-contained HTML page (`index.html`, figures embedded, and also
//! written beside it as PNG) of a localization run or of an experiment's output directory.

use objloc_core::Se2;
use objloc_core::dataset::Dataset;
use objloc_core::occupancy_grid::OccupancyGrid;
use objloc_core::tum::read_tum;
use objloc_eval::figures::{
    AnimationFrame, MapView, Series, TimelineStep, belief_panel, error_per_step,
    particle_animation, timeline, trajectory_map,
};
use objloc_eval::html_report::{Figure, Report, Section, Table};
use objloc_eval::particle_file::{read_particles, snapshot_files};
use objloc_eval::run_steps::{StepRecord, read_steps, steps_path};
use objloc_eval::{SuccessBounds, trajectory_errors};
use std::path::{Path, PathBuf};

/// Write an HTML report of a localization run or of an experiment's output directory.
///
/// A run's report shows the map with both trajectories, the timeline (errors, failure flag,
/// particles injected, hypotheses per step, from the `est.steps.jsonl` that `localize` writes
/// beside `est.tum`), and with `--particles` the belief at up to four snapshot steps and an
/// animation of the particle cloud (`animation.png`, an animated PNG).
///
/// Example: `objloc report --dataset crates/objloc/tests/data/tiny-dataset --est est.tum --out report/`
/// (`est.tum`: `objloc localize`'s example; add `--particles DIR` of `localize --particles-ply DIR`)
///
/// Example: `objloc report --experiment results/glsor3d --out report-glsor3d/` (the output of
/// `objloc experiment glsor3d`'s example)
///
/// Example: `objloc report --recording carmen-est.tum --truth carmen-gt.tum --grid map.yaml --out report-carmen/`
/// (the files of `objloc localize --carmen`'s example)
#[derive(clap::Args)]
#[command(group(clap::ArgGroup::new("input").required(true).args(["dataset", "experiment", "recording"])))]
pub struct Args {
    /// The dataset that was localized (map, ground truth); use with --est.
    #[arg(long, requires = "est")]
    pub dataset: Option<PathBuf>,
    /// The estimated trajectory (TUM) of `objloc localize`.
    #[arg(long)]
    pub est: Option<PathBuf>,
    /// A run of `objloc localize --bag` or `--carmen` (no dataset): this is its `--out`
    /// trajectory, drawn over `--grid`, with `--truth` when there is one.
    #[arg(long, requires = "grid", conflicts_with_all = ["dataset", "est", "particles", "models"])]
    pub recording: Option<PathBuf>,
    /// Ground truth of a --recording (TUM), e.g. `localize --carmen … --gt-out gt.tum`.
    #[arg(long, requires = "recording")]
    pub truth: Option<PathBuf>,
    /// Directory of particle snapshots (`particles_stepNNNN.ply`, from `localize --particles-ply`).
    #[arg(long, requires = "dataset")]
    pub particles: Option<PathBuf>,
    /// Object-model library (as for `objloc localize --models`): adds the recognition panels,
    /// the class and view-angle posteriors of every described observation against the truth.
    #[arg(long, requires = "dataset")]
    pub models: Option<PathBuf>,
    /// Occupancy grid (ROS map_server YAML) whose occupied cells are drawn as walls.
    #[arg(long)]
    pub grid: Option<PathBuf>,
    /// An experiment's output directory: every PNG and JSON in it (and its subdirectories).
    #[arg(long, conflicts_with_all = ["dataset", "est", "particles", "grid", "models"])]
    pub experiment: Option<PathBuf>,
    /// Output directory; `index.html` is written there.
    #[arg(long)]
    pub out: PathBuf,
}

/// Runs the subcommand.
pub fn run(a: &Args) -> anyhow::Result<()> {
    let report = match (&a.dataset, &a.est, &a.experiment) {
        _ if a.recording.is_some() => {
            let (Some(est), Some(grid)) = (&a.recording, &a.grid) else {
                anyhow::bail!("--recording needs --grid");
            };
            recording_report(est, grid, a.truth.as_deref(), &a.out)?
        }
        (Some(ds), Some(est), _) => {
            run_report(ds, est, a.particles.as_deref(), a.grid.as_deref(), &a.out).and_then(
                |mut r| {
                    if let Some(m) = &a.models {
                        r.sections.push(recognition_section(ds, m, &a.out)?);
                    }
                    Ok(r)
                },
            )?
        }
        (_, _, Some(dir)) => experiment_report(dir)?,
        _ => anyhow::bail!("give --dataset and --est, --recording and --grid, or --experiment"),
    };
    let page = report.write(&a.out)?;
    super::progress::note(format_args!("wrote {}", page.display()));
    Ok(())
}

/// The report of one localization run: errors, the map with both trajectories, the timeline
/// (or the error per step without a step file), and the belief at the particle snapshots
/// found in `particles` with an animation of them.
fn run_report(
    dataset: &Path,
    est: &Path,
    particles: Option<&Path>,
    grid: Option<&Path>,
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
    let bounds = SuccessBounds::default();
    let e = trajectory_errors(&truth, &estimate, 0.01, bounds)?;
    let steps_file = steps_path(est);
    let steps = if steps_file.is_file() {
        Some(read_steps(&steps_file)?)
    } else {
        None
    };
    std::fs::create_dir_all(out)?;
    let mut view = MapView::with_meshes(&ds.map, &mut objloc_render::ClassMeshes::builtin())?;
    if let Some(g) = grid {
        view = view.with_grid(&OccupancyGrid::load(g)?);
    }
    let gt: Vec<Se2> = truth.iter().map(|p| p.pose).collect();
    let es: Vec<Se2> = estimate.iter().map(|p| p.pose).collect();
    let f_map = out.join("trajectories.png");
    trajectory_map(&f_map, &ds.meta.name, &view, &gt, &es)?;
    let summary = error_table(&e, bounds);
    let mut sections = vec![
        Section {
            heading: "Errors".into(),
            tables: vec![summary],
            ..Section::default()
        },
        Section {
            heading: "Map and trajectories".into(),
            paragraphs: vec![format!(
                "{} objects, drawn as their footprints turned by their heading; ground truth in \
                 green, estimate in red, with heading arrows at the start, the end and along \
                 the way.",
                ds.map.objects.len()
            )],
            figures: vec![Figure::from_file(&f_map, "ground truth and estimate")?],
            ..Section::default()
        },
    ];
    match &steps {
        Some(steps) => sections.push(timeline_section(steps, Some(&e), bounds, out)?),
        None => {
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
            sections.push(Section {
                heading: "Error per step".into(),
                paragraphs: vec![format!(
                    "{} not found, so no timeline of health and hypotheses (objloc localize \
                     writes it beside its --out).",
                    steps_file.display()
                )],
                figures: vec![Figure::from_file(
                    &f_err,
                    "position and heading error per step",
                )?],
                ..Section::default()
            });
        }
    }
    if let Some(dir) = particles {
        let no_steps = Vec::new();
        let steps = steps.as_ref().unwrap_or(&no_steps);
        sections.extend(particle_sections(dir, &ds, &view, steps, &gt, &es, out)?);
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

/// The report of a robot recording's run (`localize --bag` / `--carmen`): the grid with the
/// estimate (and the truth when given), the errors when there is a truth, and the timeline
/// from the step file beside the trajectory.
fn recording_report(
    est: &Path,
    grid: &Path,
    truth: Option<&Path>,
    out: &Path,
) -> anyhow::Result<Report> {
    let estimate = read_tum(est)?;
    let truth = truth.map(read_tum).transpose()?;
    let grid_map = OccupancyGrid::load(grid)?;
    let bounds = SuccessBounds::default();
    let errors = truth
        .as_ref()
        .map(|t| trajectory_errors(t, &estimate, 0.01, bounds))
        .transpose()?;
    let steps_file = steps_path(est);
    if !steps_file.is_file() {
        anyhow::bail!(
            "{}: no step file beside the trajectory (objloc localize writes it beside --out)",
            steps_file.display()
        );
    }
    let steps = read_steps(&steps_file)?;
    std::fs::create_dir_all(out)?;
    let view = MapView::new(&objloc_core::object_map::ObjectMap::over_grid(&grid_map))
        .with_grid(&grid_map);
    let gt: Vec<Se2> = truth.iter().flatten().map(|p| p.pose).collect();
    let es: Vec<Se2> = estimate.iter().map(|p| p.pose).collect();
    let name = format!(
        "{} over {}",
        est.file_name()
            .map_or_else(|| "run".into(), |s| s.to_string_lossy().to_string()),
        grid.file_name()
            .map_or_else(|| "the grid".into(), |s| s.to_string_lossy().to_string())
    );
    let f_map = out.join("trajectories.png");
    trajectory_map(&f_map, &name, &view, &gt, &es)?;
    let mut sections = Vec::new();
    if let Some(e) = &errors {
        sections.push(Section {
            heading: "Errors".into(),
            tables: vec![error_table(e, bounds)],
            ..Section::default()
        });
    }
    sections.push(Section {
        heading: "Map and trajectories".into(),
        paragraphs: vec![format!(
            "the occupancy grid {}; estimate in red{}",
            grid.display(),
            if errors.is_some() {
                ", reference poses in green"
            } else {
                " (no reference poses given)"
            }
        )],
        figures: vec![Figure::from_file(&f_map, "the estimate over the grid")?],
        ..Section::default()
    });
    sections.push(timeline_section(&steps, errors.as_ref(), bounds, out)?);
    Ok(Report {
        title: format!("objloc localization report: {name}"),
        intro: vec![
            format!("estimate {}", est.display()),
            format!("grid {}", grid.display()),
        ],
        sections,
    })
}

/// The errors of a run against its ground truth as a table.
fn error_table(e: &objloc_eval::TrajectoryErrors, bounds: SuccessBounds) -> Table {
    let converged = e
        .steps_to_converge
        .map_or("never".to_string(), |s| format!("step {s}"));
    Table {
        caption: format!(
            "errors against ground truth (success: within {} m and {}°)",
            bounds.position_m, bounds.heading_deg
        ),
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
    }
}

/// The timeline of a run: the step file's health, injections and hypotheses, with the errors
/// of the steps whose stamp matches one of the ground truth's.
fn timeline_section(
    steps: &[StepRecord],
    e: Option<&objloc_eval::TrajectoryErrors>,
    bounds: SuccessBounds,
    out: &Path,
) -> anyhow::Result<Section> {
    let error_at =
        |stamp: f64| e.and_then(|e| e.per_step.iter().find(|s| (s.stamp - stamp).abs() <= 0.01));
    let rows: Vec<TimelineStep> = steps
        .iter()
        .map(|s| {
            let err = error_at(s.stamp);
            TimelineStep {
                position_m: err.map(|x| x.position_m),
                heading_deg: err.map(|x| x.heading_deg),
                failure: s.failure,
                injected: s.injected,
                hypotheses: s.hypotheses.len(),
            }
        })
        .collect();
    let f = out.join("timeline.png");
    timeline(
        &f,
        "the run, step by step",
        &rows,
        (bounds.position_m, bounds.heading_deg),
    )?;
    let flagged = rows.iter().filter(|r| r.failure).count();
    let injected: usize = rows.iter().map(|r| r.injected).sum();
    Ok(Section {
        heading: "Timeline".into(),
        paragraphs: vec![format!(
            "{} steps; the failure flag was raised at {flagged}, recovery injected {injected} \
             particles in all. Red bands: steps the localizer itself did not trust.",
            rows.len()
        )],
        figures: vec![Figure::from_file(
            &f,
            "position and heading error, failure flag, particles injected, hypotheses per step",
        )?],
        ..Section::default()
    })
}

/// Largest number of observations in the recognition panels (the first ones of the run).
const RECOGNITION_COLUMNS: usize = 150;

/// The recognition panels: each described observation's class posterior over the map's
/// classes (uniform prior, Eq. 7 summed over the views) and its true class's view-angle
/// posterior, from the model library as it is (no blur, blend or outlier mixing).
fn recognition_section(dataset: &Path, models: &Path, out: &Path) -> anyhow::Result<Section> {
    use objloc_eval::figures::{RecognitionColumn, recognition_panels};
    use objloc_perception::appearance::{Calibration, class_models, frame_appearance_banded};
    use objloc_pf::{Appearance, UpdateModel};
    let ds = Dataset::load(dataset)?;
    let lib = super::localize::load_models(models)?;
    let mut classes: Vec<String> = ds.map.objects.iter().map(|o| o.class.clone()).collect();
    classes.sort();
    classes.dedup();
    let index = class_models(&lib.bands()[0].library, &classes)?;
    let softmax = |logs: &[f64]| {
        let top = logs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let e: Vec<f64> = logs.iter().map(|l| (l - top).exp()).collect();
        let sum: f64 = e.iter().sum();
        e.into_iter().map(|v| v / sum).collect::<Vec<f64>>()
    };
    let mut columns = Vec::new();
    'frames: for frame in &ds.frames {
        let app = frame_appearance_banded(
            &lib,
            &index,
            &frame.objects,
            UpdateModel::Glsor3d,
            &Calibration::default(),
        )?;
        let Appearance::View {
            classes: c,
            bins,
            log_p,
        } = app
        else {
            continue;
        };
        for (n, o) in frame.objects.iter().enumerate() {
            if o.descriptor.is_none() {
                continue;
            }
            let row = &log_p[n * c * bins..(n + 1) * c * bins];
            // p(c | d) ∝ Σ_v p(d | c, v): a log-sum-exp per class.
            let per_class: Vec<f64> = (0..c)
                .map(|k| {
                    let r = &row[k * bins..(k + 1) * bins];
                    let top = r.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                    top + r.iter().map(|l| (l - top).exp()).sum::<f64>().ln()
                })
                .collect();
            let truth = o.truth.as_ref();
            let true_class = truth
                .and_then(|t| t.object_id)
                .and_then(|id| ds.map.objects.iter().find(|m| m.id == id))
                .and_then(|m| classes.iter().position(|k| *k == m.class));
            columns.push(RecognitionColumn {
                class_posterior: softmax(&per_class),
                true_class,
                view_posterior: true_class
                    .map(|k| softmax(&row[k * bins..(k + 1) * bins]))
                    .unwrap_or_default(),
                true_view: truth.and_then(|t| t.view_angle),
            });
            if columns.len() == RECOGNITION_COLUMNS {
                break 'frames;
            }
        }
    }
    if columns.is_empty() {
        anyhow::bail!(
            "{}: no observation has a descriptor, so there is nothing to recognize (a \
             `simulate --frames` dataset holds depth images, which only `localize` describes; \
             `simulate --depth-camera` without --frames writes described observations)",
            dataset.display()
        );
    }
    let with_truth: Vec<&RecognitionColumn> =
        columns.iter().filter(|c| c.true_class.is_some()).collect();
    let right = with_truth
        .iter()
        .filter(|c| {
            let best = c
                .class_posterior
                .iter()
                .enumerate()
                .max_by(|a, b| a.1.total_cmp(b.1))
                .map(|(k, _)| k);
            best == c.true_class
        })
        .count();
    let f = out.join("recognition.png");
    recognition_panels(&f, "recognition per observation", &classes, &columns)?;
    Ok(Section {
        heading: "Recognition".into(),
        paragraphs: vec![format!(
            "The first {} described observations; the most probable class is the true one for \
             {right} of the {} that came from a map object.",
            columns.len(),
            with_truth.len()
        )],
        figures: vec![Figure::from_file(
            &f,
            "class posterior and view-angle posterior of the true class, per observation",
        )?],
        ..Section::default()
    })
}

/// Largest number of belief panels; the snapshots are picked evenly over the run.
const BELIEF_PANELS: usize = 4;
/// Largest number of animation frames.
const ANIMATION_FRAMES: usize = 60;

/// `k` indices spread evenly over `0..n`, first and last included.
fn spread(n: usize, k: usize) -> Vec<usize> {
    if n <= k {
        return (0..n).collect();
    }
    let mut v: Vec<usize> = (0..k).map(|i| i * (n - 1) / (k - 1).max(1)).collect();
    v.dedup();
    v
}

/// The belief panels at up to [`BELIEF_PANELS`] of the `particles_stepNNNN.ply` in `dir`, and
/// an animation of all of them (up to [`ANIMATION_FRAMES`]) when there are three or more.
fn particle_sections(
    dir: &Path,
    ds: &Dataset,
    view: &MapView,
    steps: &[StepRecord],
    truth: &[Se2],
    estimate: &[Se2],
    out: &Path,
) -> anyhow::Result<Vec<Section>> {
    let files = snapshot_files(dir)?;
    if files.is_empty() {
        anyhow::bail!(
            "{}: no particles_stepNNNN.ply files (write them with `objloc localize --particles-ply DIR`)",
            dir.display()
        );
    }
    let hypotheses = |step: usize| {
        steps
            .iter()
            .find(|s| s.step == step)
            .map(|s| s.hypotheses.clone())
            .unwrap_or_default()
    };
    let mut figures = Vec::new();
    for &k in &spread(files.len(), BELIEF_PANELS) {
        let (step, path) = &files[k];
        let p = read_particles(path)?;
        let png = out.join(format!("belief_{step}.png"));
        let hyps = hypotheses(*step);
        let title = format!(
            "step {step}: {} particles, {} hypothesis(es)",
            p.len(),
            hyps.len()
        );
        belief_panel(
            &png,
            &title,
            view,
            &p,
            &hyps,
            truth.get(*step).copied(),
            estimate.get(*step).copied(),
        )?;
        figures.push(Figure::from_file(&png, title)?);
    }
    let mut sections = vec![Section {
        heading: "Belief".into(),
        paragraphs: vec![
            "Particles coloured by weight × J (1 = the uniform weight; after resampling every \
             weight is uniform), hypotheses as 2σ ellipses of their position covariance \
             labelled with their weight, the truth in green and the estimate in red. A panel \
             zooms to where the weight is once it is concentrated; the inset then shows the \
             whole map and the zoomed window."
                .into(),
        ],
        figures,
        ..Section::default()
    }];
    if files.len() >= 3 {
        let frames = spread(files.len(), ANIMATION_FRAMES)
            .into_iter()
            .map(|k| {
                let (step, path) = &files[k];
                Ok(AnimationFrame {
                    step: *step,
                    particles: read_particles(path)?,
                    truth: truth.get(*step).copied(),
                    estimate: estimate.get(*step).copied(),
                })
            })
            .collect::<anyhow::Result<Vec<_>>>()?;
        let png = out.join("animation.png");
        particle_animation(&png, &ds.meta.name, view, &frames, truth, 250)?;
        sections.push(Section {
            heading: "Animation".into(),
            paragraphs: vec![format!(
                "The particle cloud at {} snapshots (animation.png, an animated PNG beside \
                 this page).",
                frames.len()
            )],
            figures: vec![Figure::from_file(&png, "the particle cloud over the run")?],
            ..Section::default()
        });
    }
    Ok(sections)
}

/// Every experiment result under `dir` set against the papers (their printed numbers beside
/// objloc's, with objloc's drawing of each figure), then every JSON file as tables and every
/// other PNG as a figure.
fn experiment_report(dir: &Path) -> anyhow::Result<Report> {
    let mut files = Vec::new();
    collect_files(dir, 0, &mut files)?;
    files.sort();
    let mut sections = Vec::new();
    let mut comparisons = Vec::new();
    let mut tables = Vec::new();
    for f in files
        .iter()
        .filter(|f| f.extension().is_some_and(|e| e == "json"))
    {
        let text = objloc_core::error::read_text_limited(f, 256 << 20)?;
        let value: serde_json::Value = serde_json::from_str(&text)
            .map_err(|e| objloc_core::FormatError::file(f, format!("not JSON: {e}")))?;
        let name = relative(dir, f);
        let folder = f.parent().unwrap_or(dir);
        if let Some(c) = objloc_eval::paper_comparison::comparison(folder, &name, &value)? {
            comparisons.push(c);
        }
        tables.extend(json_tables(&name, &value));
    }
    // A figure shown beside the paper's numbers is not repeated below.
    let compared: Vec<Vec<u8>> = comparisons
        .iter()
        .flat_map(|c| &c.groups)
        .filter_map(|g| g.figure.as_ref().map(|f| f.png.clone()))
        .collect();
    if !comparisons.is_empty() {
        sections.push(Section {
            heading: "The papers beside objloc".into(),
            paragraphs: vec![
                "Paper numbers are those printed in the papers' text (GLSOR-3D Tables I and \
                 II; Park et al. 2009 Table 1, 3, 5, Fig. 20b and 26b); objloc's are measured \
                 by the experiment whose JSON file is named in each caption. objloc's runs are \
                 simulations, the papers' are real robots."
                    .into(),
            ],
            comparisons,
            ..Section::default()
        });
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
        .filter(|f| f.as_ref().map_or(true, |f| !compared.contains(&f.png)))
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
