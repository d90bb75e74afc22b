//! Sweeps the choices this crate makes on top of PVHK (image scale, PVHK stopping threshold,
//! normalisation, mesh decimation, ρ's value scale and variant, library step) on one test
//! protocol with a single-band library at 2 m, and prints class accuracy with held-out λ and with one common λ (nearest
//! neighbour), and the median view error modulo symmetry.
//! Run: `cargo run --release -p objloc-recognition --example recognition_tuning -- [builtin|meshes] [views]`

use objloc_pvhk::{
    DistanceConfig, LambdaRule, MhdVariant, ModelLibrary, Normalisation, ObjectModel, PvhkConfig,
    StopRule,
};
use objloc_recognition::described_views::describe_views;
use objloc_recognition::model_from_mesh::held_out_requests;
use objloc_recognition::{
    BandedLibrary, EvalConfig, ModelBuildConfig, ObjectSource, PROTOTYPE_MESHES, SensorConfig,
    build_library, sample_test_views, score,
};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let meshes = args.get(1).is_some_and(|s| s == "meshes");
    let views: usize = args.get(2).map_or(100, |s| s.parse().expect("views"));
    let sources = if meshes {
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data/meshes");
        ObjectSource::from_mesh_dir(std::path::Path::new(dir), PROTOTYPE_MESHES).expect("meshes")
    } else {
        ObjectSource::all_builtins().expect("built-ins")
    };
    let base = PvhkConfig::default();
    let mut pvhks: Vec<(String, f64, f64, PvhkConfig)> =
        vec![("default".into(), 0.5, 5.0, base.clone())];
    let variant = |f: &dyn Fn(&mut PvhkConfig)| {
        let mut c = base.clone();
        f(&mut c);
        c
    };
    pvhks.push(("step 2.5".into(), 0.5, 2.5, base.clone()));
    pvhks.push((
        "theta 0.05".into(),
        0.5,
        5.0,
        variant(&|c| c.heat.stop = StopRule::MinOverMean { theta: 0.05 }),
    ));
    pvhks.push((
        "theta 0.2".into(),
        0.5,
        5.0,
        variant(&|c| c.heat.stop = StopRule::MinOverMean { theta: 0.2 }),
    ));
    pvhks.push((
        "logmax 1e-3".into(),
        0.5,
        5.0,
        variant(&|c| c.normalisation = Normalisation::LogMax { floor: 1e-3 }),
    ));
    pvhks.push((
        "max_vertices 1500".into(),
        0.5,
        5.0,
        variant(&|c| c.mesh.max_vertices = Some(1500)),
    ));
    pvhks.push((
        "max_vertices 1500 @640".into(),
        1.0,
        5.0,
        variant(&|c| c.mesh.max_vertices = Some(1500)),
    ));
    pvhks.push((
        "incidence 80".into(),
        0.5,
        5.0,
        variant(&|c| c.mesh.max_incidence_deg = 80.0),
    ));
    let dists: Vec<(&str, DistanceConfig)> = vec![
        ("mhd", DistanceConfig::default()),
        (
            "mhd ys=0.5",
            DistanceConfig {
                value_scale: 0.5,
                ..Default::default()
            },
        ),
        (
            "mhd ys=2",
            DistanceConfig {
                value_scale: 2.0,
                ..Default::default()
            },
        ),
        (
            "mhd cyclic",
            DistanceConfig {
                cyclic: true,
                ..Default::default()
            },
        ),
        (
            "min-of-means",
            DistanceConfig {
                variant: MhdVariant::MinOfMeans,
                ..Default::default()
            },
        ),
    ];
    for (name, scale, step, pvhk) in &pvhks {
        let sensor = SensorConfig {
            resolution_scale: *scale,
            ..SensorConfig::default()
        };
        let build = ModelBuildConfig {
            step_deg: *step,
            sensor,
            pvhk: pvhk.clone(),
            lambda_rule: LambdaRule::NeighbourViews,
            band_ranges_m: Vec::new(),
            pool_lambda: false,
            ..ModelBuildConfig::default()
        };
        let eval = EvalConfig {
            views_per_class: views,
            sensor,
            ..EvalConfig::default()
        };
        let lib = build_library(&sources, &build, &objloc_core::progress::Silent)
            .expect("library")
            .library
            .bands()[0]
            .library
            .clone();
        let held: Vec<Vec<_>> = sources
            .iter()
            .map(|s| {
                describe_views(s, &held_out_requests(s, &build), &sensor, pvhk)
                    .expect("held out")
                    .into_iter()
                    .filter_map(Result::ok)
                    .map(|v| (v.pose.view_angle, v.descriptor))
                    .collect()
            })
            .collect();
        let tests = sample_test_views(&sources, &eval, pvhk).expect("tests");
        for (dname, d) in &dists {
            let mut models: Vec<ObjectModel> = lib.models().to_vec();
            for (m, h) in models.iter_mut().zip(&held) {
                m.distance = *d;
                m.calibrate_lambda(h).expect("λ");
            }
            let held_lib = BandedLibrary::single(ModelLibrary::new(models.clone()).expect("lib"));
            let mut common = ModelLibrary::new(models).expect("lib");
            common.set_whole_library_lambda(100_000);
            let common = BandedLibrary::single(common);
            let a = score(&held_lib, &tests, &eval).expect("score");
            let b = score(&common, &tests, &eval).expect("score");
            let per: Vec<String> = a
                .per_class
                .iter()
                .map(|c| format!("{:.2}", c.class_accuracy))
                .collect();
            println!(
                "{name:>24} | {dname:>12} | held-out λ acc {:.3} [{}] | common λ acc {:.3} | view err mod sym {:.2}° | rejected {}",
                a.overall.class_accuracy,
                per.join(" "),
                b.overall.class_accuracy,
                a.overall
                    .median_view_error_mod_symmetry_deg
                    .unwrap_or(f64::NAN),
                a.overall.rejected
            );
        }
    }
}
