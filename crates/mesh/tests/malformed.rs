//! Bad input gives a clear, placed error quickly and without large allocations: absurd
//! header counts are refused before reading on.

mod common;

use objloc_mesh::ply::{PlyEncoding, ply_bytes};
use objloc_mesh::png16::{read_depth_png, read_label_png};
use objloc_mesh::{FormatError, load_mesh};
use std::path::{Path, PathBuf};

fn write(dir: &Path, name: &str, bytes: &[u8]) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, bytes).unwrap();
    p
}

/// Loads `bytes` as `name` and returns the error text, which must name the file.
fn error_of(name: &str, bytes: &[u8]) -> String {
    let dir = tempfile::tempdir().unwrap();
    let e = load_mesh(&write(dir.path(), name, bytes)).expect_err("should fail");
    let s = e.to_string();
    assert!(s.contains(name), "error does not name the file: {s}");
    s
}

fn contains_all(s: &str, parts: &[&str]) -> bool {
    parts.iter().all(|p| s.contains(p))
}

const HEADER: &str = "ply\nformat binary_little_endian 1.0\nelement vertex 1000000000000\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";

#[test]
fn ply_headers_claiming_absurd_counts_are_refused() {
    let s = error_of("huge.ply", HEADER.as_bytes());
    assert!(
        contains_all(&s, &["element vertex", "1000000000000"]),
        "{s}"
    );
    let ascii = HEADER
        .replace("binary_little_endian", "ascii")
        .replace("1000000000000", "5000000");
    let s = error_of("huge_ascii.ply", format!("{ascii}0 0 0\n").as_bytes());
    assert!(
        contains_all(
            &s,
            &["element vertex", "5000000", "bytes follow the header"]
        ),
        "{s}"
    );
    let faces = HEADER
        .replace("1000000000000", "3")
        .replace("element face 1", "element face 4000000000");
    let s = error_of("faces.ply", format!("{faces}{}", "x".repeat(36)).as_bytes());
    assert!(contains_all(&s, &["element face", "4000000000"]), "{s}");
}

#[test]
fn truncated_and_inconsistent_ply_files_are_placed() {
    let chair = objloc_mesh::furniture::builtin("chair_a").unwrap();
    let full = ply_bytes(&chair, PlyEncoding::BinaryLittleEndian);
    let s = error_of("cut.ply", &full[..full.len() - 7]);
    let faces = chair.len();
    assert!(
        contains_all(
            &s,
            &[
                "element 'face'",
                &format!("expected {faces}, got {}", faces - 1)
            ]
        ),
        "{s}"
    );
    let s = error_of("cut_more.ply", &full[..full.len() / 2]);
    assert!(s.contains("bytes follow the header"), "{s}");
    let text = String::from_utf8(ply_bytes(&chair, PlyEncoding::Ascii)).unwrap();
    let cut = &text[..text.len() - 40];
    let s = error_of("cut_ascii.ply", cut.as_bytes());
    assert!(s.contains("cut_ascii.ply"), "{s}");
    let tri = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 2\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 1 7\n";
    let s = error_of("index.ply", tri.as_bytes());
    assert!(
        contains_all(&s, &["face[1]", "vertex 7", "3 vertices"]),
        "{s}"
    );
    let s = error_of("twogon.ply", tri.replace("3 0 1 7", "2 0 1").as_bytes());
    assert!(contains_all(&s, &["face[1]", "at least 3"]), "{s}");
    let s = error_of(
        "noz.ply",
        tri.replace("property float z\n", "")
            .replace(" 0\n1 0 0\n0 1 0\n", "\n1 0\n0 1\n")
            .as_bytes(),
    );
    assert!(contains_all(&s, &["vertex.z", "missing"]), "{s}");
    let s = error_of(
        "floats.ply",
        tri.replace("uchar int", "uchar float").as_bytes(),
    );
    assert!(s.contains("vertex_indices"), "{s}");
    let s = error_of("word.ply", tri.replace("1 0 0\n", "1 zero 0\n").as_bytes());
    assert!(s.contains(":11:"), "the bad line (11) is named: {s}");
    let s = error_of("notply.ply", b"solid nonsense\n");
    assert!(s.contains("notply.ply"), "{s}");
}

