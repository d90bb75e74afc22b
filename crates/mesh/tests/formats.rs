//! Reading and writing every mesh format: real meshes, round trips, polygons, PLY variants.

mod common;

use common::{meshes_dir, obj_text, off_text, stl_ascii, stl_binary, triangle_soup};
use objloc_mesh::ply::{PlyEncoding, ply_bytes, write_ply};
use objloc_mesh::{TriMesh, load_mesh};
use std::path::Path;

fn write(dir: &Path, name: &str, bytes: &[u8]) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, bytes).unwrap();
    p
}

/// The same mesh in every format and encoding, all read back through `load_mesh`.
fn all_formats(m: &TriMesh, dir: &Path) -> Vec<(String, TriMesh)> {
    let files = [
        ("ascii.ply", ply_bytes(m, PlyEncoding::Ascii)),
        ("le.ply", ply_bytes(m, PlyEncoding::BinaryLittleEndian)),
        ("be.ply", ply_bytes(m, PlyEncoding::BinaryBigEndian)),
        ("m.obj", obj_text(m).into_bytes()),
        ("m.off", off_text(m).into_bytes()),
        ("ascii.stl", stl_ascii(m).into_bytes()),
        ("binary.STL", stl_binary(m)),
    ];
    files
        .iter()
        .map(|(name, bytes)| {
            (
                name.to_string(),
                load_mesh(&write(dir, name, bytes)).unwrap(),
            )
        })
        .collect()
}

#[test]
fn real_meshes_load_with_the_documented_counts_and_sizes() {
    let Some(dir) = meshes_dir() else { return };
    let bunny = load_mesh(&dir.join("bunny.ply")).unwrap();
    assert_eq!((bunny.vertices.len(), bunny.len()), (1839, 3674));
    assert!(
        objloc_mesh::topology::edge_report(&bunny).is_closed_and_oriented(),
        "the bunny is watertight"
    );
    let h = bunny.bounding_box().size()[2];
    assert!(h > 5.0 && h < 15.0, "about 10 units tall, got {h}");
    let chair = load_mesh(&dir.join("ChairA_01.ply")).unwrap();
    assert_eq!((chair.vertices.len(), chair.len()), (1649, 2416));
    let s = chair.bounding_box().size();
    let mut footprint = [s[0], s[1]];
    footprint.sort_by(f64::total_cmp);
    assert!(
        (footprint[0] - 0.44).abs() < 0.01
            && (footprint[1] - 0.47).abs() < 0.01
            && (s[2] - 0.91).abs() < 0.01,
        "{s:?}"
    );
    let trash = load_mesh(&dir.join("Trash_01.ply"))
        .unwrap()
        .bounding_box()
        .size();
    assert!(
        (trash[0] - 0.28).abs() < 0.01 && (trash[2] - 0.34).abs() < 0.01,
        "{trash:?}"
    );
    for name in [
        "Bed_01",
        "KitchenTable_01",
        "NightStand_01",
        "Refrigerator_01",
        "Sofa_01",
    ] {
        let m = load_mesh(&dir.join(format!("{name}.ply"))).unwrap();
        let b = m.bounding_box();
        assert!(
            m.len() > 100 && b.min[2].abs() < 0.02,
            "{name}: {} triangles, bottom at {}",
            m.len(),
            b.min[2]
        );
        assert!(
            b.center()[0].abs() < 0.05 && b.center()[1].abs() < 0.05,
            "{name} centred: {:?}",
            b.center()
        );
    }
}

#[test]
fn real_meshes_survive_every_format_unchanged() {
    let Some(dir) = meshes_dir() else { return };
    let tmp = tempfile::tempdir().unwrap();
    for name in ["bunny.ply", "ChairA_01.ply", "Trash_01.ply"] {
        let m = load_mesh(&dir.join(name)).unwrap();
        // The originals are f32, so every format (STL and tobj store f32) is lossless here.
        let reference = triangle_soup(&m);
        for (format, back) in all_formats(&m, tmp.path()) {
            assert!(
                triangle_soup(&back) == reference,
                "{name} via {format} changed the geometry"
            );
        }
    }
}

