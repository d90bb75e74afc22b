//! The library scan's fast path ([`DescriptorBank::distances`], interleaved and vectorised, AVX2
//! where the CPU has it) and its portable fallback ([`InterleavedBank::distances_portable`])
//! give bit for bit the ρ of the pairwise reference path (`mhd_values` with no cutoff), for
//! every variant, value scale, cyclic or open abscissae, descriptor length and bank size (the
//! last block partly filled), on smooth curves (early stop), noisy ones and curves with
//! outliers (the per-point finish).

use objloc_pvhk::bank_scan::InterleavedBank;
use objloc_pvhk::distance::{DistanceConfig, MhdVariant, mhd_values};
use objloc_pvhk::synthetic::{SyntheticCamera, SyntheticObject};
use objloc_pvhk::{DescriptorBank, Pvhk, PvhkConfig, compute_descriptor};
use proptest::prelude::*;

fn config() -> impl Strategy<Value = DistanceConfig> {
    // Scale 1 exactly takes the scan's one-multiplication-fewer cells.
    let scale = prop_oneof![Just(1.0), 0.2..3.0f64];
    (any::<bool>(), any::<bool>(), scale).prop_map(|(min, cyclic, value_scale)| DistanceConfig {
        variant: if min {
            MhdVariant::MinOfMeans
        } else {
            MhdVariant::MaxOfMeans
        },
        value_scale,
        cyclic,
    })
}

/// A smooth curve with a phase, plus noise of amplitude `noise` and an optional spike.
fn curve(len: usize) -> impl Strategy<Value = Vec<f64>> {
    (
        0.0..6.3f64,
        0.0..0.3f64,
        prop::collection::vec(-1.0..1.0f64, len),
        prop::option::of((0..len, 0.0..1.0f64)),
    )
        .prop_map(move |(phase, noise, jitter, spike)| {
            let mut v: Vec<f64> = (0..len)
                .map(|i| {
                    let s = (i as f64 / len as f64 * 6.3 + phase).sin();
                    (0.5 + 0.4 * s + noise * jitter[i]).clamp(0.0, 1.0)
                })
                .collect();
            if let Some((i, y)) = spike {
                v[i] = y;
            }
            v
        })
}

fn bank_and_query() -> impl Strategy<Value = (Vec<Vec<f64>>, Vec<f64>)> {
    prop::sample::select(vec![1usize, 2, 3, 7, 20, 80])
        .prop_flat_map(|len| (prop::collection::vec(curve(len), 1..21), curve(len)))
}

/// Asserts that the bank's ρ equal the reference path's to the last bit.
fn assert_bitwise(rows: &[Vec<f64>], query: &[f64], cfg: &DistanceConfig) {
    let mut bank = DescriptorBank::new(query.len());
    let mut interleaved = InterleavedBank::new(query.len());
    for r in rows {
        bank.push(&Pvhk { values: r.clone() }).unwrap();
        interleaved.push(r);
    }
    let mut portable = Vec::new();
    interleaved.distances_portable(query, cfg, &mut portable);
    let mut fast = Vec::new();
    bank.distances(
        &Pvhk {
            values: query.to_vec(),
        },
        cfg,
        &mut fast,
    )
    .unwrap();
    assert_eq!(fast.len(), rows.len());
    assert_eq!(portable.len(), rows.len());
    for (k, ((f, p), r)) in fast.iter().zip(&portable).zip(rows).enumerate() {
        let reference = mhd_values(query, r, cfg, f64::INFINITY);
        assert_eq!(
            f.to_bits(),
            reference.to_bits(),
            "row {k}: fast {f} vs reference {reference}"
        );
        assert_eq!(
            p.to_bits(),
            reference.to_bits(),
            "row {k}: portable {p} vs reference {reference}"
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn the_fast_scan_equals_the_reference_bit_for_bit(
        (rows, query) in bank_and_query(),
        cfg in config(),
    ) {
        assert_bitwise(&rows, &query, &cfg);
    }
}

#[test]
fn the_fast_scan_equals_the_reference_on_rendered_views() {
    // Descriptors of real pipelines: a chair and a box from 11 view angles (one full block,
    // one partial), queried by a chair view from another range.
    let cam = SyntheticCamera {
        width: 160,
        height: 120,
        focal: 131.25,
        ..SyntheticCamera::default()
    };
    let cfg = PvhkConfig::default();
    let rows: Vec<Vec<f64>> = [
        SyntheticObject::chair(),
        SyntheticObject::cuboid(0.8, 0.4, 0.5),
    ]
    .iter()
    .flat_map(|o| (0..11).map(move |k| (o, f64::from(k) * 0.57)))
    .map(|(o, v)| compute_descriptor(&cam.render(o, v), &cfg).unwrap().values)
    .collect();
    let query_cam = SyntheticCamera {
        distance: 1.8,
        ..cam
    };
    let query = compute_descriptor(&query_cam.render(&SyntheticObject::chair(), 1.1), &cfg)
        .unwrap()
        .values;
    for cyclic in [false, true] {
        for variant in [MhdVariant::MaxOfMeans, MhdVariant::MinOfMeans] {
            let dist = DistanceConfig {
                variant,
                cyclic,
                ..DistanceConfig::default()
            };
            assert_bitwise(&rows, &query, &dist);
        }
    }
}

#[test]
fn a_far_outlier_takes_the_per_point_finish_and_stays_exact() {
    // One sample of the query at the opposite end of the value range: its row settles only
    // after ~L diagonals while every other row settles at once.
    let flat: Vec<f64> = (0..80)
        .map(|i| 0.5 + 0.01 * (i as f64 * 0.3).sin())
        .collect();
    let mut query = flat.clone();
    query[40] = 1.0;
    let rows: Vec<Vec<f64>> = (0..9)
        .map(|k| flat.iter().map(|v| v + 0.001 * f64::from(k)).collect())
        .collect();
    assert_bitwise(&rows, &query, &DistanceConfig::default());
}
