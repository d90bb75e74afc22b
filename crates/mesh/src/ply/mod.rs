//! PLY meshes: ASCII and binary (little and big endian), read with `ply-rs-bw`.
//!
//! Vertices need `x`, `y`, `z` of any scalar type; faces are a list property named
//! `vertex_indices` or `vertex_index` of any integer type, fan-triangulated. Other elements
//! and properties (normals, colours, texture coordinates) are read past and dropped. Before
//! anything is parsed, the element counts of the header are checked against the bytes that
//! follow it, so a header claiming 10¹² vertices is refused without allocating.

use crate::trimesh::TriMesh;
use objloc_core::error::{FormatError, Location, read_limited};
use ply_rs_bw::parser::{Parser, Reader};
use ply_rs_bw::ply::{
    ElementDef, Encoding, Header, Property, PropertyAccess, PropertyAccessResult, PropertyType,
    ScalarType,
};
use std::io::Cursor;
use std::path::Path;

mod write;
pub use write::{PlyEncoding, ply_bytes, point_cloud_ply_bytes, write_ply, write_point_cloud_ply};

/// Reads a PLY mesh.
///
/// # Errors
/// [`FormatError`] naming the file, the line or element, and what was wrong.
pub fn read_ply(path: &Path) -> Result<TriMesh, FormatError> {
    let bytes = read_limited(path, crate::MESH_FILE_LIMIT)?;
    parse_ply(&bytes, path)
}

/// Parses the bytes of a PLY file; `path` is only used in error messages.
///
/// # Errors
/// [`FormatError`] naming the file, the line or element, and what was wrong.
pub fn parse_ply(bytes: &[u8], path: &Path) -> Result<TriMesh, FormatError> {
    let mut reader = Reader::new(Cursor::new(bytes));
    let header = Parser::<Skip>::new()
        .read_header(&mut reader)
        .map_err(|e| ply_error(path, &e, false))?;
    let binary = header.encoding != Encoding::Ascii;
    let payload = bytes.len() as u64 - reader.get_ref().position();
    check_counts(&header, payload, path)?;
    let mut vertices = None;
    let mut faces = None;
    for element in header.elements.values() {
        match element.name.as_str() {
            "vertex" => {
                require_xyz(element, path)?;
                let v = Parser::<PlyVertex>::new().read_payload_for_element(
                    &mut reader,
                    element,
                    &header,
                );
                vertices = Some(v.map_err(|e| ply_error(path, &e, binary))?);
            }
            "face" => {
                let f = Parser::<PlyFace>::new().read_payload_for_element(
                    &mut reader,
                    element,
                    &header,
                );
                faces = Some(f.map_err(|e| ply_error(path, &e, binary))?);
            }
            _ => {
                Parser::<Skip>::new()
                    .read_payload_for_element(&mut reader, element, &header)
                    .map_err(|e| ply_error(path, &e, binary))?;
            }
        }
    }
    let vertices: Vec<[f64; 3]> = vertices
        .ok_or_else(|| FormatError::file(path, "no `vertex` element in the header"))?
        .into_iter()
        .map(|v| v.0)
        .collect();
    let faces = faces.ok_or_else(|| {
        FormatError::file(
            path,
            "no `face` element in the header (a point cloud, not a mesh)",
        )
    })?;
    let triangles = fan_triangulate(faces.iter().map(|f| f.0.as_slice()), vertices.len(), path)?;
    TriMesh::new(vertices, triangles).map_err(|e| FormatError::field(path, "vertex", e))
}

/// Fan-triangulates polygons `[i0, i1, …, in]` into `[i0, ik, ik+1]`, checking every index.
pub(crate) fn fan_triangulate<'a>(
    faces: impl Iterator<Item = &'a [i64]>,
    n_vertices: usize,
    path: &Path,
) -> Result<Vec<[u32; 3]>, FormatError> {
    let mut triangles = Vec::new();
    for (f, poly) in faces.enumerate() {
        if poly.len() < 3 {
            return Err(FormatError::field(
                path,
                format!("face[{f}]"),
                format!("has {} vertices, a face needs at least 3", poly.len()),
            ));
        }
        if let Some(&i) = poly
            .iter()
            .find(|&&i| i < 0 || i as u64 >= n_vertices as u64)
        {
            return Err(FormatError::field(
                path,
                format!("face[{f}]"),
                format!("refers to vertex {i}, but there are {n_vertices} vertices"),
            ));
        }
        // Indices are below n_vertices, which fits u32 (checked by the count bound).
        triangles.extend(
            (1..poly.len() - 1).map(|k| [poly[0] as u32, poly[k] as u32, poly[k + 1] as u32]),
        );
    }
    Ok(triangles)
}

/// Converts a `ply-rs-bw` error, keeping its line only where lines mean something (the
/// header and ASCII payloads; binary errors name the element instead).
fn ply_error(path: &Path, e: &ply_rs_bw::parser::ParseError, binary: bool) -> FormatError {
    let text = e.to_string().replace(['\n', '\t'], " ");
    let text = match (e.line(), text.split_once(": ")) {
        (Some(_), Some((head, rest))) if head.starts_with("Line ") => rest.to_string(),
        _ => text,
    };
    let problem = format!("PLY: {text}");
    match e.line() {
        Some(line) if !binary => FormatError::Invalid {
            path: path.to_path_buf(),
            location: Location::Line(line, None),
            problem,
        },
        _ => FormatError::file(path, problem),
    }
}

