//! 16-bit grayscale PNGs: depth in the TUM RGB-D convention and instance labels.
//!
//! Depth is stored as `round(metres × 5000)` (a 0.2 mm step, up to 13.1 m), `0` = no data;
//! depths beyond 65535 / 5000 m are stored as no data rather than clipped. Labels are stored
//! as the instance id itself. The header is read first: dimensions over [`MAX_PIXELS`], or a
//! bit depth or colour type other than 16-bit grayscale, are refused before any allocation.

use crate::depth_image::{DepthImage, LabelImage, is_valid};
use objloc_core::error::{FormatError, write_atomic};
use std::io::BufReader;
use std::path::Path;

/// The TUM depth scale: PNG value per metre.
pub const TUM_DEPTH_SCALE: f64 = 5000.0;

/// 2²⁶ pixels (e.g. 8192 × 8192): the largest image the readers accept.
pub const MAX_PIXELS: u64 = 1 << 26;

/// Writes a depth image as a 16-bit PNG (metres × 5000).
///
/// # Errors
/// [`FormatError`] when the image cannot be encoded or written.
pub fn write_depth_png(path: &Path, depth: &DepthImage) -> Result<(), FormatError> {
    let values: Vec<u16> = depth.data.iter().map(|&z| encode_depth(z)).collect();
    write_png16(path, depth.width, depth.height, &values)
}

/// Reads a 16-bit depth PNG (metres × 5000; 0 = no data).
///
/// # Errors
/// [`FormatError`] for a missing, truncated, oversized or non-16-bit-grayscale file.
pub fn read_depth_png(path: &Path) -> Result<DepthImage, FormatError> {
    let (width, height, values) = read_png16(path)?;
    let data = values
        .iter()
        .map(|&d| (f64::from(d) / TUM_DEPTH_SCALE) as f32)
        .collect();
    Ok(DepthImage {
        width,
        height,
        data,
    })
}

/// Writes an instance label image as a 16-bit PNG.
///
/// # Errors
/// [`FormatError`] when the image cannot be encoded or written.
pub fn write_label_png(path: &Path, labels: &LabelImage) -> Result<(), FormatError> {
    write_png16(path, labels.width, labels.height, &labels.data)
}

/// Reads a 16-bit instance label PNG.
///
/// # Errors
/// [`FormatError`] for a missing, truncated, oversized or non-16-bit-grayscale file.
pub fn read_label_png(path: &Path) -> Result<LabelImage, FormatError> {
    let (width, height, data) = read_png16(path)?;
    Ok(LabelImage {
        width,
        height,
        data,
    })
}

/// The PNG value of a depth: `round(z × 5000)`, 0 for no data or beyond 13.1 m.
#[must_use]
pub fn encode_depth(z: f32) -> u16 {
    if !is_valid(z) {
        return 0;
    }
    let d = (f64::from(z) * TUM_DEPTH_SCALE).round();
    if d > f64::from(u16::MAX) { 0 } else { d as u16 }
}

/// The bytes of a 16-bit grayscale PNG.
///
/// # Errors
/// A message when `values` does not match the size or encoding fails.
pub fn png16_bytes(width: u32, height: u32, values: &[u16]) -> Result<Vec<u8>, String> {
    if width as usize * height as usize != values.len() || width == 0 || height == 0 {
        return Err(format!(
            "a {width}×{height} PNG cannot hold {} values",
            values.len()
        ));
    }
    let mut out = Vec::new();
    let mut enc = png::Encoder::new(&mut out, width, height);
    enc.set_color(png::ColorType::Grayscale);
    enc.set_depth(png::BitDepth::Sixteen);
    let mut writer = enc.write_header().map_err(|e| e.to_string())?;
    // PNG samples are big endian.
    let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_be_bytes()).collect();
    writer.write_image_data(&bytes).map_err(|e| e.to_string())?;
    writer.finish().map_err(|e| e.to_string())?;
    Ok(out)
}

