//! Builds object-model libraries of the built-in furniture and of the real meshes in
//! `../shared/data/meshes` (the five classes of DESIGN.md's prototype), evaluates recognition on
//! off-grid test views, compares the three λ readings of Eq. 7, and prints everything as JSON.
//!
//! Run: `cargo run --release -p objloc-recognition --example recognition_eval -- [options]`
//!   --set builtin|meshes|both   which objects (default both)
//!   --scale S                   image scale of 640×480 (default 0.5 = 320×240)
//!   --step DEG                  library step (default 5)
//!   --height H                  library camera height (default 0.8)
//!   --test-heights LO,HI        test camera heights (default the library height)
//!   --ranges LO,HI              test ranges (default 1.5,3)
//!   --views N                   test views per class (default 200)
//!   --out DIR                   also write DIR/<set>/library.json and the model PNGs
//!   --bands R1,R2,…             one library band per camera range (default 1.6,2.1,2.7)
//!   --selection nearest|all     band selection (default all)
//!   --no-pool                   λ per class (default: one λ per band, the classes' mean)
//!   --no-refine                 view angle = best stored view (no parabola refinement)
//!   --no-lambda                 skip the λ comparison
//!   --full-resolution           no decimation of the partial views (PVHK's default caps them
//!                               at about 6000 mesh vertices)

use objloc_recognition::{
    BandSelection, EvalConfig, ModelBuildConfig, ObjectSource, PROTOTYPE_MESHES, SensorConfig,
    build_library, compare_lambda_readings, sample_test_views, save_library, score,
};
use std::path::PathBuf;
use std::time::Instant;

struct Args {
    sets: Vec<String>,
    scale: f64,
    step: f64,
    height: f64,
    test_heights: Option<[f64; 2]>,
    ranges: [f64; 2],
    views: usize,
    out: Option<PathBuf>,
    lambda: bool,
    bands: Option<Vec<f64>>,
    selection: Option<BandSelection>,
    pool: bool,
    refine: bool,
    full_resolution: bool,
}

fn parse() -> Args {
    let mut a = Args {
        sets: vec!["builtin".into(), "meshes".into()],
        scale: 0.5,
        step: 5.0,
        height: 0.8,
        test_heights: None,
        ranges: [1.5, 3.0],
        views: 200,
        out: None,
        lambda: true,
        bands: None,
        selection: None,
        pool: true,
        refine: true,
        full_resolution: false,
    };
    let argv: Vec<String> = std::env::args().skip(1).collect();
    let pair = |s: &str| -> [f64; 2] {
        let v: Vec<f64> = s.split(',').map(|x| x.parse().expect("number")).collect();
        [v[0], *v.get(1).unwrap_or(&v[0])]
    };
    let mut i = 0;
    while i < argv.len() {
        let val = argv.get(i + 1).cloned().unwrap_or_default();
        match argv[i].as_str() {
            "--set" if val == "both" => {}
            "--set" => a.sets = vec![val],
            "--scale" => a.scale = val.parse().expect("--scale"),
            "--step" => a.step = val.parse().expect("--step"),
            "--height" => a.height = val.parse().expect("--height"),
            "--test-heights" => a.test_heights = Some(pair(&val)),
            "--ranges" => a.ranges = pair(&val),
            "--views" => a.views = val.parse().expect("--views"),
            "--out" => a.out = Some(PathBuf::from(val)),
            "--bands" => {
                a.bands = Some(
                    val.split(',')
                        .map(|x| x.parse().expect("--bands"))
                        .collect(),
                )
            }
            "--selection" if val == "all" => a.selection = Some(BandSelection::AllBands),
            "--selection" => a.selection = Some(BandSelection::NearestDepth),
            flag @ ("--no-lambda" | "--no-pool" | "--no-refine" | "--full-resolution") => {
                match flag {
                    "--no-lambda" => a.lambda = false,
                    "--no-pool" => a.pool = false,
                    "--full-resolution" => a.full_resolution = true,
                    _ => a.refine = false,
                }
                i += 1;
                continue;
            }
            other => panic!("unknown option {other}"),
        }
        i += 2;
    }
    a
}

fn main() {
    let args = parse();
    let mesh_dir = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/meshes"
    ));
    let sensor = SensorConfig {
        resolution_scale: args.scale,
        ..SensorConfig::default()
    };
    let mut build = ModelBuildConfig {
        step_deg: args.step,
        height_m: args.height,
        pool_lambda: args.pool,
        sensor,
        ..ModelBuildConfig::default()
    };
    if args.full_resolution {
        build.pvhk.mesh.max_vertices = None;
    }
    let build = ModelBuildConfig {
        band_ranges_m: args.bands.clone().unwrap_or(build.band_ranges_m.clone()),
        band_selection: args.selection.unwrap_or(build.band_selection),
        ..build
    };
    let eval = EvalConfig {
        views_per_class: args.views,
        range_m: args.ranges,
        height_m: args.test_heights.unwrap_or([args.height, args.height]),
        sensor,
        refine_view_angle: args.refine,
        ..EvalConfig::default()
    };
    let mut out = serde_json::Map::new();
    for set in &args.sets {
        let sources = match set.as_str() {
            "builtin" => ObjectSource::all_builtins().expect("built-ins"),
            _ if !mesh_dir.is_dir() => {
                eprintln!("skipped: ../shared/data not present");
                continue;
            }
            _ => ObjectSource::from_mesh_dir(&mesh_dir, PROTOTYPE_MESHES).expect("meshes"),
        };
        let t = Instant::now();
        let built =
            build_library(&sources, &build, &objloc_core::progress::Silent).expect("library");
        let build_s = t.elapsed().as_secs_f64();
        if let Some(dir) = &args.out {
            save_library(&built.library, &dir.join(set)).expect("save");
        }
        let tests = sample_test_views(&sources, &eval, &build.pvhk).expect("test views");
        let report = score(&built.library, &tests, &eval).expect("score");
        let lambda = if args.lambda {
            let r = compare_lambda_readings(&built.library, &sources, &build, &tests, &eval)
                .expect("λ readings");
            serde_json::to_value(r).expect("json")
        } else {
            serde_json::Value::Null
        };
        eprintln!(
            "{set}: library {build_s:.1} s, accuracy {:.3}, median view error {:?} / mod symmetry {:?} / mod 180 {:?}",
            report.overall.class_accuracy,
            report.overall.median_view_error_deg,
            report.overall.median_view_error_mod_symmetry_deg,
            report.overall.median_view_error_mod_180_deg
        );
        out.insert(
            set.clone(),
            serde_json::json!({
                "build_config": build,
                "build_seconds": build_s,
                "models": built.reports,
                "eval": report,
                "lambda_readings": lambda,
            }),
        );
    }
    println!("{}", serde_json::to_string_pretty(&out).expect("json"));
}
