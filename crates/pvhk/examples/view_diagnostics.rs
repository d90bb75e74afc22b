//! Prints, view by view around a synthetic chair, what PVHK computed: mesh size, reference
//! pixel, anchor, stopping time, and ρ to the next view (open and cyclic abscissae, and the
//! best cyclic shift). Development aid: `cargo run --release -p objloc-pvhk --example view_diagnostics`.

use objloc_pvhk::synthetic::{SyntheticCamera, SyntheticObject};
use objloc_pvhk::{DistanceConfig, Pvhk, PvhkConfig, describe, rho};

fn main() {
    let cam = SyntheticCamera::default();
    let cfg = PvhkConfig::default();
    let step: f64 = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(5.0);
    let n = (360.0 / step) as usize;
    let views: Vec<_> = (0..n)
        .map(|k| {
            describe(
                &cam.render(&SyntheticObject::chair(), (k as f64 * step).to_radians()),
                &cfg,
            )
            .unwrap()
        })
        .collect();
    let open = DistanceConfig::default();
    let cyc = DistanceConfig {
        cyclic: true,
        ..open
    };
    for (k, v) in views.iter().enumerate() {
        let next = &views[(k + 1) % n];
        let a = v.anchor;
        let lv = &v.boundary.vertices;
        let p = v.mesh.pixels[lv[a.edge]];
        let best_shift = (0..80)
            .map(|s| {
                let sh = Pvhk {
                    values: (0..80)
                        .map(|i| next.descriptor.values[(i + s) % 80])
                        .collect(),
                };
                (s, rho(&v.descriptor, &sh, &cyc))
            })
            .min_by(|x, y| x.1.total_cmp(&y.1))
            .unwrap();
        println!(
            "{:5.1}° n={:5} ref=({:5.1},{:5.1}) anchor=({:5.1},{:5.1}) loop={:4} t={:.4} steps={:2} | ρ open {:.4} cyclic {:.4} best shift {:2} → {:.4}",
            k as f64 * step,
            v.mesh.vertices.len(),
            v.mesh.pixels[v.reference][0],
            v.mesh.pixels[v.reference][1],
            p[0],
            p[1],
            lv.len(),
            v.heat.t,
            v.heat.steps,
            rho(&v.descriptor, &next.descriptor, &open),
            rho(&v.descriptor, &next.descriptor, &cyc),
            best_shift.0,
            best_shift.1
        );
    }
}
