//! The fused experiment's world on the real data: the rooms, the furniture, the scan models and
//! a shortened run of every mode. Skipped, with a note, when ../shared/data is absent.

use objloc_core::Se2;
use objloc_fused::experiment::{FusedExperimentConfig, run_experiment};
use objloc_fused::fused_world::{build_world, willow_rooms};
use objloc_fused::scan_refinement::{RefineConfig, ScanMap};
use objloc_fused::{FusedError, Mode};
use objloc_pf::scan_beam_model::BeamModelConfig;
use objloc_pf::scan_beams::BeamScan;
use objloc_pf::scan_likelihood_field::LikelihoodFieldConfig;
use objloc_render::{ScanConfig, render_scan};
use objloc_sim::scene3d::build_scene;
use std::path::PathBuf;

fn data_dir() -> Option<PathBuf> {
    let d = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data");
    if d.join("maps/willow-full-0.05.yaml").is_file() && d.join("meshes").is_dir() {
        Some(d)
    } else {
        eprintln!("skipped: ../shared/data (maps, meshes) not present");
        None
    }
}

#[test]
fn the_rooms_have_clear_paths_and_repeated_furniture_against_the_walls() {
    let Some(data) = data_dir() else { return };
    let dir = tempfile::tempdir().unwrap();
    let w = build_world(&willow_rooms(&data), dir.path(), 1).unwrap();
    assert_eq!((w.grid.width, w.grid.height), (300, 220));
    assert!(w.floor_plan.is_file());
    assert!(w.map.objects.len() >= 10, "{} objects", w.map.objects.len());
    let chairs = w
        .map
        .objects
        .iter()
        .filter(|o| o.class == "ChairA_01")
        .count();
    assert!(chairs >= 2, "every class appears more than once");
    for o in &w.map.objects {
        assert!(w.map.bounds.contains(o.x, o.y));
        assert_eq!(w.grid.at(o.x, o.y), objloc_core::occupancy_grid::Cell::Free);
    }
    let mut spec = willow_rooms(&data);
    spec.paths[1] = vec![[3.0, 5.0], [14.0, 5.0]];
    assert!(matches!(
        build_world(&spec, dir.path(), 1),
        Err(FusedError::PathBlocked { path: 1, .. })
    ));
}

#[test]
fn the_scan_fits_the_walls_at_the_true_pose_and_icp_recovers_an_offset() {
    let Some(data) = data_dir() else { return };
    let dir = tempfile::tempdir().unwrap();
    let w = build_world(&willow_rooms(&data), dir.path(), 1).unwrap();
    let sim = w.sim_world(0);
    let scene = build_scene(&sim, &sim.base_dir).unwrap();
    let truth = Se2::new(6.0, 8.4, 0.3);
    let cfg = ScanConfig {
        height: 0.3,
        min_range: 0.1,
        ..ScanConfig::default()
    };
    let scan = BeamScan::full_circle(render_scan(&scene, truth, &cfg, 1).ranges);
    let map = ScanMap::new(
        &w.grid,
        LikelihoodFieldConfig::default(),
        BeamModelConfig::default(),
    )
    .unwrap();
    let at_truth = map.score(&scan, truth);
    for off in [
        Se2::new(6.3, 8.4, 0.3),
        Se2::new(6.0, 8.4, 0.45),
        Se2::new(6.0, 8.2, 0.3),
    ] {
        assert!(map.score(&scan, off) < at_truth, "{off:?}");
    }
    let start = Se2::new(6.2, 8.3, 0.38);
    let refined = map
        .match_scan(&scan, start, &RefineConfig::default().icp)
        .unwrap();
    assert!(refined.distance(&truth) < 0.05, "{refined:?}");
    assert!(refined.heading_error(&truth).to_degrees() < 1.0);
}

#[test]
fn a_shortened_quick_protocol_gives_one_row_per_mode() {
    let Some(data) = data_dir() else { return };
    let dir = tempfile::tempdir().unwrap();
    let mut cfg = FusedExperimentConfig::quick(&data, dir.path(), 1);
    cfg.paths = vec![0];
    cfg.max_steps = Some(8);
    cfg.localizer.filter.particles = 400;
    cfg.model_step_deg = 30.0;
    let out = run_experiment(&cfg, &objloc_core::progress::Silent).unwrap();
    let modes: Vec<Mode> = out.rows.iter().map(|r| r.mode).collect();
    assert_eq!(modes, Mode::ALL.to_vec());
    for r in &out.rows {
        assert_eq!(r.runs, 1);
        assert!(r.median_final_position_m.is_finite() && (0.0..=1.0).contains(&r.success_rate));
    }
    assert!(out.runs.iter().all(|r| r.steps == 8));
    assert!(dir.path().join("willow-rooms.yaml").is_file());
}
