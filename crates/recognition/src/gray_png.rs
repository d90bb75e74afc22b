//! Masks and label images as 8- or 16-bit grayscale PNGs (segmenters write either).

use objloc_core::FormatError;
use objloc_mesh::png16::MAX_PIXELS;
use std::io::BufReader;
use std::path::Path;

/// Reads an 8- or 16-bit grayscale PNG (lower bit depths are expanded to 8) as `u16` values.
pub fn read_gray_png(path: &Path) -> Result<(u32, u32, Vec<u16>), FormatError> {
    let file = std::fs::File::open(path).map_err(|e| FormatError::io(path, e))?;
    let bad =
        |what: &str, e: png::DecodingError| FormatError::file(path, format!("PNG {what}: {e}"));
    let mut decoder = png::Decoder::new(BufReader::new(file));
    decoder.set_transformations(png::Transformations::EXPAND);
    let info = decoder.read_header_info().map_err(|e| bad("header", e))?;
    let (width, height) = (info.width, info.height);
    if u64::from(width) * u64::from(height) > MAX_PIXELS {
        return Err(FormatError::field(
            path,
            "IHDR",
            format!("{width}×{height} pixels is more than the {MAX_PIXELS} this reader accepts"),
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
