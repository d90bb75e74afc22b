//! The Modified Hausdorff distance ρ (Sec. IV-B of GLSOR-3D) and the metric properties it has:
//! identity (ρ(a, a) = 0), symmetry of both variants (a max or min of the two directed means),
//! non-negativity, and ρ(a, b) = 0 only for a = b under the symmetric max variant. The triangle
//! inequality does not hold for the MHD in general, so it is not asserted.

use objloc_pvhk::distance::{DistanceConfig, MhdVariant, directed_mean, mhd_values};
use proptest::prelude::*;

fn curve() -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec(0.0..1.0f64, 40)
}

fn config() -> impl Strategy<Value = DistanceConfig> {
    (any::<bool>(), any::<bool>(), 0.2..3.0f64).prop_map(|(min, cyclic, value_scale)| {
        DistanceConfig {
            variant: if min {
                MhdVariant::MinOfMeans
            } else {
                MhdVariant::MaxOfMeans
            },
            value_scale,
            cyclic,
        }
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    #[test]
    fn identity_symmetry_and_non_negativity(a in curve(), b in curve(), cfg in config()) {
        prop_assert_eq!(mhd_values(&a, &a, &cfg, f64::INFINITY), 0.0);
        let ab = mhd_values(&a, &b, &cfg, f64::INFINITY);
        let ba = mhd_values(&b, &a, &cfg, f64::INFINITY);
        prop_assert!(ab >= 0.0 && ab.is_finite(), "{ab}");
        prop_assert!((ab - ba).abs() <= 1e-12 * ab.max(1.0), "{ab} vs {ba}");
        // The directed means are not symmetric, but both bound ρ as the variant says.
        let (h1, h2) = (directed_mean(&a, &b, &cfg, f64::INFINITY), directed_mean(&b, &a, &cfg, f64::INFINITY));
        let want = match cfg.variant {
            MhdVariant::MaxOfMeans => h1.max(h2),
            MhdVariant::MinOfMeans => h1.min(h2),
        };
        assert_close(ab, want)?;
    }

    #[test]
    fn distinct_curves_are_at_positive_distance(a in curve(), i in 0usize..40, bump in 0.01..0.5f64) {
        let mut b = a.clone();
        b[i] += bump;
        let cfg = DistanceConfig::default();
        prop_assert!(mhd_values(&a, &b, &cfg, f64::INFINITY) > 0.0);
    }
}

fn assert_close(a: f64, b: f64) -> Result<(), TestCaseError> {
    prop_assert!((a - b).abs() <= 1e-12 * a.abs().max(1.0), "{a} vs {b}");
    Ok(())
}
