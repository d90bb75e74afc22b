//! Prints the visible-surface offsets of built-in classes at the default build configuration
//! (λ from neighbouring views to skip the held-out renders: the offsets come from the ring views
//! alone and are the same for any λ reading).
//!
//! `cargo run --release -p objloc-recognition --example surface_offsets [class …]`

use objloc_pvhk::LambdaRule;
use objloc_recognition::{ModelBuildConfig, ObjectSource, build_library};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut names: Vec<String> = std::env::args().skip(1).collect();
    if names.is_empty() {
        names = ["chair_a", "sofa", "table", "trash_square", "robot"]
            .map(String::from)
            .to_vec();
    }
    let sources = names
        .iter()
        .map(|n| ObjectSource::builtin(n))
        .collect::<Result<Vec<_>, _>>()?;
    let cfg = ModelBuildConfig {
        lambda_rule: LambdaRule::NeighbourViews,
        ..ModelBuildConfig::default()
    };
    let built = build_library(&sources, &cfg, &objloc_core::progress::Silent)?;
    println!(
        "class         views  mean|δ|  max|δ|  rms    δ(0°)            δ(90°)           δ(180°)          half-extents     radius"
    );
    for s in &sources {
        let Some(t) = built.library.surface_offsets(&s.class) else {
            println!("{:<12}  none", s.class);
            continue;
        };
        let f = |deg: f64| {
            let o = t.offsets[t.bin_of(f64::to_radians(deg))];
            format!("[{:+.3}, {:+.3}]", o[0], o[1])
        };
        println!(
            "{:<12}  {:>5}  {:.3}    {:.3}   {:.3}  {}  {}  {}  [{:.3}, {:.3}]   {:.3}",
            s.class,
            t.views,
            t.mean_norm(),
            t.max_norm(),
            t.residual_rms,
            f(0.0),
            f(90.0),
            f(180.0),
            t.footprint_half_extents[0],
            t.footprint_half_extents[1],
            t.footprint_radius
        );
    }
    Ok(())
}
