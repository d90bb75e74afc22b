//! The cotangent operator and implicit-Euler heat against analytic results.

mod common;
use common::{flat_cloud, full_mesh};
use objloc_pvhk::heat::{HeatConfig, StopRule, diffuse, min_over_mean};
use objloc_pvhk::{LaplaceBeltrami, MassLumping};

fn nearest_to_origin(m: &objloc_pvhk::PartialViewMesh) -> usize {
    let r2 = |p: &[f64; 3]| p[0] * p[0] + p[1] * p[1];
    (0..m.vertices.len())
        .min_by(|&a, &b| r2(&m.vertices[a]).total_cmp(&r2(&m.vertices[b])))
        .unwrap()
}

#[test]
fn the_laplacian_kills_constants_and_linear_functions_inside_a_flat_patch() {
    let m = full_mesh(&flat_cloud(15, 13, 0.01, 1.0, |x, y| {
        x * x + 0.7 * y * y < 0.004
    }));
    let ops = LaplaceBeltrami::assemble(&m, MassLumping::Barycentric).unwrap();
    let ones = vec![1.0; m.vertices.len()];
    assert!(ops.apply_stiffness(&ones).iter().all(|x| x.abs() < 1e-12));
    let lin: Vec<f64> = m.vertices.iter().map(|p| 2.0 * p[0] - 3.0 * p[1]).collect();
    let l_lin = ops.apply_stiffness(&lin);
    let boundary = objloc_pvhk::boundary::outer_boundary(&m).unwrap().vertices;
    for (i, x) in l_lin.iter().enumerate() {
        if !boundary.contains(&i) {
            assert!(x.abs() < 1e-12, "vertex {i}: {x}");
        }
    }
    // Symmetry and positive semi-definiteness on a quadratic: xᵀ L x = ∫|∇x|² = area·|∇|².
    let l = ops.stiffness.as_ref();
    let dense = l.to_dense();
    assert!(
        (0..dense.nrows())
            .all(|i| (0..dense.ncols()).all(|j| (dense[(i, j)] - dense[(j, i)]).abs() < 1e-12))
    );
    let energy: f64 = lin.iter().zip(&l_lin).map(|(a, b)| a * b).sum();
    assert!(
        (energy - m.area() * 13.0).abs() < 1e-9 * energy.abs().max(1.0),
        "{energy} vs {}",
        m.area() * 13.0
    );
}

#[test]
fn both_lumpings_sum_to_the_area() {
    let m = full_mesh(&flat_cloud(21, 21, 0.01, 1.0, |x, y| x * x + y * y < 0.009));
    for lumping in [MassLumping::Barycentric, MassLumping::Voronoi] {
        let ops = LaplaceBeltrami::assemble(&m, lumping).unwrap();
        let total: f64 = ops.mass.iter().sum();
        assert!(
            (total - m.area()).abs() < 1e-12,
            "{lumping:?}: {total} vs {}",
            m.area()
        );
        assert!(ops.mass.iter().all(|&x| x > 0.0));
    }
}

