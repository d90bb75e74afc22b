//! Property tests: the permanent of Eq. 5 against brute force over every injective assignment,
//! and systematic resampling without bias.

use objloc_pf::Particles;
use objloc_pf::assignment_permanent::{Association, joint_likelihood, log_joint_likelihood};
use objloc_pf::resampling::resample_systematic_count;
use proptest::prelude::*;

/// Σ over injective γ: rows → cols of Π_n a[n][γ_n], by recursion over the rows.
fn brute_permanent(a: &[f64], rows: usize, cols: usize) -> f64 {
    fn go(a: &[f64], r: usize, rows: usize, cols: usize, used: &mut Vec<bool>) -> f64 {
        if r == rows {
            return 1.0;
        }
        let mut s = 0.0;
        for k in 0..cols {
            if !used[k] {
                used[k] = true;
                s += a[r * cols + k] * go(a, r + 1, rows, cols, used);
                used[k] = false;
            }
        }
        s
    }
    go(a, 0, rows, cols, &mut vec![false; cols])
}

/// A rows × cols matrix of likelihoods with some exact zeros (gated-out pairs).
fn matrix() -> impl Strategy<Value = (usize, usize, Vec<f64>)> {
    (1usize..=4, 1usize..=6).prop_flat_map(|(rows, cols)| {
        let entry = prop_oneof![1 => Just(0.0), 3 => 0.0..2.0f64];
        (
            Just(rows),
            Just(cols),
            proptest::collection::vec(entry, rows * cols),
        )
    })
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1e-300)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn the_exact_methods_equal_the_brute_force_permanent((rows, cols, a) in matrix()) {
        let want = brute_permanent(&a, rows, cols);
        for method in [Association::Enumerate, Association::ColumnSweep, Association::Auto] {
            let got = joint_likelihood(&a, rows, cols, method, &mut Vec::new());
            prop_assert!(close(got, want), "{method:?}: {got} vs {want}");
        }
        let log_a: Vec<f64> = a.iter().map(|v| v.ln()).collect();
        let log = log_joint_likelihood(&log_a, rows, cols, Association::Auto, &mut Vec::new());
        if want > 0.0 {
            prop_assert!((log - want.ln()).abs() < 1e-9, "{log} vs {}", want.ln());
        } else {
            prop_assert_eq!(log, f64::NEG_INFINITY);
        }
    }

    #[test]
    fn the_permanent_is_invariant_to_reordering_rows_and_columns(
        (rows, cols, a) in matrix(), rshift in 0usize..4, cshift in 0usize..6,
    ) {
        let permuted: Vec<f64> = (0..rows * cols)
            .map(|i| {
                let (r, c) = (i / cols, i % cols);
                a[((r + rshift) % rows) * cols + (c + cshift) % cols]
            })
            .collect();
        let p = joint_likelihood(&a, rows, cols, Association::Auto, &mut Vec::new());
        let q = joint_likelihood(&permuted, rows, cols, Association::Auto, &mut Vec::new());
        prop_assert!(close(p, q), "{p} vs {q}");
    }

    #[test]
    fn systematic_resampling_keeps_each_count_within_one_of_its_expectation_and_is_unbiased(
        weights in proptest::collection::vec(0.0..1.0f64, 1..40), count in 1usize..60,
    ) {
        let total: f64 = weights.iter().sum();
        prop_assume!(total > 1e-6);
        let n = weights.len();
        let offsets = 400;
        let mut mean = vec![0.0; n];
        for k in 0..offsets {
            let mut p = Particles::with_len(n);
            for (j, w) in weights.iter().enumerate() {
                p.x[j] = j as f64;
                p.weight[j] = *w;
            }
            resample_systematic_count(&mut p, count, (k as f64 + 0.5) / offsets as f64);
            prop_assert_eq!(p.len(), count);
            let mut counts = vec![0usize; n];
            for x in &p.x {
                counts[*x as usize] += 1;
            }
            for j in 0..n {
                let expected = count as f64 * weights[j] / total;
                prop_assert!(
                    (counts[j] as f64 - expected).abs() < 1.0 + 1e-9,
                    "particle {j}: {} copies, expected {expected}", counts[j]
                );
                mean[j] += counts[j] as f64 / offsets as f64;
            }
        }
        // Over the comb's offset u ~ U[0, 1), E[count_j] = count · w_j exactly; the midpoint
        // grid of 400 offsets is within 1/400 of it (a count changes at most twice in u).
        for j in 0..n {
            let expected = count as f64 * weights[j] / total;
            prop_assert!((mean[j] - expected).abs() <= 1.0 / offsets as f64 + 1e-9,
                "particle {j}: mean {} vs {expected}", mean[j]);
        }
    }
}
