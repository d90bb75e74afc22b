//! Test fixtures: independent OBJ, OFF and STL writers (the library only writes PLY), the
//! path of the shared real data, and a format-independent comparison of geometry.
#![allow(dead_code)]

use objloc_mesh::TriMesh;
use std::fmt::Write;
use std::path::PathBuf;

/// `../shared/data/meshes` if present.
pub fn meshes_dir() -> Option<PathBuf> {
    let dir = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/meshes"
    ));
    if dir.is_dir() {
        Some(dir)
    } else {
        eprintln!("skipped: ../shared/data not present");
        None
    }
}

/// OBJ text: `v x y z` and 1-based `f a b c`.
pub fn obj_text(m: &TriMesh) -> String {
    let mut s = String::from("# objloc test fixture\no fixture\n");
    m.vertices
        .iter()
        .for_each(|v| writeln!(s, "v {} {} {}", v[0], v[1], v[2]).unwrap());
    m.triangles
        .iter()
        .for_each(|t| writeln!(s, "f {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1).unwrap());
    s
}

/// OFF text.
pub fn off_text(m: &TriMesh) -> String {
    let mut s = format!(
        "OFF\n# objloc test fixture\n{} {} 0\n",
        m.vertices.len(),
        m.triangles.len()
    );
    m.vertices
        .iter()
        .for_each(|v| writeln!(s, "{} {} {}", v[0], v[1], v[2]).unwrap());
    m.triangles
        .iter()
        .for_each(|t| writeln!(s, "3 {} {} {}", t[0], t[1], t[2]).unwrap());
    s
}

/// ASCII STL text (vertices as f32, as STL stores them).
pub fn stl_ascii(m: &TriMesh) -> String {
    let mut s = String::from("solid fixture\n");
    let normals = m.face_normals();
    for (t, n) in normals.iter().enumerate() {
        writeln!(
            s,
            "  facet normal {} {} {}\n    outer loop",
            n[0], n[1], n[2]
        )
        .unwrap();
        for c in m.corners(t) {
            writeln!(
                s,
                "      vertex {} {} {}",
                c[0] as f32, c[1] as f32, c[2] as f32
            )
            .unwrap();
        }
        s.push_str("    endloop\n  endfacet\n");
    }
    s.push_str("endsolid fixture\n");
    s
}

/// Binary STL bytes.
pub fn stl_binary(m: &TriMesh) -> Vec<u8> {
    let mut out = vec![0u8; 80];
    out[..14].copy_from_slice(b"objloc fixture");
    out.extend_from_slice(&(m.len() as u32).to_le_bytes());
    for (t, n) in m.face_normals().iter().enumerate() {
        n.iter()
            .chain(m.corners(t).iter().flatten())
            .for_each(|&c| out.extend_from_slice(&(c as f32).to_le_bytes()));
        out.extend_from_slice(&[0, 0]);
    }
    out
}

/// The triangles as corner coordinates, each rotated to start at its smallest corner (so
/// the winding is kept), sorted: equal for meshes with the same geometry and orientation,
/// whatever the vertex order or sharing.
pub fn triangle_soup(m: &TriMesh) -> Vec<[[f64; 3]; 3]> {
    let mut soup: Vec<[[f64; 3]; 3]> = (0..m.len())
        .map(|t| {
            let c = m.corners(t);
            let first = (0..3)
                .min_by(|&a, &b| c[a].partial_cmp(&c[b]).unwrap())
                .unwrap();
            [c[first], c[(first + 1) % 3], c[(first + 2) % 3]]
        })
        .collect();
    soup.sort_by(|a, b| a.partial_cmp(b).unwrap());
    soup
}