#[test]
fn builtin_furniture_round_trips_through_every_format() {
    let tmp = tempfile::tempdir().unwrap();
    let m = objloc_mesh::furniture::builtin("chair_b").unwrap();
    // PLY and OFF keep f64 exactly; STL and tobj store f32, so compare those with the
    // f32-rounded mesh.
    let mut m32 = m.clone();
    m32.vertices
        .iter_mut()
        .for_each(|v| *v = v.map(|c| f64::from(c as f32)));
    for (format, back) in all_formats(&m, tmp.path()) {
        let reference = if format.ends_with("ply") || format.ends_with("off") {
            &m
        } else {
            &m32
        };
        assert!(
            triangle_soup(&back) == triangle_soup(reference),
            "{format} changed the geometry"
        );
        assert!(
            (back.signed_volume() - m.signed_volume()).abs() < 1e-6,
            "{format} orientation kept"
        );
    }
}

#[test]
fn polygons_are_fan_triangulated_in_ply_obj_and_off() {
    let tmp = tempfile::tempdir().unwrap();
    let ply = "ply\nformat ascii 1.0\nelement vertex 5\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_index\nend_header\n0 0 0\n1 0 0\n1 1 0\n0.5 1.5 0\n0 1 0\n5 0 1 2 3 4\n";
    let obj = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0.5 1.5 0\nv 0 1 0\nf 1 2 3 4 5\n";
    let off = "OFF 5 1 0\n0 0 0\n1 0 0\n1 1 0\n0.5 1.5 0\n0 1 0\n5 0 1 2 3 4\n";
    for (name, text) in [("p.ply", ply), ("p.obj", obj), ("p.off", off)] {
        let m = load_mesh(&write(tmp.path(), name, text.as_bytes())).unwrap();
        assert_eq!(m.len(), 3, "{name}");
        assert!((m.area() - 1.25).abs() < 1e-6, "{name}: area {}", m.area());
        assert!(
            m.face_normals().iter().all(|n| n[2] > 0.99),
            "{name}: counter-clockwise kept"
        );
    }
}

#[test]
fn ply_accepts_double_uchar_and_int_types_and_extra_elements() {
    let tmp = tempfile::tempdir().unwrap();
    let mut bytes = b"ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty double x\nproperty uchar red\nproperty int y\nproperty float z\nelement edge 1\nproperty int a\nproperty int b\nelement face 1\nproperty list uint ushort vertex_indices\nproperty float quality\nend_header\n".to_vec();
    for (x, y, z) in [(0.0f64, 0i32, 1.0f32), (2.0, 0, 1.0), (0.0, 3, 1.0)] {
        bytes.extend_from_slice(&x.to_be_bytes());
        bytes.push(255);
        bytes.extend_from_slice(&y.to_be_bytes());
        bytes.extend_from_slice(&z.to_be_bytes());
    }
    bytes.extend_from_slice(&[0, 0, 0, 1, 0, 0, 0, 2]);
    bytes.extend_from_slice(&3u32.to_be_bytes());
    [0u16, 1, 2]
        .iter()
        .for_each(|i| bytes.extend_from_slice(&i.to_be_bytes()));
    bytes.extend_from_slice(&0.5f32.to_be_bytes());
    let m = load_mesh(&write(tmp.path(), "t.ply", &bytes)).unwrap();
    assert_eq!(
        m.vertices,
        vec![[0.0, 0.0, 1.0], [2.0, 0.0, 1.0], [0.0, 3.0, 1.0]]
    );
    assert_eq!(m.triangles, vec![[0, 1, 2]]);
}

#[test]
fn the_ply_writer_writes_what_it_reads() {
    let tmp = tempfile::tempdir().unwrap();
    let m = objloc_mesh::furniture::builtin("table").unwrap();
    for enc in [PlyEncoding::Ascii, PlyEncoding::BinaryLittleEndian] {
        let p = tmp.path().join("w.ply");
        write_ply(&p, &m, enc).unwrap();
        assert_eq!(load_mesh(&p).unwrap(), m, "{enc:?}");
    }
}
