//! `objloc segment --dataset DIR --ply OUT`: every partial view that segmentation cuts from a
//! frames dataset's depth PNGs is written as a PLY point cloud, which objloc's own cloud reader
//! (the one `recognize --view` uses) reads back.

#[allow(dead_code)] // Only objloc_ok() is used here.
mod common;
#[allow(dead_code)] // CLASSES serves the model-building tests only.
mod small_world;

use objloc_pvhk::cloud_io::read_ply_cloud;

#[test]
fn segmented_views_of_a_frames_dataset_read_back_as_point_clouds() {
    let dir = tempfile::tempdir().unwrap();
    let p = |s: &str| dir.path().join(s).display().to_string();
    let world = small_world::write_world(dir.path()).display().to_string();
    common::objloc_ok(&[
        "simulate",
        "--world",
        &world,
        "--depth-camera",
        "--frames",
        "--scale",
        "0.25",
        "--camera-height",
        "1.2",
        "--camera-tilt",
        "0.35",
        "--seed",
        "2",
        "--out",
        &p("ds"),
        "--quiet",
    ]);
    let out = common::objloc_ok(&[
        "segment",
        "--dataset",
        &p("ds"),
        "--min-pixels",
        "40",
        "--ply",
        &p("views"),
        "--json",
    ]);
    let report: serde_json::Value = serde_json::from_slice(&out).unwrap();
    let frames = report["frames"].as_array().unwrap();
    assert!(frames.len() > 20, "{} frames", frames.len());
    let mut clouds = 0;
    for frame in frames {
        let stem = std::path::Path::new(frame["depth"].as_str().unwrap())
            .file_stem()
            .unwrap()
            .to_string_lossy()
            .into_owned();
        for view in frame["views"].as_array().unwrap() {
            let file = std::path::PathBuf::from(view["ply"].as_str().unwrap());
            // The documented name: <frame>_segment<NNN>.ply.
            let segment = view["segment"].as_u64().unwrap();
            assert_eq!(
                file.file_name().unwrap().to_string_lossy(),
                format!("{stem}_segment{segment:03}.ply")
            );
            let cloud = read_ply_cloud(&file).unwrap();
            assert_eq!(cloud.points.len() as u64, view["pixels"].as_u64().unwrap());
            assert!(cloud.points.iter().flatten().all(|c| c.is_finite()));
            // Robot frame, z up: the views stand on the floor, in front of the camera.
            let n = cloud.points.len() as f64;
            let mean_x = cloud.points.iter().map(|q| q[0]).sum::<f64>() / n;
            assert!(mean_x > 0.3, "{file:?}: mean x {mean_x}");
            assert!(
                cloud.points.iter().all(|q| q[2] > -0.2 && q[2] < 2.5),
                "{file:?}"
            );
            clouds += 1;
        }
    }
    assert!(
        clouds >= frames.len(),
        "{clouds} clouds over {} frames",
        frames.len()
    );
    let written = std::fs::read_dir(p("views")).unwrap().count();
    assert_eq!(
        written, clouds,
        "one file per frame and segment, nothing else"
    );
}
