//! Per-step errors of every mode on one path of the fused experiment, with the hypotheses and
//! whether the scan was used: `cargo run --release -p objloc-fused --example fused_diagnose -- PATH SEED [offsets-only]`;
//! first, for every tenth step, the pose offset that maximises the scan's score (a check that
//! the scan and the floor plan agree).

use objloc_fused::experiment::{FusedExperimentConfig, build_models};
use objloc_fused::fused_dataset::simulate_run;
use objloc_fused::fused_world::{build_world, willow_rooms};
use objloc_fused::scan_refinement::ScanMap;
use objloc_fused::{Mode, localize_run};
use objloc_localizer::inputs::robot_frame_beams;
use std::path::Path;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let k: usize = args.get(1).and_then(|a| a.parse().ok()).unwrap_or(0);
    let seed: u64 = args.get(2).and_then(|a| a.parse().ok()).unwrap_or(1);
    let data = Path::new("../shared/data");
    let work = std::env::temp_dir().join("objloc-fused-diagnose");
    let cfg = FusedExperimentConfig::quick(data, &work, seed);
    let world = build_world(&willow_rooms(data), &work, cfg.world_seed)?;
    for o in &world.map.objects {
        println!(
            "object {} {} at ({:.2}, {:.2}) θ {:.0}°",
            o.id,
            o.class,
            o.x,
            o.y,
            o.theta.to_degrees()
        );
    }
    let library = build_models(&cfg, &world)?;
    let map = ScanMap::new(&world.grid, Default::default(), Default::default())?;
    let run = simulate_run(&world, k, &cfg.sim, seed)?;
    let beams: Vec<_> = run.scans.iter().map(robot_frame_beams).collect();
    let models = library;
    let truth = run.dataset.ground_truth.clone().unwrap_or_default();
    let mut lc = cfg.localizer.clone();
    lc.filter.odometry = world.sim_world(k).odometry;
    for t in (0..truth.len()).step_by(10) {
        let g = truth[t].pose;
        let mut best = (f64::NEG_INFINITY, 0.0, 0.0, 0.0);
        for i in -8..=8 {
            for j in -8..=8 {
                for a in -4..=4 {
                    let p = objloc_core::Se2::new(
                        g.x + 0.025 * f64::from(i),
                        g.y + 0.025 * f64::from(j),
                        g.theta + (f64::from(a) * 0.5).to_radians(),
                    );
                    let sc = map.score(&beams[t], p);
                    if sc > best.0 {
                        best = (
                            sc,
                            0.025 * f64::from(i),
                            0.025 * f64::from(j),
                            f64::from(a) * 0.5,
                        );
                    }
                }
            }
        }
        println!(
            "t {t}: truth score {:.1}, best {:.1} at offset ({:.3}, {:.3}, {:.1}°)",
            map.score(&beams[t], g),
            best.0,
            best.1,
            best.2,
            best.3
        );
    }
    if args.len() > 3 {
        return Ok(());
    }
    for mode in Mode::ALL {
        let steps = localize_run(
            &run.dataset,
            &run.scans,
            &models,
            &world.grid,
            mode,
            &lc,
            seed,
        )?;
        println!("== {mode:?}");
        for (t, s) in steps.iter().enumerate() {
            let g = truth[t].pose;
            let hyps: Vec<String> = s
                .hypotheses
                .clusters
                .iter()
                .map(|h| {
                    format!(
                        "{:.2}@({:.1},{:.1},{:.0}°)",
                        h.weight,
                        h.mean.x,
                        h.mean.y,
                        h.mean.theta.to_degrees()
                    )
                })
                .collect();
            println!(
                "t {t:3} obs {} scan {} err {:.2} m {:5.1}° truth score {:.1} est score {:.1} | {}",
                run.dataset.frames[t].objects.len(),
                u8::from(s.scan_used),
                g.distance(&s.estimate),
                g.heading_error(&s.estimate).to_degrees(),
                map.score(&beams[t], g),
                map.score(&beams[t], s.estimate),
                hyps.join(" ")
            );
        }
    }
    Ok(())
}
