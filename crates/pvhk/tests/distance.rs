//! ρ: the band search is exact, the variants order as they should, the bank agrees.

use objloc_pvhk::distance::{DistanceConfig, MhdVariant, directed_mean, mhd_values};
use objloc_pvhk::{DescriptorBank, Pvhk, rho};
use proptest::prelude::*;

/// The O(L²) definition, written independently of the band search.
fn brute(a: &[f64], b: &[f64], cfg: &DistanceConfig) -> f64 {
    let l = a.len() as f64;
    let h = |a: &[f64], b: &[f64]| {
        a.iter()
            .enumerate()
            .map(|(i, &ai)| {
                b.iter()
                    .enumerate()
                    .map(|(j, &bj)| {
                        let mut dx = (i as f64 - j as f64).abs() / l;
                        if cfg.cyclic {
                            dx = dx.min(1.0 - dx);
                        }
                        (dx * dx + (cfg.value_scale * (ai - bj)).powi(2)).sqrt()
                    })
                    .fold(f64::INFINITY, f64::min)
            })
            .sum::<f64>()
            / l
    };
    match cfg.variant {
        MhdVariant::MaxOfMeans => h(a, b).max(h(b, a)),
        MhdVariant::MinOfMeans => h(a, b).min(h(b, a)),
    }
}

fn curve() -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec(0.0..1.0f64, 80)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn band_search_equals_the_definition(a in curve(), b in curve(), cyclic in any::<bool>(), min in any::<bool>(), scale in 0.2..3.0f64) {
        let cfg = DistanceConfig {
            variant: if min { MhdVariant::MinOfMeans } else { MhdVariant::MaxOfMeans },
            value_scale: scale,
            cyclic,
        };
        let fast = mhd_values(&a, &b, &cfg, f64::INFINITY);
        prop_assert!((fast - brute(&a, &b, &cfg)).abs() < 1e-12, "{} vs {}", fast, brute(&a, &b, &cfg));
        prop_assert!((fast - mhd_values(&b, &a, &cfg, f64::INFINITY)).abs() < 1e-12);
    }

    #[test]
    fn a_cutoff_never_changes_a_distance_below_it(a in curve(), b in curve(), cut in 0.0..0.5f64) {
        let cfg = DistanceConfig::default();
        let exact = mhd_values(&a, &b, &cfg, f64::INFINITY);
        let bounded = mhd_values(&a, &b, &cfg, cut);
        if exact < cut { prop_assert_eq!(exact, bounded); } else { prop_assert!(bounded >= cut); }
    }
}

#[test]
fn known_values() {
    let flat = vec![0.5; 80];
    let up = vec![0.7; 80];
    let cfg = DistanceConfig::default();
    assert_eq!(mhd_values(&flat, &flat, &cfg, f64::INFINITY), 0.0);
    assert!((mhd_values(&flat, &up, &cfg, f64::INFINITY) - 0.2).abs() < 1e-12);
    // A one-sample shift of a ramp costs at most 1/L per point.
    let ramp: Vec<f64> = (0..80).map(|i| i as f64 / 80.0).collect();
    let shifted: Vec<f64> = (0..80).map(|i| (i as f64 + 1.0) / 80.0).collect();
    assert!(directed_mean(&ramp, &shifted, &cfg, f64::INFINITY) <= 1.0 / 80.0 + 1e-12);
    // min of means ≤ max of means.
    let step: Vec<f64> = (0..80).map(|i| if i < 40 { 0.0 } else { 1.0 }).collect();
    let min = DistanceConfig {
        variant: MhdVariant::MinOfMeans,
        ..cfg
    };
    assert!(
        mhd_values(&step, &ramp, &min, f64::INFINITY)
            <= mhd_values(&step, &ramp, &cfg, f64::INFINITY)
    );
}

#[test]
fn the_bank_agrees_with_pairwise_rho_and_finds_the_nearest() {
    let rows: Vec<Pvhk> = (0..50)
        .map(|k| Pvhk {
            values: (0..80)
                .map(|i| ((i + k) as f64 * 0.1).sin().abs())
                .collect(),
        })
        .collect();
    let mut bank = DescriptorBank::new(80);
    rows.iter().for_each(|r| bank.push(r).unwrap());
    let q = Pvhk {
        values: (0..80)
            .map(|i| ((i + 17) as f64 * 0.1).sin().abs() * 0.98)
            .collect(),
    };
    let cfg = DistanceConfig::default();
    let mut out = Vec::new();
    bank.distances(&q, &cfg, &mut out).unwrap();
    for (k, d) in out.iter().enumerate() {
        assert!((d - rho(&q, &rows[k], &cfg)).abs() < 1e-15);
    }
    let nearest = bank.nearest(&q, 3, &cfg).unwrap();
    let mut sorted: Vec<(usize, f64)> = out.iter().copied().enumerate().collect();
    sorted.sort_by(|a, b| a.1.total_cmp(&b.1));
    assert_eq!(
        nearest.iter().map(|e| e.0).collect::<Vec<_>>(),
        sorted[..3].iter().map(|e| e.0).collect::<Vec<_>>()
    );
    assert_eq!(nearest[0].0, 17);
    assert!(
        bank.push(&Pvhk {
            values: vec![0.0; 79]
        })
        .is_err()
    );
}
