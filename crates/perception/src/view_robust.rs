//! A view-robust appearance likelihood for the `glsor3d` update: Eq. 7's `p(d | c, v)` blended
//! with the class-level `p(d | c)` of Eq. 5, as a transform of the appearance tables done once
//! per frame (the particle filter's Eq. 6 lookup does not change).
//!
//! Why: far partial views name their class better than their view angle. In the protocol's
//! all-objects map every described view is over 3 m away, and the peak of Eq. 7's row for the
//! true class lies more than 30° from the true view in 68–70 % of them (chair_a median 133–143°
//! off, sofa 101°; `examples/glsor3d_wrong_mode.rs`). Such a peak costs the truth against a
//! wrong mode, and the observation-seeded particles (first frame, augmented MCL) are drawn at
//! the wrong side of the object. The class update, which ignores `v`, did not lock onto those
//! modes. The blend is a mixture: with probability β the descriptor's view angle is
//! misrecognised and it tells only its class.

use objloc_pf::Appearance;

/// `p'(d | c, v) = (1 − β)·p(d | c, v) + β·p(d | c)` on each `glsor3d` row (Eq. 6–7), with the
/// class-level `p(d | c) = max_v p(d | c, v)` of the row: the class update's Eq. 5, the max
/// over stored views, since ρ is interpolated linearly between them and the protocol's views
/// (every 5°) fall on the 1° bins. Views of one class then differ
/// by at most a factor `1/β`, while each class's best view keeps its likelihood, so classes
/// stay as far apart as Eq. 5 sets them. `β = 0` keeps Eq. 7; `β ≥ 1` is Eq. 5; flat rows
/// (no descriptor) stay flat; `class` and `position` tables are left alone.
pub fn blend_class_level(app: &mut Appearance, beta: f64) {
    let Appearance::View { bins, log_p, .. } = app else {
        return;
    };
    if beta.is_nan() || beta <= 0.0 || *bins == 0 {
        return;
    }
    let beta = beta.min(1.0);
    for row in log_p.chunks_mut(*bins) {
        let m = row.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        if !m.is_finite() {
            continue;
        }
        for l in row.iter_mut() {
            *l = m + ((1.0 - beta) * (*l - m).exp() + beta).ln();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn view_table(rows: &[&[f64]]) -> Appearance {
        Appearance::View {
            classes: rows.len(),
            bins: rows[0].len(),
            log_p: rows.iter().flat_map(|r| r.iter().copied()).collect(),
        }
    }

    fn log_p(app: &Appearance) -> &[f64] {
        let Appearance::View { log_p, .. } = app else {
            unreachable!()
        };
        log_p
    }

    #[test]
    fn blend_bounds_the_view_ratio_and_keeps_the_class_level() {
        // One observation, two classes of 4 view bins: class 0 peaked at bin 1, class 1 at -5.
        let mut app = view_table(&[&[-20.0, 0.0, -20.0, -1.0], &[-5.0, -25.0, -25.0, -25.0]]);
        blend_class_level(&mut app, 0.3);
        let l = log_p(&app);
        // Class 0: p' = 0.7·p + 0.3; its peak stays 1, a view e^-20 below rises to ≈ 0.3.
        assert!(l[1].abs() < 1e-12, "{}", l[1]);
        assert!((l[0] - (0.7 * (-20f64).exp() + 0.3).ln()).abs() < 1e-12);
        assert!(
            (l[1] - l[0] - (1.0f64 / 0.3).ln()).abs() < 1e-6,
            "ratio {}",
            l[1] - l[0]
        );
        assert!((l[3] - (0.7 * (-1f64).exp() + 0.3).ln()).abs() < 1e-12);
        // Class 1's best view keeps Eq. 5's -5: the classes stay 5 nats apart at their best.
        assert!((l[4] + 5.0).abs() < 1e-12);
        assert!((l[5] - (-5.0 + (0.7 * (-20f64).exp() + 0.3).ln())).abs() < 1e-12);
    }

    #[test]
    fn blend_limits_are_eq7_and_eq5() {
        let rows: [&[f64]; 2] = [&[-3.0, 0.0, -7.0], &[-2.0, -2.0, -2.0]];
        let mut none = view_table(&rows);
        blend_class_level(&mut none, 0.0);
        assert_eq!(log_p(&none), log_p(&view_table(&rows)), "β = 0 keeps Eq. 7");
        let mut class = view_table(&rows);
        blend_class_level(&mut class, 1.0);
        assert!(
            log_p(&class)[..3].iter().all(|l| l.abs() < 1e-12),
            "β = 1: the row max"
        );
        assert!(
            log_p(&class)[3..].iter().all(|l| (l + 2.0).abs() < 1e-12),
            "flat stays flat"
        );
        let mut table = Appearance::Class {
            classes: 2,
            log_p: vec![0.0, -9.0],
        };
        blend_class_level(&mut table, 0.5);
        assert_eq!(
            table,
            Appearance::Class {
                classes: 2,
                log_p: vec![0.0, -9.0]
            }
        );
    }
}
