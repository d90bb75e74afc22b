//! PVHK descriptors of ray-cast views: typed errors, symmetry, smoothness in the view angle.

mod common;
use common::flat_cloud;
use objloc_pvhk::synthetic::{SyntheticCamera, SyntheticObject};
use objloc_pvhk::{
    DistanceConfig, OrganizedCloud, Pvhk, PvhkConfig, PvhkError, UnorganizedCloud,
    compute_descriptor, rho,
};

fn deg(d: f64) -> f64 {
    d.to_radians()
}

fn reversed(d: &Pvhk) -> Pvhk {
    let l = d.values.len();
    Pvhk {
        values: (0..l).map(|k| d.values[(l - k) % l]).collect(),
    }
}

#[test]
fn descriptors_have_l_values_normalised_by_their_maximum() {
    let d = compute_descriptor(
        &SyntheticCamera::default().render(&SyntheticObject::chair(), 0.4),
        &PvhkConfig::default(),
    )
    .unwrap();
    assert_eq!(d.values.len(), 80);
    let max = d.values.iter().copied().fold(0.0, f64::max);
    assert!((max - 1.0).abs() < 1e-12);
    assert!(d.values.iter().all(|&x| (0.0..=1.0).contains(&x)));
}

#[test]
fn bad_views_are_typed_errors() {
    let cfg = PvhkConfig::default();
    let empty = flat_cloud(20, 20, 0.01, 1.0, |_, _| false);
    assert!(matches!(
        compute_descriptor(&empty, &cfg),
        Err(PvhkError::EmptyView)
    ));
    let single = flat_cloud(20, 20, 0.01, 1.0, |x, y| x == 0.0 && y == 0.0);
    assert!(matches!(
        compute_descriptor(&single, &cfg),
        Err(PvhkError::TooFewVertices { vertices: 0, .. })
    ));
    let mut depth = vec![0.0f32; 16];
    depth[5] = f32::NAN;
    assert!(matches!(
        OrganizedCloud::from_depth(&depth, 4, 4, 500.0, 500.0, 2.0, 2.0),
        Err(PvhkError::NonFiniteDepth { u: 1, v: 1 })
    ));
    assert!(matches!(
        OrganizedCloud::from_depth(&depth, 5, 4, 500.0, 500.0, 2.0, 2.0),
        Err(PvhkError::DimensionMismatch { .. })
    ));
    let touching = flat_cloud(20, 20, 0.01, 1.0, |x, _| x > -0.02);
    assert!(matches!(
        compute_descriptor(&touching, &cfg),
        Err(PvhkError::TouchesBorder { .. })
    ));
    let lenient = PvhkConfig {
        reject_border_views: false,
        ..cfg.clone()
    };
    assert!(compute_descriptor(&touching, &lenient).is_ok());
    let bad_l = PvhkConfig {
        boundary_points: 1,
        ..cfg
    };
    assert!(matches!(
        compute_descriptor(&touching, &bad_l),
        Err(PvhkError::InvalidConfig(_))
    ));
}

#[test]
fn symmetric_views_give_the_same_descriptor_up_to_the_boundary_order() {
    let cam = SyntheticCamera::default();
    let cfg = PvhkConfig::default();
    let dist = DistanceConfig::default();
    let box_ = SyntheticObject::cuboid(0.8, 0.4, 0.5);
    let d = |v: f64| compute_descriptor(&cam.render(&box_, v), &cfg).unwrap();
    // Two-fold symmetry: v and v + 180° are the same image, hence the same descriptor.
    let (a, b) = (d(deg(30.0)), d(deg(210.0)));
    assert!(
        a.values
            .iter()
            .zip(&b.values)
            .all(|(x, y)| (x - y).abs() < 1e-9)
    );
    // Mirror symmetry: the view from −v is the mirror image; counter-clockwise becomes clockwise.
    let far = rho(&a, &d(deg(75.0)), &dist);
    let mirror = rho(&reversed(&a), &d(deg(-30.0)), &dist);
    eprintln!("box: ρ(mirror, reversed) = {mirror:.4}, ρ(30°, 75°) = {far:.4}");
    assert!(mirror < 0.2 * far, "mirror {mirror} vs far {far}");
    // A cylinder looks the same from everywhere.
    let can = SyntheticObject::cylinder(0.15, 0.6);
    let c0 = compute_descriptor(&cam.render(&can, 0.0), &cfg).unwrap();
    let c1 = compute_descriptor(&cam.render(&can, 2.1), &cfg).unwrap();
    // The images agree up to rounding, which may flip ties between equal diagonals on the caps.
    let can_rho = rho(&c0, &c1, &dist);
    eprintln!("cylinder: ρ(0°, 120°) = {can_rho:.2e}");
    assert!(can_rho < 0.1 * far, "{can_rho}");
}

#[test]
fn chair_descriptors_change_smoothly_with_the_view_angle() {
    let cam = SyntheticCamera::default();
    let cfg = PvhkConfig::default();
    let dist = DistanceConfig::default();
    let chair = SyntheticObject::chair();
    let n = 36;
    let views: Vec<Pvhk> = (0..n)
        .map(|k| compute_descriptor(&cam.render(&chair, deg(10.0 * k as f64)), &cfg).unwrap())
        .collect();
    // Medians: where a leg joins or leaves the outline the descriptor jumps (a real topology
    // event, seen in the distance-matrix figure as a cross), which must not dominate.
    let median_at = |step: usize| {
        let mut r: Vec<f64> = (0..n)
            .map(|i| rho(&views[i], &views[(i + step) % n], &dist))
            .collect();
        r.sort_by(f64::total_cmp);
        r[n / 2]
    };
    let (near, far) = (median_at(1), median_at(9));
    eprintln!(
        "chair: median ρ at 10° = {near:.4}, at 30° = {:.4}, at 90° = {far:.4}",
        median_at(3)
    );
    // Measured: 0.052 vs 0.105 with θ_max = 85°, 0.065 vs 0.113 with the default 88° (which
    // recognises the real meshes better); a view-independent descriptor would give a ratio of 1.
    assert!(near < 0.7 * far, "near {near} far {far}");
}

#[test]
fn an_unorganized_copy_of_a_view_gives_nearly_the_same_descriptor() {
    let cam = SyntheticCamera::default();
    let cfg = PvhkConfig::default();
    let organized = cam.render(&SyntheticObject::chair(), deg(40.0));
    let cloud = UnorganizedCloud {
        points: organized.points.iter().flatten().copied().collect(),
    };
    let projected = cloud.to_organized(None).unwrap();
    let a = compute_descriptor(&organized, &cfg).unwrap();
    let b = compute_descriptor(&projected, &cfg).unwrap();
    let other =
        compute_descriptor(&cam.render(&SyntheticObject::chair(), deg(100.0)), &cfg).unwrap();
    let (same, diff) = (
        rho(&a, &b, &DistanceConfig::default()),
        rho(&a, &other, &DistanceConfig::default()),
    );
    eprintln!(
        "unorganized: ρ(organized, projected) = {same:.4}; ρ(40°, 100°) = {diff:.4}; grid {}×{}",
        projected.width, projected.height
    );
    assert!(same < 0.5 * diff);
}
