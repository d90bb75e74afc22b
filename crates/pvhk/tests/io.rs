//! Inputs: depth back-projection, PLY and PCD partial views, figures.

use objloc_pvhk::cloud_io::{read_pcd_cloud, read_ply_cloud};
use objloc_pvhk::synthetic::{SyntheticCamera, SyntheticObject};
use objloc_pvhk::{
    DistanceConfig, OrganizedCloud, PvhkConfig, build_model, compute_descriptor, rho,
};

#[test]
fn depth_pixels_back_project_through_the_pinhole() {
    let depth = [0.0f32, 2.0, 0.0, 0.0, 0.0, 1.5];
    let c = OrganizedCloud::from_depth(&depth, 3, 2, 100.0, 200.0, 1.0, 0.5).unwrap();
    assert_eq!(c.valid_count(), 2);
    assert_eq!(c.at(1, 0), Some([0.0, -0.5 * 2.0 / 200.0, 2.0]));
    assert_eq!(c.at(2, 1), Some([1.5 / 100.0, 0.5 * 1.5 / 200.0, 1.5]));
    assert!(OrganizedCloud::from_depth(&depth, 3, 2, 0.0, 200.0, 1.0, 0.5).is_err());
}

#[test]
fn a_ray_cast_view_round_trips_through_a_depth_image() {
    let cam = SyntheticCamera::default();
    let view = cam.render(&SyntheticObject::chair(), 0.3);
    let depth: Vec<f32> = view
        .points
        .iter()
        .map(|p| p.map_or(0.0, |p| p[2] as f32))
        .collect();
    let [cx, cy] = cam.principal_point();
    let back =
        OrganizedCloud::from_depth(&depth, cam.width, cam.height, cam.focal, cam.focal, cx, cy)
            .unwrap();
    let cfg = PvhkConfig::default();
    let (a, b) = (
        compute_descriptor(&view, &cfg).unwrap(),
        compute_descriptor(&back, &cfg).unwrap(),
    );
    // f32 depth rounding only.
    assert!(rho(&a, &b, &DistanceConfig::default()) < 5e-3);
}

fn chair_points() -> Vec<[f64; 3]> {
    SyntheticCamera::default()
        .render(&SyntheticObject::chair(), 0.3)
        .points
        .into_iter()
        .flatten()
        .collect()
}

#[test]
fn ply_vertices_are_read_as_an_unorganized_view() {
    let pts = chair_points();
    let mut text = format!(
        "ply\nformat ascii 1.0\nelement vertex {}\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\nend_header\n",
        pts.len()
    );
    for p in &pts {
        text.push_str(&format!(
            "{} {} {} 7\n",
            p[0] as f32, p[1] as f32, p[2] as f32
        ));
    }
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("view.ply");
    std::fs::write(&path, text).unwrap();
    let cloud = read_ply_cloud(&path).unwrap();
    assert_eq!(cloud.points.len(), pts.len());
    assert!((cloud.points[10][2] - pts[10][2]).abs() < 1e-6);
    let d = compute_descriptor(&cloud.to_organized(None).unwrap(), &PvhkConfig::default()).unwrap();
    assert_eq!(d.values.len(), 80);
    std::fs::write(
        &path,
        "ply\nformat ascii 1.0\nelement vertex 5\nproperty float x\nend_header\n1\n",
    )
    .unwrap();
    assert!(read_ply_cloud(&path).is_err());
}