#[test]
fn heat_on_a_flat_disc_matches_the_analytic_kernel_away_from_the_boundary() {
    // Unit disc, pitch 2 cm (≈ 7 850 vertices); t = 0.01 m² gives a kernel of width √(2t) ≈ 0.14,
    // seven widths away from the rim, so the disc is effectively the plane.
    let h = 0.02;
    let m = full_mesh(&flat_cloud(103, 103, h, 1.0, |x, y| x * x + y * y <= 1.0));
    let ops = LaplaceBeltrami::assemble(&m, MassLumping::Barycentric).unwrap();
    let t = 0.01;
    let cfg = HeatConfig {
        stop: StopRule::FixedTime { t },
        fixed_steps: 100,
        ..HeatConfig::default()
    };
    let sol = diffuse(&ops, m.area(), nearest_to_origin(&m), &cfg).unwrap();
    let heat_mass: f64 = sol.u.iter().zip(&ops.mass).map(|(u, m)| u * m).sum();
    assert!(
        (heat_mass - 1.0).abs() < 1e-6,
        "heat is conserved: {heat_mass}"
    );
    let kernel = |r2: f64| (-r2 / (4.0 * t)).exp() / (4.0 * std::f64::consts::PI * t);
    let (mut err2, mut ref2) = (0.0, 0.0);
    for (p, u) in m.vertices.iter().zip(&sol.u) {
        let r2 = p[0] * p[0] + p[1] * p[1];
        if r2 < 0.3f64.powi(2) && r2 > (2.0 * h).powi(2) {
            err2 += (u - kernel(r2)).powi(2);
            ref2 += kernel(r2).powi(2);
        }
    }
    let rel = (err2 / ref2).sqrt();
    eprintln!(
        "disc heat kernel: relative L2 error {rel:.4} over 2h < r < 0.3 ({} vertices)",
        m.vertices.len()
    );
    // 100 implicit steps carry a ~1/(2·100) time-discretisation error; the grid adds O(h²/t).
    assert!(rel < 0.03, "relative L2 error {rel}");
    // And a coarse chain must be visibly worse: the check can fail.
    let coarse = HeatConfig {
        fixed_steps: 2,
        ..cfg
    };
    let sol2 = diffuse(&ops, m.area(), nearest_to_origin(&m), &coarse).unwrap();
    let err_c: f64 = m
        .vertices
        .iter()
        .zip(&sol2.u)
        .map(|(p, u)| {
            let r2 = p[0] * p[0] + p[1] * p[1];
            if r2 < 0.09 && r2 > (2.0 * h).powi(2) {
                (u - kernel(r2)).powi(2)
            } else {
                0.0
            }
        })
        .sum();
    assert!((err_c / ref2).sqrt() > 2.0 * rel);
}

#[test]
fn the_stopping_rule_stops_at_the_first_time_every_vertex_is_warm() {
    let m = full_mesh(&flat_cloud(41, 21, 0.01, 1.0, |_, _| true));
    let ops = LaplaceBeltrami::assemble(&m, MassLumping::Barycentric).unwrap();
    let src = nearest_to_origin(&m);
    let cfg = HeatConfig::default();
    let sol = diffuse(&ops, m.area(), src, &cfg).unwrap();
    assert!(sol.reached);
    let ratio = min_over_mean(&sol.u);
    // The crossing is interpolated between two steps: the ratio sits at θ up to the blend's nonlinearity.
    assert!((ratio - 0.1).abs() < 0.01, "min/mean = {ratio}");
    // A fixed t well before the stopping time is still cold somewhere.
    let early = HeatConfig {
        stop: StopRule::FixedTime { t: 0.3 * sol.t },
        ..cfg.clone()
    };
    assert!(min_over_mean(&diffuse(&ops, m.area(), src, &early).unwrap().u) < 0.1);
    // Heat from the centre of a 4:2 rectangle reaches the far corners last.
    let corner = (0..m.vertices.len())
        .min_by(|&a, &b| sol.u[a].total_cmp(&sol.u[b]))
        .unwrap();
    let p = m.vertices[corner];
    assert!(
        (p[0].abs() - 0.2).abs() < 1e-9 && (p[1].abs() - 0.1).abs() < 1e-9,
        "coldest at {p:?}"
    );
}

#[test]
fn invalid_heat_parameters_are_errors() {
    let m = full_mesh(&flat_cloud(6, 6, 0.01, 1.0, |_, _| true));
    let ops = LaplaceBeltrami::assemble(&m, MassLumping::Barycentric).unwrap();
    let bad = HeatConfig {
        stop: StopRule::MinOverMean { theta: 1.5 },
        ..HeatConfig::default()
    };
    assert!(diffuse(&ops, m.area(), 0, &bad).is_err());
    assert!(diffuse(&ops, m.area(), 10_000, &HeatConfig::default()).is_err());
    let mut op = objloc_pvhk::heat::HeatOperator::new(&ops, 1e-4).unwrap();
    assert!(op.first_step(10_000).is_err());
    assert!(op.step(&mut [1.0, 2.0]).is_err());
    let neg = HeatConfig {
        stop: StopRule::FixedTime { t: -1.0 },
        ..HeatConfig::default()
    };
    assert!(diffuse(&ops, m.area(), 0, &neg).is_err());
}
