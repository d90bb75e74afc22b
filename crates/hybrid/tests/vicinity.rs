//! Eq. 4–5 as DESIGN.md reads them reproduce Table 2 of the hybrid-map paper.

use objloc_hybrid::candidate_nodes::{
    VicinityConfig, similarity_z, vicinity_from_z, weighting_factor,
};

#[test]
fn k_is_exp_minus_half_nc() {
    assert!((weighting_factor(2) - (-1.0f64).exp()).abs() < 1e-15);
    assert!((weighting_factor(5) - (-2.5f64).exp()).abs() < 1e-15);
}

#[test]
fn two_objects_use_the_distance_alone_with_a_0_01_per_mm() {
    // Table 2, node 5: n_c = 2 (H, K), p = 0.61. A pair 1.0 m apart seen as 1.1737 m apart:
    // z = 0.01 · 173.7 = 1.737 and p = 1 / (1 + e⁻¹ · 1.737) = 0.61.
    let cfg = VicinityConfig::default();
    let observed = [[1.0, 0.5, 0.8], [1.0, 1.5, 0.8]];
    let model = [[-0.3, 2.0, 0.8], [-0.3 + 1.1737, 2.0, 0.8]];
    let z = similarity_z(&observed, &model, &cfg).unwrap();
    assert!((z - 1.737).abs() < 1e-9, "{z}");
    assert!((vicinity_from_z(2, z) - 0.61).abs() < 0.005);
    assert!(similarity_z(&observed[..1], &model[..1], &cfg).is_none());
}

#[test]
fn the_table_2_probabilities_follow_from_their_z() {
    // (n_c, p) of Table 2 and the z they imply under k = exp(−n_c/2); the literal reading
    // k = exp(n_c) − 0.5 would give p = 0.02, 0.004, 0.02, 0.09 for the same z.
    for (nc, p) in [(3usize, 0.66), (5, 0.82), (3, 0.69), (2, 0.61)] {
        let z = (1.0 / p - 1.0) / weighting_factor(nc);
        assert!((vicinity_from_z(nc, z) - p).abs() < 1e-12);
        let literal = 1.0 / (1.0 + ((nc as f64).exp() - 0.5) * z);
        assert!(literal < 0.1, "{nc} {literal}");
    }
}

#[test]
fn three_objects_compare_cyclic_distances_and_angles() {
    let cfg = VicinityConfig::default();
    // The recognized objects: a 3-4-5 right triangle; the node's: the same triangle moved and
    // rotated (z = 0), then one with a leg stretched by 100 mm.
    let observed = [[0.0, 1.0, 0.5], [3.0, 1.0, 0.5], [0.0, 5.0, 0.5]];
    let (c, s) = (0.6f64.cos(), 0.6f64.sin());
    let moved: Vec<[f64; 3]> = observed
        .iter()
        .map(|p| [c * p[0] - s * p[1] + 2.0, s * p[0] + c * p[1] - 1.0, p[2]])
        .collect();
    assert!(similarity_z(&observed, &moved, &cfg).unwrap() < 1e-9);
    let stretched = [[0.0, 1.0, 0.5], [3.1, 1.0, 0.5], [0.0, 5.0, 0.5]];
    // Independent expectation: sides 3 → 3.1 and 5 → √(3.1² + 4²); angles by the law of cosines.
    let hyp = (3.1f64.powi(2) + 16.0).sqrt();
    let dl = 100.0 + 1000.0 * (hyp - 5.0);
    let a0 = (4.0f64 / 3.0).atan().to_degrees();
    let a1 = (4.0f64 / 3.1).atan().to_degrees();
    let dtheta = 2.0 * (a0 - a1).abs(); // two acute angles change by the same amount
    let z = similarity_z(&observed, &stretched, &cfg).unwrap();
    let want = 0.005 * dl + 0.005 * dtheta;
    assert!((z - want).abs() < 1e-6, "{z} vs {want}");
    assert!(vicinity_from_z(3, z) < 1.0 && vicinity_from_z(3, z) > 0.5);
}