#[test]
fn stl_counts_must_match_the_file_size() {
    let mut bytes = vec![0u8; 80];
    bytes.extend_from_slice(&1_000_000_000u32.to_le_bytes());
    bytes.extend_from_slice(&[0u8; 50]);
    let s = error_of("count.stl", &bytes);
    assert!(
        contains_all(&s, &["1000000000 triangles", "134 bytes"]),
        "{s}"
    );
    let s = error_of(
        "cut.stl",
        b"solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n",
    );
    assert!(s.contains("endsolid"), "{s}");
    let s = error_of("four.stl", b"solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nvertex 1 1 0\n");
    assert!(s.contains(":7:"), "{s}");
    let s = error_of(
        "nan.stl",
        b"solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 nan\n",
    );
    assert!(s.contains(":5:"), "{s}");
}

#[test]
fn off_and_obj_errors_name_the_line() {
    let s = error_of("huge.off", b"OFF\n1000000000 1 0\n0 0 0\n");
    assert!(contains_all(&s, &[":2:", "1000000000 vertices"]), "{s}");
    let s = error_of("bad.off", b"OFF\n3 1 0\n0 0 0\n1 0 x\n0 1 0\n3 0 1 2\n");
    assert!(contains_all(&s, &[":4:", "vertex 1"]), "{s}");
    let s = error_of("short.off", b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1\n");
    assert!(contains_all(&s, &[":6:", "face 0"]), "{s}");
    let s = error_of("index.off", b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 5\n");
    assert!(contains_all(&s, &["face[0]", "vertex 5"]), "{s}");
    let s = error_of("noff.off", b"PLY\n");
    assert!(s.contains("expected `OFF`"), "{s}");
    let s = error_of("bad.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 9\n");
    assert!(s.contains(":5:"), "the bad face line (5) is named: {s}");
    let s = error_of("word.obj", b"v 0 0 0\nv 1 zero 0\n");
    assert!(s.contains(":2:"), "{s}");
    let s = error_of("mesh.xyz", b"0 0 0\n");
    assert!(s.contains("unknown mesh extension"), "{s}");
    let missing = load_mesh(Path::new("/nonexistent/m.ply")).unwrap_err();
    assert!(matches!(missing, FormatError::Io { .. }));
}

#[test]
fn png_readers_refuse_huge_wrong_and_truncated_files() {
    let dir = tempfile::tempdir().unwrap();
    // A header announcing 100 000 × 100 000 pixels, with no data.
    let mut huge = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut huge, 100_000, 100_000);
        enc.set_color(png::ColorType::Grayscale);
        enc.set_depth(png::BitDepth::Sixteen);
        let w = enc.write_header().unwrap();
        drop(w);
    }
    let s = read_depth_png(&write(dir.path(), "huge.png", &huge))
        .unwrap_err()
        .to_string();
    assert!(contains_all(&s, &["huge.png", "100000×100000"]), "{s}");
    let mut eight = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut eight, 4, 4);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.write_header()
            .unwrap()
            .write_image_data(&[7u8; 48])
            .unwrap();
    }
    let s = read_label_png(&write(dir.path(), "rgb.png", &eight))
        .unwrap_err()
        .to_string();
    assert!(
        contains_all(&s, &["rgb.png", "8-bit", "expected 16-bit grayscale"]),
        "{s}"
    );
    let good = objloc_mesh::png16::png16_bytes(64, 64, &[1234u16; 64 * 64]).unwrap();
    let s = read_depth_png(&write(dir.path(), "cut.png", &good[..good.len() / 2]))
        .unwrap_err()
        .to_string();
    assert!(s.contains("cut.png"), "{s}");
    let s = read_depth_png(&write(dir.path(), "text.png", b"not a png at all"))
        .unwrap_err()
        .to_string();
    assert!(s.contains("text.png"), "{s}");
}