fn write_png16(path: &Path, width: u32, height: u32, values: &[u16]) -> Result<(), FormatError> {
    let bytes = png16_bytes(width, height, values).map_err(|e| FormatError::file(path, e))?;
    write_atomic(path, &bytes)
}

fn read_png16(path: &Path) -> Result<(u32, u32, Vec<u16>), FormatError> {
    decode_gray(path, true)
}

/// Reads an 8- or 16-bit grayscale PNG (lower bit depths are expanded to 8) as `u16` values:
/// masks and label images, which segmenters write at either depth.
pub fn read_gray_png(path: &Path) -> Result<(u32, u32, Vec<u16>), FormatError> {
    decode_gray(path, false)
}

/// The one grayscale PNG decoder: the pixel count is checked against [`MAX_PIXELS`] before
/// anything is allocated; `sixteen_only` refuses every image but 16-bit grayscale.
fn decode_gray(path: &Path, sixteen_only: bool) -> Result<(u32, u32, Vec<u16>), FormatError> {
    let file = std::fs::File::open(path).map_err(|e| FormatError::io(path, e))?;
    let bad =
        |what: &str, e: png::DecodingError| FormatError::file(path, format!("PNG {what}: {e}"));
    let mut decoder = png::Decoder::new(BufReader::new(file));
    decoder.set_transformations(if sixteen_only {
        png::Transformations::IDENTITY
    } else {
        png::Transformations::EXPAND
    });
    let info = decoder.read_header_info().map_err(|e| bad("header", e))?;
    let (width, height) = (info.width, info.height);
    if u64::from(width) * u64::from(height) > MAX_PIXELS {
        return Err(FormatError::field(
            path,
            "IHDR",
            format!("{width}×{height} pixels is more than the {MAX_PIXELS} this reader accepts"),
        ));
    }
    if sixteen_only
        && (info.bit_depth != png::BitDepth::Sixteen
            || info.color_type != png::ColorType::Grayscale)
    {
        return Err(FormatError::field(
            path,
            "IHDR",
            format!(
                "{:?}-bit {:?} image, expected 16-bit grayscale (depth × 5000 or instance labels)",
                info.bit_depth as u8, info.color_type
            ),
        ));
    }
    if info.color_type != png::ColorType::Grayscale {
        return Err(FormatError::field(
            path,
            "IHDR",
            format!(
                "{:?} image, expected a grayscale mask or label image",
                info.color_type
            ),
        ));
    }
    let mut reader = decoder.read_info().map_err(|e| bad("header", e))?;
    let sixteen = reader.output_color_type().1 == png::BitDepth::Sixteen;
    let n = width as usize * height as usize;
    let mut buf = vec![0u8; if sixteen { 2 * n } else { n }];
    reader
        .next_frame(&mut buf)
        .map_err(|e| bad("data (truncated or corrupt?)", e))?;
    let values = if sixteen {
        buf.chunks_exact(2)
            .map(|b| u16::from_be_bytes([b[0], b[1]]))
            .collect()
    } else {
        buf.iter().map(|&b| u16::from(b)).collect()
    };
    Ok((width, height, values))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn depth_round_trips_at_the_tum_step() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("d.png");
        let d = DepthImage::from_data(3, 2, vec![0.0, 1.0, 2.00013, f32::NAN, 13.2, 0.4]).unwrap();
        write_depth_png(&p, &d).unwrap();
        let back = read_depth_png(&p).unwrap();
        assert_eq!((back.width, back.height), (3, 2));
        assert_eq!(back.data[..2], [0.0, 1.0]);
        assert!((back.data[2] - 2.0002).abs() < 1e-6);
        assert_eq!(
            back.data[3..5],
            [0.0, 0.0],
            "NaN and beyond 13.1 m become no data"
        );
        assert!((back.data[5] - 0.4).abs() < 1e-6);
    }

    #[test]
    fn labels_round_trip() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("l.png");
        let l = LabelImage::from_data(2, 2, vec![0, 1, 300, 65535]).unwrap();
        write_label_png(&p, &l).unwrap();
        assert_eq!(read_label_png(&p).unwrap(), l);
    }
}
