//! `objloc segment --dataset DIR --ply OUT`: every partial view that segmentation cuts from a
//! frames dataset's depth PNGs is written as a PLY point cloud in the camera's optical frame,
//! which `recognize --view` reads as it is; a cloud in another frame is recognized the same once
//! its transform is given (`--cloud-frame camera-link`, `--optical-from-cloud`).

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
            // Optical frame, z forward: every point is in front of the camera, within its range.
            assert!(
                cloud.points.iter().all(|q| q[2] > 0.3 && q[2] < 9.0),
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

/// The posterior of `recognize --json`, class by class.
fn posterior(out: &[u8]) -> Vec<(String, f64)> {
    let r: serde_json::Value = serde_json::from_slice(out).unwrap();
    r["class_posterior"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| {
            (
                c["class"].as_str().unwrap().to_owned(),
                c["p"].as_f64().unwrap(),
            )
        })
        .collect()
}

/// Writes `points` as an ASCII PLY cloud.
fn write_ply(path: &std::path::Path, points: &[[f64; 3]]) {
    let mut s = format!(
        "ply\nformat ascii 1.0\nelement vertex {}\nproperty double x\nproperty double y\nproperty double z\nend_header\n",
        points.len()
    );
    for p in points {
        s.push_str(&format!("{:.17e} {:.17e} {:.17e}\n", p[0], p[1], p[2]));
    }
    std::fs::write(path, s).unwrap();
}

#[test]
fn recognize_reads_segment_clouds_as_written_and_other_frames_with_their_transform() {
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
        "0.5",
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
    // The largest view over the dataset's frames that the frame's border does not cut,
    // segmented again as a single frame so that its label image exists too.
    let report: serde_json::Value = serde_json::from_slice(&common::objloc_ok(&[
        "segment",
        "--dataset",
        &p("ds"),
        "--json",
    ]))
    .unwrap();
    let (depth, segment) = report["frames"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|f| {
            let inside = |v: &&serde_json::Value| v["touches_border"] == false;
            f["views"]
                .as_array()
                .unwrap()
                .iter()
                .filter(inside)
                .map(move |v| {
                    (
                        f["depth"].as_str().unwrap().to_owned(),
                        v["segment"].as_u64().unwrap(),
                        v["pixels"].as_u64().unwrap(),
                    )
                })
        })
        .max_by_key(|v| v.2)
        .map(|(d, s, _)| (d, s))
        .expect("segmentation finds a view");
    let depth = dir.path().join("ds").join(&depth).display().to_string();
    let single = |frame: &str, out: &str| {
        common::objloc_ok(&[
            "segment",
            "--depth",
            &depth,
            "--height",
            "1.2",
            "--tilt",
            "0.35",
            "--segments-out",
            &p("labels.png"),
            "--ply",
            &p(out),
            "--ply-frame",
            frame,
            "--json",
        ])
    };
    single("optical", "optical");
    single("robot", "robot");
    let stem = std::path::Path::new(&depth)
        .file_stem()
        .unwrap()
        .to_string_lossy()
        .into_owned();
    let name = format!("{stem}_segment{segment:03}.ply");
    common::objloc_ok(&[
        "model",
        "build",
        "--builtin",
        small_world::CLASSES,
        "--step",
        "30",
        "--out",
        &p("models"),
        "--quiet",
    ]);
    let recognize = |extra: &[&str]| {
        let models = p("models");
        let mut args = vec!["recognize", "--models", models.as_str(), "--json"];
        args.extend_from_slice(extra);
        posterior(&common::objloc_ok(&args))
    };
    let optical_file = dir.path().join("optical").join(&name);
    let as_written = recognize(&["--view", &optical_file.display().to_string()]);

    // The same points in a ROS camera_link frame (x forward, y left, z up).
    let optical = read_ply_cloud(&optical_file).unwrap().points;
    let link: Vec<[f64; 3]> = optical.iter().map(|q| [q[2], -q[0], -q[1]]).collect();
    write_ply(&dir.path().join("link.ply"), &link);
    let from_link = recognize(&["--view", &p("link.ply"), "--cloud-frame", "camera-link"]);

    // The robot-frame cloud, with optical_from_robot = inverse(robot_from_camera).
    let camera = objloc_render::DepthCamera::default()
        .with_height(1.2)
        .with_tilt(0.35);
    let t = camera.robot_from_camera().inverse();
    let (roll, pitch, yaw) = t.rotation.euler_angles();
    let v = t.translation.vector;
    let transform = format!("{},{},{},{roll},{pitch},{yaw}", v.x, v.y, v.z);
    let robot_file = dir.path().join("robot").join(&name).display().to_string();
    let from_robot = recognize(&["--view", &robot_file, "--optical-from-cloud", &transform]);

    for other in [&from_link, &from_robot] {
        assert_eq!(other.len(), as_written.len());
        for ((c, p), (c2, p2)) in as_written.iter().zip(other) {
            assert_eq!(c, c2);
            assert!((p - p2).abs() < 1e-6, "{as_written:?} vs {other:?}");
        }
    }
    // The robot-frame cloud read as if it were optical is another view entirely: refused, or
    // recognized differently.
    let models = p("models");
    let misread = std::process::Command::new(env!("CARGO_BIN_EXE_objloc"))
        .args([
            "recognize",
            "--models",
            &models,
            "--json",
            "--view",
            &robot_file,
        ])
        .output()
        .unwrap();
    if misread.status.success() {
        let misread = posterior(&misread.stdout);
        assert!(
            as_written
                .iter()
                .zip(&misread)
                .any(|((_, p), (_, q))| (p - q).abs() > 1e-3),
            "a cloud in the wrong frame should not recognize the same: {misread:?}"
        );
    }
    // And the cloud as written agrees with the depth image and its label.
    let from_png = recognize(&[
        "--view",
        &depth,
        "--labels",
        &p("labels.png"),
        "--label",
        &segment.to_string(),
    ]);
    let best = |post: &[(String, f64)]| {
        post.iter()
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap()
            .0
            .clone()
    };
    assert_eq!(
        best(&as_written),
        best(&from_png),
        "{as_written:?} vs {from_png:?}"
    );
}
