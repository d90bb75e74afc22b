//! Why does a frame favour one pose over another? For step `STEP` of a frames dataset, each
//! perceived view's log-likelihood alone (objects and walls, as the `Localizer` weighs it with
//! `CONFIG`) at the true pose and at the poses given, and the depth scan's.
//!
//! ```sh
//! cargo run -p objloc-localizer --example views_at_poses -- DATASET MODELS GRID CONFIG STEP x,y,θ [x,y,θ …]
//! ```

use objloc_core::Se2;
use objloc_core::dataset::Dataset;
use objloc_core::occupancy_grid::OccupancyGrid;
use objloc_localizer::scan_refinement::ScanMap;
use objloc_localizer::surface_offsets::library_footprints;
use objloc_localizer::{Localizer, LocalizerConfig, MapBundle};
use objloc_mesh::png16::read_depth_png;
use objloc_perception::appearance::{class_models, frame_appearance_banded};
use objloc_perception::frame_perception::frame_camera;
use objloc_pf::UpdateModel;
use objloc_pf::landmark_index::LandmarkIndex;
use objloc_pf::object_update::{Observed, update_weights_observed};
use objloc_pf::particles::Particles;
use objloc_pf::scan_distance_field::DistanceField;
use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let a: Vec<String> = std::env::args().skip(1).collect();
    if a.len() < 6 {
        return Err("usage: views_at_poses DATASET MODELS GRID CONFIG STEP x,y,θ …".into());
    }
    let dir = PathBuf::from(&a[0]);
    let lib = objloc_recognition::load_library(&PathBuf::from(&a[1]))?;
    let grid = OccupancyGrid::load(&PathBuf::from(&a[2]))?;
    let cfg = LocalizerConfig::from_toml(&std::fs::read_to_string(&a[3])?)?;
    let step: usize = a[4].parse()?;
    let (ds, frames) = Dataset::load_with_frames(&dir)?;
    let frames = frames.ok_or("not a frames dataset")?;
    let camera = frame_camera(&frames.camera);
    let mut poses = vec![ds.true_poses().ok_or("no ground truth")?[step]];
    for p in &a[5..] {
        let v: Vec<f64> = p.split(',').map(str::parse).collect::<Result<_, _>>()?;
        poses.push(Se2::new(v[0], v[1], v[2]));
    }
    let loc = Localizer::new(
        MapBundle::objects(ds.map.clone())
            .with_models(lib.clone())
            .with_grid(grid.clone()),
        cfg.clone(),
        1,
    )?;
    let depth = read_depth_png(&dir.join(&frames.files[step].depth))?;
    let obs = loc.perceive(ds.odometry[step].stamp, &depth, &camera)?;
    let mut index = LandmarkIndex::new(&ds.map, cfg.filter.update.gate_radius());
    if cfg.objects.footprints {
        index.set_footprints(library_footprints(&lib, &ds.map));
    }
    let models = class_models(&lib.bands()[0].library, &index.classes)?;
    let app = frame_appearance_banded(
        &lib,
        &models,
        &obs,
        UpdateModel::Glsor3d,
        &cfg.objects.appearance,
    )?;
    let walls = DistanceField::from_occupancy(&grid, cfg.filter.update.gate_radius())?;
    let mut update = cfg.filter.update;
    update.clutter = Some(cfg.scan.fused_clutter);
    let weigh = |n: Option<usize>, pose: &Se2| {
        let mut p = Particles::with_len(1);
        p.set_pose(0, *pose);
        p.reset_weights();
        let sel: Vec<usize> = n.map_or((0..obs.len()).collect(), |n| vec![n]);
        let positions: Vec<[f64; 2]> = sel.iter().map(|&n| obs[n].position).collect();
        let ground: Vec<Vec<[f64; 2]>> =
            sel.iter().map(|&n| obs[n].ground_points.clone()).collect();
        let sub = select(&app, &sel);
        update_weights_observed(
            &mut p,
            &index,
            Observed {
                positions: &positions,
                covariances: &[],
                ground_points: &ground,
                appearance: &sub,
                walls: cfg.objects.footprints.then_some(&walls),
            },
            &update,
        )
        .log_evidence
    };
    println!("poses: {poses:?}");
    for n in 0..obs.len() {
        let row: Vec<String> = poses
            .iter()
            .map(|p| format!("{:8.2}", weigh(Some(n), p)))
            .collect();
        println!(
            "view {n} ({} points): {}",
            obs[n].ground_points.len(),
            row.join(" ")
        );
    }
    let all: Vec<String> = poses
        .iter()
        .map(|p| format!("{:8.2}", weigh(None, p)))
        .collect();
    println!("all views jointly: {}", all.join(" "));
    if let Some(beams) = loc.depth_beams(&depth, &camera) {
        let map = ScanMap::new(&grid, cfg.scan.likelihood_field, cfg.scan.beam)?;
        let row: Vec<String> = poses
            .iter()
            .map(|pose| {
                let mut p = Particles::with_len(1);
                p.set_pose(0, *pose);
                p.reset_weights();
                format!("{:8.2}", map.field.update(&mut p, &beams).log_evidence)
            })
            .collect();
        println!("depth scan: {}", row.join(" "));
    }
    Ok(())
}

/// The appearance rows of the observations `sel`, in that order.
fn select(app: &objloc_pf::Appearance, sel: &[usize]) -> objloc_pf::Appearance {
    use objloc_pf::Appearance;
    let rows = || {
        sel.iter()
            .flat_map(|&n| app.row(n).unwrap_or_default().to_vec())
            .collect()
    };
    match app {
        Appearance::None => Appearance::None,
        Appearance::Class { classes, .. } => Appearance::Class {
            classes: *classes,
            log_p: rows(),
        },
        Appearance::View { classes, bins, .. } => Appearance::View {
            classes: *classes,
            bins: *bins,
            log_p: rows(),
        },
    }
}
