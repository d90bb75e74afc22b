//! Recognition's confusion matrix as a heat map: rows are the true classes, columns the
//! predicted ones, each cell shaded by its share of the row and labelled with its count.

use super::{FigureError, fail, register, write_rgb_png};
use plotters::prelude::*;
use std::path::Path;

/// Draws `counts[i][j]` (views of true class `rows[i]` classified as `columns[j]`).
///
/// Rows are normalized before shading so that a class with few test views reads like the
/// others; the printed numbers stay the raw counts.
pub fn confusion_matrix(
    path: &Path,
    title: &str,
    rows: &[String],
    columns: &[String],
    counts: &[Vec<usize>],
) -> Result<(), FigureError> {
    register();
    let err = fail(path);
    if rows.is_empty() || columns.is_empty() || counts.len() != rows.len() {
        return Err(err(format!(
            "{} rows of counts for {} true classes and {} predicted classes",
            counts.len(),
            rows.len(),
            columns.len()
        )));
    }
    if let Some(i) = counts.iter().position(|r| r.len() != columns.len()) {
        return Err(err(format!(
            "row {i} has {} counts, expected {}",
            counts[i].len(),
            columns.len()
        )));
    }
    let cell = 70u32;
    let (left, top) = (140u32, 60u32);
    let (w, h) = (
        left + cell * columns.len() as u32 + 20,
        top + cell * rows.len() as u32 + 110,
    );
    let mut buf = vec![0u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
        let text = |s: &str, x: i32, y: i32, size: i32| {
            Text::new(s.to_string(), (x, y), ("sans-serif", size).into_font())
        };
        root.draw(&text(title, 10, 12, 18))
            .map_err(|e| err(e.to_string()))?;
        for (i, row) in counts.iter().enumerate() {
            let total = row.iter().sum::<usize>().max(1) as f64;
            let y = (top + cell * i as u32) as i32;
            root.draw(&text(&rows[i], 8, y + cell as i32 / 2 - 7, 13))
                .map_err(|e| err(e.to_string()))?;
            for (j, &n) in row.iter().enumerate() {
                let x = (left + cell * j as u32) as i32;
                let share = n as f64 / total;
                let shade = (255.0 * (1.0 - share)) as u8;
                root.draw(&Rectangle::new(
                    [(x, y), (x + cell as i32, y + cell as i32)],
                    RGBColor(shade, shade, 255).filled(),
                ))
                .map_err(|e| err(e.to_string()))?;
                root.draw(&Rectangle::new(
                    [(x, y), (x + cell as i32, y + cell as i32)],
                    BLACK.stroke_width(1),
                ))
                .map_err(|e| err(e.to_string()))?;
                let color = if share > 0.5 { WHITE } else { BLACK };
                root.draw(&Text::new(
                    n.to_string(),
                    (x + cell as i32 / 2 - 10, y + cell as i32 / 2 - 7),
                    ("sans-serif", 15).into_font().color(&color),
                ))
                .map_err(|e| err(e.to_string()))?;
            }
        }
        let bottom = (top + cell * rows.len() as u32) as i32 + 8;
        for (j, c) in columns.iter().enumerate() {
            let x = (left + cell * j as u32) as i32 + 4;
            // Long class names alternate between two lines so that neighbours do not overlap.
            root.draw(&text(c, x, bottom + 18 * (j as i32 % 2), 12))
                .map_err(|e| err(e.to_string()))?;
        }
        root.draw(&text(
            "rows: true class · columns: predicted class",
            10,
            h as i32 - 30,
            13,
        ))
        .map_err(|e| err(e.to_string()))?;
        root.present().map_err(|e| err(e.to_string()))?;
    }
    write_rgb_png(path, w, h, &buf)
}
