//! Speed of the scan updates of one filter step: 2 000 particles spread over a 15 × 11 m
//! floor plan of walls, a 360-bin scan, 30 beams, likelihood field and beam model.

use criterion::{Criterion, criterion_group, criterion_main};
use objloc_core::Se2;
use objloc_core::rng::stream;
use objloc_pf::Particles;
use objloc_pf::scan_beam_model::{BeamModel, BeamModelConfig};
use objloc_pf::scan_beams::BeamScan;
use objloc_pf::scan_distance_field::DistanceField;
use objloc_pf::scan_likelihood_field::{LikelihoodField, LikelihoodFieldConfig};
use rand::RngExt;

fn floor_plan() -> DistanceField {
    let mut walls = vec![
        [[0.0, 0.0], [15.0, 0.0]],
        [[15.0, 0.0], [15.0, 11.0]],
        [[15.0, 11.0], [0.0, 11.0]],
        [[0.0, 11.0], [0.0, 0.0]],
        [[0.0, 7.5], [12.0, 7.5]],
    ];
    for x in [3.0, 6.5, 10.0] {
        walls.push([[x, 0.0], [x, 6.5]]);
    }
    DistanceField::from_segments(&walls, [-0.5, -0.5], [15.5, 11.5], 0.05, 2.0).unwrap()
}

fn bench(c: &mut Criterion) {
    let field = floor_plan();
    let truth = Se2::new(4.5, 9.0, 0.4);
    let scan = BeamScan::full_circle(
        (0..360)
            .map(|b| {
                let r = field.cast_ray(
                    truth.x,
                    truth.y,
                    truth.theta + f64::from(b).to_radians(),
                    8.0,
                );
                (r < 8.0).then_some(r)
            })
            .collect(),
    );
    let mut rng = stream(1, &[]);
    let mut particles = Particles::with_len(2000);
    for j in 0..particles.len() {
        let p = Se2::new(
            rng.random::<f64>() * 15.0,
            rng.random::<f64>() * 11.0,
            rng.random::<f64>() * std::f64::consts::TAU,
        );
        particles.set_pose(j, p);
    }
    let lf = LikelihoodField::new(field.clone(), LikelihoodFieldConfig::default()).unwrap();
    let beam = BeamModel::new(field, BeamModelConfig::default()).unwrap();
    c.bench_function("likelihood field update, 2000 particles, 30 beams", |b| {
        b.iter(|| {
            let mut p = particles.clone();
            lf.update(&mut p, &scan)
        });
    });
    c.bench_function("beam model update, 2000 particles, 30 beams", |b| {
        b.iter(|| {
            let mut p = particles.clone();
            beam.update(&mut p, &scan)
        });
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
