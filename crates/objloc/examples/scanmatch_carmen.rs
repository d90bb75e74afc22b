//! Scan-match consecutive scans of a CARMEN laser log with ICP and with stochastic scan
//! matching (the hybrid-map paper's fine pose, Eq. 17–27), from a perturbed initial guess, and
//! compare with the relative pose of the log's corrected laser poses.
//!
//! `cargo run --release -p objloc --example scanmatch_carmen -- ../shared/data/laser/intel-corrected.log.gz`

use objloc_core::Se2;
use objloc_scanmatch::methods::Method;
use objloc_scanmatch::{CarmenOptions, Scan, read_carmen};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let Some(path) = std::env::args().nth(1) else {
        eprintln!("usage: scanmatch_carmen LOG[.gz]");
        std::process::exit(2);
    };
    let log = read_carmen(path.as_ref(), &CarmenOptions::default())?;
    println!("{} scans", log.scans.len());
    // The same configurations `objloc scanmatch-bench --methods icp-p2p,ssm-tuned` runs.
    let matchers: Vec<_> = [Method::IcpPointToPoint, Method::SsmTuned]
        .iter()
        .map(Method::matcher)
        .collect();
    let mut rng = objloc_core::rng::stream(1, &[0]);
    for k in (0..log.scans.len().saturating_sub(1)).step_by(200).take(5) {
        let scan =
            |i: usize| Scan::from_range_scan(&log.scans[i].to_range_scan(0.05, log.max_range_m));
        let (reference, current) = (scan(k), scan(k + 1));
        // The corrected logs' laser poses give the true relative pose; start 0.2 m and 10° off.
        let truth = log.scans[k]
            .laser_pose
            .between(&log.scans[k + 1].laser_pose);
        let initial = truth * Se2::new(0.2, -0.1, 10f64.to_radians());
        for m in &matchers {
            let r = m.align(&reference, &current, initial, &mut rng);
            let e = truth.between(&r.pose);
            println!(
                "scans {k}->{}: {:<10} error {:.3} m, {:.2}°, confidence {:.2}",
                k + 1,
                m.name(),
                e.x.hypot(e.y),
                e.theta.to_degrees().abs(),
                r.confidence
            );
        }
    }
    Ok(())
}
