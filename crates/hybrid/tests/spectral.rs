//! Spectral matching keeps the geometrically consistent matches and rejects the others.

use objloc_core::rng::stream;
use objloc_hybrid::spectral::{Candidate, SpectralConfig, spectral_match};
use rand::RngExt;

#[test]
fn spectral_matching_rejects_geometrically_inconsistent_matches() {
    let mut rng = stream(11, &[1]);
    let (c, s) = (1.1f64.cos(), 1.1f64.sin());
    let mut cands = Vec::new();
    // 15 right matches: model = rotated and shifted observation, 1 cm noise.
    for i in 0..15 {
        let p = [
            rng.random::<f64>(),
            rng.random::<f64>(),
            rng.random::<f64>(),
        ];
        let v = [
            c * p[0] - s * p[1] + 2.0 + 0.01 * rng.random::<f64>(),
            s * p[0] + c * p[1] - 1.0,
            p[2],
        ];
        cands.push(Candidate {
            observed: i,
            model: i,
            p,
            v,
            sigma_m: 0.01,
        });
    }
    // 6 wrong matches: observed points paired with random model points of the same object.
    for i in 15..21 {
        let p = [
            rng.random::<f64>(),
            rng.random::<f64>(),
            rng.random::<f64>(),
        ];
        let v = [
            2.0 + rng.random::<f64>(),
            -1.0 + rng.random::<f64>(),
            rng.random::<f64>(),
        ];
        cands.push(Candidate {
            observed: i,
            model: 100 + i,
            p,
            v,
            sigma_m: 0.01,
        });
    }
    // A conflicting duplicate of a right match (same observed feature, other model feature).
    let mut dup = cands[3];
    dup.model = 999;
    dup.v = [9.0, 9.0, 9.0];
    cands.push(dup);
    let kept = spectral_match(&cands, &SpectralConfig::default());
    let right = kept.iter().filter(|&&a| a < 15).count();
    let wrong: Vec<_> = kept.iter().filter(|&&a| a >= 15).collect();
    assert!(right >= 14, "kept only {right} of 15 right matches");
    assert!(wrong.is_empty(), "kept wrong matches {wrong:?}");
    assert!(spectral_match(&[], &SpectralConfig::default()).is_empty());
}
