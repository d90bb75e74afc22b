//! The same mesh read from every format renders to the same depth and labels.

#[path = "../../mesh/tests/common/mod.rs"]
mod fixtures;

use objloc_core::Se2;
use objloc_mesh::ply::{PlyEncoding, ply_bytes};
use objloc_mesh::{TriMesh, load_mesh};
use objloc_render::{DepthCamera, NoiseModel, Scene, SceneObject, render_frame};
use std::sync::Arc;

/// The real chair when the shared data is there, else the built-in one rounded to f32 (so
/// that STL and OBJ, which store f32, hold exactly the same coordinates).
fn chair() -> TriMesh {
    if let Some(dir) = fixtures::meshes_dir() {
        return load_mesh(&dir.join("ChairA_01.ply")).unwrap();
    }
    let mut m = objloc_mesh::furniture::builtin("chair_a").unwrap();
    m.vertices
        .iter_mut()
        .for_each(|v| *v = v.map(|c| f64::from(c as f32)));
    m
}

#[test]
fn every_format_renders_the_same_frame() {
    let mesh = chair();
    let dir = tempfile::tempdir().unwrap();
    let files: [(&str, Vec<u8>); 6] = [
        ("c.ply", ply_bytes(&mesh, PlyEncoding::BinaryLittleEndian)),
        ("ca.ply", ply_bytes(&mesh, PlyEncoding::Ascii)),
        ("c.obj", fixtures::obj_text(&mesh).into_bytes()),
        ("c.off", fixtures::off_text(&mesh).into_bytes()),
        ("c.stl", fixtures::stl_binary(&mesh)),
        ("ca.stl", fixtures::stl_ascii(&mesh).into_bytes()),
    ];
    let cam = DepthCamera::default();
    let render = |m: TriMesh| {
        let mut scene = Scene::new();
        scene.add(SceneObject::on_floor(
            1,
            "chair",
            Arc::new(m),
            Se2::new(2.0, 0.1, 0.7),
            0.0,
        ));
        render_frame(&scene, &cam, Se2::IDENTITY, &NoiseModel::default(), 9)
    };
    let reference = render(mesh.clone());
    assert!(
        reference.depth.valid_count() > 5000,
        "{}",
        reference.depth.valid_count()
    );
    for (name, bytes) in files {
        let path = dir.path().join(name);
        std::fs::write(&path, bytes).unwrap();
        let frame = render(load_mesh(&path).unwrap());
        assert!(frame == reference, "{name} renders differently");
    }
}
