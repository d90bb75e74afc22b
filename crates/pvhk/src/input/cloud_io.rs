//! Unorganized partial views from files: PLY vertices (any encoding, via `ply-rs-bw`) and PCD
//! (ASCII / binary / binary_compressed, via `pcd-rs`), x/y/z in the sensor frame.

use crate::UnorganizedCloud;
use objloc_core::FormatError;
use std::path::Path;

/// Largest point-cloud file read (bytes).
pub const CLOUD_FILE_LIMIT: u64 = 1 << 30;

/// Reads the `x, y, z` of the `vertex` element of a PLY file.
pub fn read_ply_cloud(path: &Path) -> Result<UnorganizedCloud, FormatError> {
    use ply_rs_bw::parser::Parser;
    use ply_rs_bw::ply::{DefaultElement, Property};
    let bytes = objloc_core::error::read_limited(path, CLOUD_FILE_LIMIT)?;
    let parser = Parser::<DefaultElement>::new();
    let ply = parser
        .read_ply(&mut std::io::Cursor::new(&bytes))
        .map_err(|e| FormatError::file(path, format!("not a readable PLY file: {e}")))?;
    let vertices = ply
        .payload
        .get("vertex")
        .ok_or_else(|| FormatError::file(path, "no `vertex` element"))?;
    let scalar = |p: Option<&Property>| match p {
        Some(Property::Float(x)) => Some(f64::from(*x)),
        Some(Property::Double(x)) => Some(*x),
        _ => None,
    };
    let mut points = Vec::with_capacity(vertices.len());
    for (i, v) in vertices.iter().enumerate() {
        match (scalar(v.get("x")), scalar(v.get("y")), scalar(v.get("z"))) {
            (Some(x), Some(y), Some(z)) => points.push([x, y, z]),
            _ => {
                return Err(FormatError::field(
                    path,
                    format!("vertex[{i}]"),
                    "expected float or double x, y, z",
                ));
            }
        }
    }
    Ok(UnorganizedCloud { points })
}

/// Reads the `x, y, z` fields of a PCD file; points with a NaN coordinate (PCL's "no data") are skipped.
pub fn read_pcd_cloud(path: &Path) -> Result<UnorganizedCloud, FormatError> {
    use pcd_rs::{DynReader, Field};
    let bytes = objloc_core::error::read_limited(path, CLOUD_FILE_LIMIT)?;
    let reader = DynReader::from_bytes(&bytes)
        .map_err(|e| FormatError::file(path, format!("not a readable PCD file: {e}")))?;
    let names: Vec<String> = reader
        .meta()
        .field_defs
        .iter()
        .map(|f| f.name.clone())
        .collect();
    let find = |n: &str| {
        names
            .iter()
            .position(|x| x == n)
            .ok_or_else(|| FormatError::file(path, format!("no `{n}` field")))
    };
    let (ix, iy, iz) = (find("x")?, find("y")?, find("z")?);
    let value = |f: &Field| match f {
        Field::F32(v) if v.len() == 1 => Some(f64::from(v[0])),
        Field::F64(v) if v.len() == 1 => Some(v[0]),
        _ => None,
    };
    let mut points = Vec::new();
    for (i, rec) in reader.enumerate() {
        let rec =
            rec.map_err(|e| FormatError::field(path, format!("point[{i}]"), e.to_string()))?;
        let get = |k: usize| rec.0.get(k).and_then(value);
        match (get(ix), get(iy), get(iz)) {
            (Some(x), Some(y), Some(z)) if x.is_nan() || y.is_nan() || z.is_nan() => {}
            (Some(x), Some(y), Some(z)) => points.push([x, y, z]),
            _ => {
                return Err(FormatError::field(
                    path,
                    format!("point[{i}]"),
                    "expected scalar F32/F64 x, y, z",
                ));
            }
        }
    }
    Ok(UnorganizedCloud { points })
}