#[test]
fn pcd_ascii_and_binary_give_the_same_points_and_nan_points_are_skipped() {
    let pts = &chair_points()[..200];
    let header = |data: &str, n: usize| {
        format!(
            "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH {n}\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {n}\nDATA {data}\n"
        )
    };
    let dir = tempfile::tempdir().unwrap();
    let mut ascii = header("ascii", pts.len() + 1);
    for p in pts {
        ascii.push_str(&format!(
            "{} {} {}\n",
            p[0] as f32, p[1] as f32, p[2] as f32
        ));
    }
    ascii.push_str("nan nan nan\n");
    let a = dir.path().join("a.pcd");
    std::fs::write(&a, ascii).unwrap();
    let mut binary = header("binary", pts.len()).into_bytes();
    for p in pts {
        for c in p {
            binary.extend_from_slice(&(*c as f32).to_le_bytes());
        }
    }
    let b = dir.path().join("b.pcd");
    std::fs::write(&b, binary).unwrap();
    let (ca, cb) = (read_pcd_cloud(&a).unwrap(), read_pcd_cloud(&b).unwrap());
    assert_eq!(ca.points.len(), pts.len());
    assert_eq!(ca, cb);
    std::fs::write(&a, "not a pcd").unwrap();
    assert!(read_pcd_cloud(&a).is_err());
}

#[test]
fn the_model_figure_has_one_band_of_rows_per_view() {
    let cam = SyntheticCamera::default();
    let views: Vec<(f64, _)> = (0..8)
        .map(|k| {
            (
                k as f64 * 0.785,
                cam.render(&SyntheticObject::chair(), k as f64 * 0.785),
            )
        })
        .collect();
    let model = build_model(
        "chair",
        1,
        &views,
        &PvhkConfig::default(),
        &DistanceConfig::default(),
    )
    .unwrap();
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("chair.png");
    objloc_pvhk::write_model_image(&model, &p).unwrap();
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&p).unwrap()));
    let reader = decoder.read_info().unwrap();
    let info = reader.info();
    // 80 columns × 5 px, 8 rows × 16 px (cells are capped at 16 px).
    assert_eq!((info.width, info.height), (400, 128));
    objloc_pvhk::write_distance_matrix_image(&model, &dir.path().join("d.png")).unwrap();
}

#[test]
fn the_real_binary_ply_meshes_read_as_vertex_clouds() {
    let dir = std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/meshes"
    ));
    if !dir.exists() {
        eprintln!("skipped: ../shared/data not present");
        return;
    }
    // Binary little-endian, float x y z plus double s t per vertex (trimesh exports).
    let chair = read_ply_cloud(&dir.join("ChairA_01.ply")).unwrap();
    assert_eq!(chair.points.len(), 1649);
    let top = chair
        .points
        .iter()
        .map(|p| p[2])
        .fold(f64::NEG_INFINITY, f64::max);
    let bottom = chair
        .points
        .iter()
        .map(|p| p[2])
        .fold(f64::INFINITY, f64::min);
    assert!(
        (top - 0.913).abs() < 1e-3 && bottom.abs() < 1e-6,
        "z range {bottom} … {top}"
    );
}

/// A dense unorganized cloud (100 489 points, a sensor's full-resolution view of a large
/// object) is gridded, meshed at a stride above 1 and described; its virtual grid has no image
/// border, so it is never refused as "touching the border" (it was, above ~20 000 points).
#[test]
fn a_dense_unorganized_cloud_is_described_not_refused_at_the_border() {
    use objloc_pvhk::UnorganizedCloud;
    let n = 317;
    let mut points = Vec::with_capacity(n * n);
    for j in 0..n {
        for i in 0..n {
            let (x, y) = (
                -0.4 + 0.8 * i as f64 / (n - 1) as f64,
                -0.3 + 0.6 * j as f64 / (n - 1) as f64,
            );
            // A bump on a slanted board, 2 m in front of the camera.
            let z = 2.0 + 0.3 * y - 0.15 * (-(x * x + y * y) / 0.02).exp();
            points.push([x, y, z]);
        }
    }
    assert!(points.len() > 100_000);
    let cloud = UnorganizedCloud { points }.to_organized(None).unwrap();
    let cfg = PvhkConfig::default();
    let d = compute_descriptor(&cloud, &cfg).expect("a dense cloud is described");
    assert!(d.values.iter().all(|v| v.is_finite()));
    assert!(d.values.iter().any(|&v| v > 0.0));
}
