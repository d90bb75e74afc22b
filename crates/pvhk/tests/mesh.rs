//! Partial-view meshing: grid triangulation, discontinuity cuts, largest component, decimation.

mod common;
use common::{flat_cloud, full_mesh};
use objloc_pvhk::synthetic::{SyntheticCamera, SyntheticObject};
use objloc_pvhk::{MeshConfig, OrganizedCloud, PartialViewMesh};

#[test]
fn a_full_rectangle_gives_two_triangles_per_pixel_block() {
    let cloud = flat_cloud(12, 9, 0.01, 1.0, |_, _| true);
    let m = full_mesh(&cloud);
    assert_eq!(m.vertices.len(), 12 * 9);
    assert_eq!(m.triangles.len(), 2 * 11 * 8);
    assert!((m.area() - 0.11 * 0.08).abs() < 1e-12, "area {}", m.area());
}

#[test]
fn triangles_face_the_sensor() {
    let cloud = SyntheticCamera::default().render(&SyntheticObject::chair(), 0.7);
    let m = full_mesh(&cloud);
    for t in &m.triangles {
        let [a, b, c] = t.map(|k| m.vertices[k]);
        let (e1, e2) = (
            [b[0] - a[0], b[1] - a[1], b[2] - a[2]],
            [c[0] - a[0], c[1] - a[1], c[2] - a[2]],
        );
        let n = [
            e1[1] * e2[2] - e1[2] * e2[1],
            e1[2] * e2[0] - e1[0] * e2[2],
            e1[0] * e2[1] - e1[1] * e2[0],
        ];
        assert!(
            n[0] * a[0] + n[1] * a[1] + n[2] * a[2] < 0.0,
            "triangle {t:?} faces away"
        );
    }
}

#[test]
fn a_depth_step_splits_the_view_and_the_larger_piece_is_kept() {
    // Left 8 columns at 1 m, right 4 columns at 1.5 m: a 50 cm jump between neighbours.
    let (w, h) = (12, 6);
    let points = (0..w * h)
        .map(|i| {
            let (u, v) = (i % w, i / w);
            let z = if u < 8 { 1.0 } else { 1.5 };
            Some([
                (u as f64 - 6.0) * 0.002 * z,
                (v as f64 - 3.0) * 0.002 * z,
                z,
            ])
        })
        .collect();
    let cloud = OrganizedCloud::from_points(points, w, h).unwrap();
    let m = full_mesh(&cloud);
    assert_eq!(m.vertices.len(), 8 * 6);
    assert!(m.pixels.iter().all(|p| p[0] < 8.0));
}

#[test]
fn a_slanted_but_continuous_surface_is_not_cut() {
    // A plane at 70° to the rays: depth grows by 2.7 footprints per pixel, well under the 85° bound.
    let (w, h, f) = (40, 30, 300.0);
    let slope = 70f64.to_radians().tan();
    let points = (0..w * h)
        .map(|i| {
            let (u, v) = ((i % w) as f64 - 20.0, (i / w) as f64 - 15.0);
            // Ray (u/f, v/f, 1) meets z = 2 + slope·x.
            let z = 2.0 / (1.0 - slope * u / f);
            Some([u / f * z, v / f * z, z])
        })
        .collect();
    let m = full_mesh(&OrganizedCloud::from_points(points, w, h).unwrap());
    assert_eq!(m.triangles.len(), 2 * 39 * 29);
}

#[test]
fn a_chair_seen_at_two_metres_stays_together_where_a_fixed_footprint_sized_cut_loses_grazing_surfaces()
 {
    let cam = SyntheticCamera {
        width: 640,
        height: 480,
        focal: 525.0,
        ..SyntheticCamera::default()
    };
    let cloud = cam.render(&SyntheticObject::chair(), 0.5);
    let valid = cloud.valid_count();
    let ours = full_mesh(&cloud);
    // Legs seen through gaps are separate pieces in the image anyway; the seat, back and
    // front legs must stay together.
    assert!(
        ours.vertices.len() as f64 > 0.8 * valid as f64,
        "{} of {valid}",
        ours.vertices.len()
    );
    // At 1 m camera height the seat and back are seen at grazing angles: a fixed cut on the
    // 3D edge length at 4 mm (about a footprint at 2 m) loses most of the surface.
    let fixed = MeshConfig {
        max_edge_m: Some(0.004),
        max_incidence_deg: 90.0,
        max_vertices: None,
        stride: 1,
    };
    let cut = PartialViewMesh::from_cloud(&cloud, &fixed).unwrap();
    assert!(
        (cut.vertices.len() as f64) < 0.9 * ours.vertices.len() as f64,
        "{} vs {}",
        cut.vertices.len(),
        ours.vertices.len()
    );
}

#[test]
fn decimation_caps_the_vertex_count() {
    let cam = SyntheticCamera {
        width: 640,
        height: 480,
        focal: 525.0,
        ..SyntheticCamera::default()
    };
    let cloud = cam.render(&SyntheticObject::cuboid(0.8, 0.5, 0.6), 0.3);
    let cfg = MeshConfig {
        max_vertices: Some(3000),
        ..MeshConfig::default()
    };
    let m = PartialViewMesh::from_cloud(&cloud, &cfg).unwrap();
    assert!(m.stride >= 2, "stride {}", m.stride);
    assert!(
        m.vertices.len() <= 3000 + 3000 / 5,
        "{} vertices",
        m.vertices.len()
    );
    assert!(
        m.pixels
            .iter()
            .all(|p| (p[0] as usize).is_multiple_of(m.stride)
                && (p[1] as usize).is_multiple_of(m.stride))
    );
}

#[test]
fn bad_inputs_are_typed_errors() {
    let empty = flat_cloud(5, 5, 0.01, 1.0, |_, _| false);
    assert!(matches!(
        PartialViewMesh::from_cloud(&empty, &MeshConfig::default()),
        Err(objloc_pvhk::PvhkError::EmptyView)
    ));
    let mut nan = flat_cloud(5, 5, 0.01, 1.0, |_, _| true);
    nan.points[7] = Some([0.0, f64::NAN, 1.0]);
    assert!(matches!(
        PartialViewMesh::from_cloud(&nan, &MeshConfig::default()),
        Err(objloc_pvhk::PvhkError::NonFiniteDepth { u: 2, v: 1 })
    ));
    let bad = MeshConfig {
        stride: 0,
        ..MeshConfig::default()
    };
    assert!(PartialViewMesh::from_cloud(&flat_cloud(5, 5, 0.01, 1.0, |_, _| true), &bad).is_err());
}