fn require_xyz(element: &ElementDef, path: &Path) -> Result<(), FormatError> {
    for axis in ["x", "y", "z"] {
        match element.properties.get(axis).map(|p| &p.data_type) {
            Some(PropertyType::Scalar(_)) => {}
            Some(PropertyType::List(..)) => {
                return Err(FormatError::field(
                    path,
                    format!("vertex.{axis}"),
                    "is a list, expected a scalar",
                ));
            }
            None => {
                return Err(FormatError::field(
                    path,
                    format!("vertex.{axis}"),
                    "missing: vertices need x, y and z",
                ));
            }
        }
    }
    Ok(())
}

/// Refuses headers whose counts need more bytes than the payload has (and more than
/// `u32::MAX` vertices), before anything is allocated.
fn check_counts(header: &Header, payload: u64, path: &Path) -> Result<(), FormatError> {
    let mut need: u64 = 0;
    for e in header.elements.values() {
        if e.name == "vertex" && e.count as u64 > u64::from(u32::MAX) {
            return Err(FormatError::field(
                path,
                "element vertex",
                format!("{} vertices is more than the 2³² a mesh can index", e.count),
            ));
        }
        let per = min_bytes_per_element(e, &header.encoding);
        need = (e.count as u64)
            .checked_mul(per)
            .and_then(|b| need.checked_add(b))
            .unwrap_or(u64::MAX);
        if need > payload {
            return Err(FormatError::field(
                path,
                format!("element {}", e.name),
                format!(
                    "header claims {} elements (at least {per} bytes each) but only {payload} bytes follow the header",
                    e.count
                ),
            ));
        }
    }
    Ok(())
}

/// The fewest bytes one element can take: binary scalars have fixed sizes (a list at least
/// its count); in ASCII every value takes a digit and a separator.
fn min_bytes_per_element(e: &ElementDef, encoding: &Encoding) -> u64 {
    let props = e.properties.values();
    match encoding {
        Encoding::Ascii => 2 * e.properties.len().max(1) as u64,
        _ => props
            .map(|p| match &p.data_type {
                PropertyType::Scalar(s) | PropertyType::List(s, _) => scalar_size(s),
            })
            .sum::<u64>()
            .max(1),
    }
}

fn scalar_size(s: &ScalarType) -> u64 {
    match s {
        ScalarType::Char | ScalarType::UChar => 1,
        ScalarType::Short | ScalarType::UShort => 2,
        ScalarType::Int | ScalarType::UInt | ScalarType::Float => 4,
        ScalarType::Double => 8,
    }
}

/// Reads past any element.
struct Skip;

impl PropertyAccess for Skip {
    fn new() -> Self {
        Skip
    }
}

struct PlyVertex([f64; 3]);

impl PropertyAccess for PlyVertex {
    fn new() -> Self {
        PlyVertex([0.0; 3])
    }
    fn set_property(&mut self, name: &str, p: Property) -> PropertyAccessResult {
        let axis = match name {
            "x" => 0,
            "y" => 1,
            "z" => 2,
            _ => return PropertyAccessResult::Ignored,
        };
        match scalar_value(&p) {
            Some(v) => {
                self.0[axis] = v;
                PropertyAccessResult::Set
            }
            None => PropertyAccessResult::UnsupportedType,
        }
    }
}

fn scalar_value(p: &Property) -> Option<f64> {
    Some(match *p {
        Property::Char(v) => f64::from(v),
        Property::UChar(v) => f64::from(v),
        Property::Short(v) => f64::from(v),
        Property::UShort(v) => f64::from(v),
        Property::Int(v) => f64::from(v),
        Property::UInt(v) => f64::from(v),
        Property::Float(v) => f64::from(v),
        Property::Double(v) => v,
        _ => return None,
    })
}

struct PlyFace(Vec<i64>);

impl PropertyAccess for PlyFace {
    fn new() -> Self {
        PlyFace(Vec::new())
    }
    fn set_property(&mut self, name: &str, p: Property) -> PropertyAccessResult {
        if name != "vertex_indices" && name != "vertex_index" {
            return PropertyAccessResult::Ignored;
        }
        self.0 = match p {
            Property::ListChar(v) => v.into_iter().map(i64::from).collect(),
            Property::ListUChar(v) => v.into_iter().map(i64::from).collect(),
            Property::ListShort(v) => v.into_iter().map(i64::from).collect(),
            Property::ListUShort(v) => v.into_iter().map(i64::from).collect(),
            Property::ListInt(v) => v.into_iter().map(i64::from).collect(),
            Property::ListUInt(v) => v.into_iter().map(i64::from).collect(),
            _ => return PropertyAccessResult::UnsupportedType,
        };
        PropertyAccessResult::Set
    }
}
