//! The nested-dissection elimination order of large views ([`objloc_pvhk::grid_ordering`])
//! factorises the same heat operator as AMD: a full-resolution 640×480 view (over 10 000
//! vertices, where it is used) gives the same temperatures to rounding either way.

use objloc_pvhk::heat::diffuse;
use objloc_pvhk::laplacian::NESTED_DISSECTION_MIN_VERTICES;
use objloc_pvhk::synthetic::{SyntheticCamera, SyntheticObject};
use objloc_pvhk::{LaplaceBeltrami, PartialViewMesh, PvhkConfig, descriptor::reference_vertex};

#[test]
fn nested_dissection_and_amd_give_the_same_heat() {
    let cam = SyntheticCamera {
        width: 640,
        height: 480,
        focal: 525.0,
        ..SyntheticCamera::default()
    };
    let mut cfg = PvhkConfig::default();
    cfg.mesh.max_vertices = None;
    let mesh = PartialViewMesh::from_cloud(&cam.render(&SyntheticObject::chair(), 0.6), &cfg.mesh)
        .unwrap();
    assert!(mesh.vertices.len() >= NESTED_DISSECTION_MIN_VERTICES);
    let nested = LaplaceBeltrami::assemble(&mesh, cfg.heat.mass).unwrap();
    let order = nested
        .elimination_order
        .clone()
        .expect("a large view is dissected");
    let mut seen = order.clone();
    seen.sort_unstable();
    assert!(
        seen.iter().enumerate().all(|(k, &i)| k == i),
        "not a permutation"
    );
    let amd = LaplaceBeltrami {
        elimination_order: None,
        ..nested.clone()
    };
    let source = reference_vertex(&mesh);
    let a = diffuse(&nested, mesh.area(), source, &cfg.heat).unwrap();
    let b = diffuse(&amd, mesh.area(), source, &cfg.heat).unwrap();
    assert_eq!(a.steps, b.steps);
    let max = b.u.iter().copied().fold(0.0, f64::max);
    let worst =
        a.u.iter()
            .zip(&b.u)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
    assert!(
        worst <= 1e-9 * max,
        "nested dissection differs by {worst} (max {max})"
    );
}
