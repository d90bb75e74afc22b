//! The GLSOR-3D experiment in a form small enough for CI: the pair maps only, one seed, fewer
//! particles. Checks the rows' JSON shape and the paper's claim on pairs (Tables I, II): the
//! view-aware update ends nearer the truth than positions alone.

use objloc_glsor3d::experiment::{
    Glsor3dExperimentConfig, ObjectSet, build_models, run_experiment,
};
use objloc_pf::UpdateModel;

#[test]
fn glsor3d_beats_position_on_pairs() {
    let mut cfg = Glsor3dExperimentConfig::quick();
    cfg.sets = vec![ObjectSet::Pairs];
    cfg.updates = vec![UpdateModel::Position, UpdateModel::Glsor3d];
    cfg.particles = 1000;
    let library = build_models(&cfg).expect("models of the five built-in classes");
    let out =
        run_experiment(&library, &cfg, &objloc_core::progress::Silent).expect("the pair maps run");
    assert_eq!(
        out.runs.len(),
        2 * 6,
        "two updates × three layouts × two paths"
    );

    let json = serde_json::to_value(&out.rows).unwrap();
    let rows = json.as_array().unwrap();
    assert_eq!(rows.len(), 2);
    for r in rows {
        assert_eq!(r["objects"], "pairs");
        for key in [
            "mean_position_m",
            "median_position_m",
            "mean_heading_deg",
            "median_heading_deg",
            "success_rate",
        ] {
            let v = r[key].as_f64().unwrap_or_else(|| panic!("{key} in {r}"));
            assert!(v.is_finite() && v >= 0.0, "{key} = {v}");
        }
    }
    let row = |u: &str| rows.iter().find(|r| r["update"] == u).unwrap();
    let (pos, glsor) = (row("position"), row("glsor3d"));
    let mean = |r: &serde_json::Value| r["mean_position_m"].as_f64().unwrap();
    assert!(
        mean(glsor) < 0.5 * mean(pos),
        "glsor3d {} m vs position {} m",
        mean(glsor),
        mean(pos)
    );
    assert!(glsor["success_rate"].as_f64() > pos["success_rate"].as_f64());
}
