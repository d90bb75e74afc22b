//! Recognition measured on views a user recorded: a CSV lists point clouds with their true
//! class (and, optionally, the view angle they were taken from); each is read, described with
//! the library's PVHK parameters and recognised, and the results are summarised as
//! [`crate::evaluate`] summarises rendered views (the same `overall` block, confusion matrix
//! and reliability diagram).
//!
//! **The CSV.** A header line names the columns; `file` and `class` are required,
//! `view_angle_deg` (GLSOR-3D's Eq. 6 angle, in degrees) is optional, any other column is
//! ignored. Fields may be double-quoted (`"a, b.ply"`); blank lines and lines starting with `#`
//! are skipped. `file` is relative to the CSV's folder (or absolute): a PLY or PCD cloud in the
//! camera's optical frame (x right, y down, z forward, metres, the camera at the origin), as a
//! depth camera driver publishes it, or a 16-bit depth PNG of the view alone.

use crate::RecognitionError;
use crate::range_bands::BandedLibrary;
use crate::recognition_eval::{EvalReport, ScoredView, library_indices, report_of};
use crate::recognition_stats::ViewScore;
use crate::recognize::{describe_for, library_pvhk};
use crate::view_input::ViewSource;
use objloc_core::FormatError;
use objloc_core::progress::Progress;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The largest CSV read (bytes): a listing, not the data.
const CSV_LIMIT: u64 = 64 << 20;

/// One row of a views CSV.
#[derive(Debug, Clone, PartialEq)]
pub struct LabelledView {
    /// The view's file (resolved against the CSV's folder).
    pub file: PathBuf,
    /// Its true class, as the library names it.
    pub class: String,
    /// The view angle it was taken from (radians), when the CSV gives one.
    pub view_angle: Option<f64>,
    /// Its line in the CSV (1-based), for messages.
    pub line: usize,
}

/// Splits one CSV line into fields: commas separate, double quotes enclose a field that may
/// hold commas, `""` inside quotes is a quote.
fn fields(line: &str) -> Result<Vec<String>, &'static str> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                cur.push('"');
                chars.next();
            }
            ('"', true) => quoted = false,
            ('"', false) if cur.trim().is_empty() => {
                cur.clear();
                quoted = true;
            }
            (',', false) => out.push(std::mem::take(&mut cur).trim().to_string()),
            (c, _) => cur.push(c),
        }
    }
    if quoted {
        return Err("has a quote that is not closed");
    }
    out.push(cur.trim().to_string());
    Ok(out)
}

/// Reads a views CSV (see the module documentation).
pub fn read_views_csv(path: &Path) -> Result<Vec<LabelledView>, FormatError> {
    let text = objloc_core::error::read_text_limited(path, CSV_LIMIT)?;
    let base = path.parent().unwrap_or(Path::new("."));
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim_end_matches('\r')))
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    let Some((header_line, header)) = lines.next() else {
        return Err(FormatError::file(
            path,
            "is empty: expected a header line `file,class[,view_angle_deg]` and one row per view",
        ));
    };
    let header = fields(header).map_err(|e| FormatError::line(path, header_line, e))?;
    let column = |name: &str| header.iter().position(|h| h.eq_ignore_ascii_case(name));
    let (Some(file_col), Some(class_col)) = (column("file"), column("class")) else {
        return Err(FormatError::line(
            path,
            header_line,
            format!(
                "header `{}` lacks a column `file` or `class` (expected `file,class[,view_angle_deg]`)",
                header.join(",")
            ),
        ));
    };
    let angle_col = column("view_angle_deg");
    let mut views = Vec::new();
    for (line, l) in lines {
        let f = fields(l).map_err(|e| FormatError::line(path, line, e))?;
        let get = |c: usize, name: &str| -> Result<&str, FormatError> {
            match f.get(c).map(String::as_str) {
                Some(v) if !v.is_empty() => Ok(v),
                _ => Err(FormatError::line(
                    path,
                    line,
                    format!("field `{name}` is empty or missing"),
                )),
            }
        };
        let file = PathBuf::from(get(file_col, "file")?);
        let class = get(class_col, "class")?.to_string();
        let view_angle = match angle_col.and_then(|c| f.get(c)).map(|s| s.trim()) {
            None | Some("") => None,
            Some(v) => match v.parse::<f64>() {
                Ok(a) if a.is_finite() => Some(a.to_radians()),
                _ => {
                    return Err(FormatError::line(
                        path,
                        line,
                        format!("field `view_angle_deg`: `{v}` is not a finite number of degrees"),
                    ));
                }
            },
        };
        views.push(LabelledView {
            file: if file.is_absolute() {
                file
            } else {
                base.join(file)
            },
            class,
            view_angle,
            line,
        });
    }
    if views.is_empty() {
        return Err(FormatError::file(path, "lists no views (only a header)"));
    }
    Ok(views)
}

/// Recognises every view of `views` against `library` and summarises the results. A view
/// whose class the library lacks is an error naming its CSV line; a view PVHK cannot describe
/// (too few points, cut by the image border, …) is counted as rejected, with up to five
/// examples in the report. `refine_view_angle` as [`crate::EvalConfig::refine_view_angle`].
///
/// Tells `progress` as each view is read.
pub fn evaluate_labelled_views(
    library: &BandedLibrary,
    views: &[LabelledView],
    refine_view_angle: bool,
    csv: &Path,
    progress: &dyn Progress,
) -> Result<EvalReport, RecognitionError> {
    let mut classes: Vec<String> = Vec::new();
    for v in views {
        if !library.models().iter().any(|m| m.class == v.class) {
            return Err(FormatError::line(
                csv,
                v.line,
                format!(
                    "class `{}` is not in the model library (it has {})",
                    v.class,
                    library
                        .models()
                        .iter()
                        .map(|m| m.class.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            )
            .into());
        }
        if !classes.contains(&v.class) {
            classes.push(v.class.clone());
        }
    }
    let lib_index = library_indices(library, &classes)?;
    // Refuse a library of mixed PVHK parameters before reading any view.
    library_pvhk(library)?;
    let start = Instant::now();
    let mut rejected = vec![0usize; classes.len()];
    let mut examples = Vec::new();
    let mut scored = Vec::with_capacity(views.len());
    progress.start(views.len(), "labelled views");
    for v in views {
        let c = classes
            .iter()
            .position(|x| *x == v.class)
            .expect("listed above");
        let described = describe_for(library, &ViewSource::from_path(&v.file)?);
        progress.advance(1);
        let (descriptor, depth) = match described {
            Ok(x) => x,
            // A file that cannot be read is the user's to fix; a view PVHK refuses is data.
            Err(RecognitionError::Format(e)) => return Err(e.into()),
            Err(e) => {
                rejected[c] += 1;
                if examples.len() < 5 {
                    examples.push(format!("line {}: {e}", v.line));
                }
                continue;
            }
        };
        let table = library.likelihoods(&descriptor, depth)?;
        scored.push(ScoredView {
            class_index: c,
            score: ViewScore::of(&table, lib_index[c], v.view_angle, refine_view_angle),
            range_m: depth,
        });
    }
    let mut report = report_of(library, &classes, &lib_index, &scored, &rejected);
    report.rejection_examples = examples;
    report.ms_per_view = start.elapsed().as_secs_f64() * 1e3 / views.len().max(1) as f64;
    Ok(report)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn csv(text: &str) -> (tempfile::TempDir, PathBuf) {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("views.csv");
        std::fs::write(&p, text).unwrap();
        (dir, p)
    }

    #[test]
    fn rows_resolve_against_the_csv_and_ignore_other_columns() {
        let (dir, p) = csv(
            "# my views\nid,file,class,view_angle_deg,notes\n1,a.ply,chair,90,front\n\n2,\"sub/b, c.pcd\",bed,,\"x, y\"\n",
        );
        let v = read_views_csv(&p).unwrap();
        assert_eq!(v.len(), 2);
        assert_eq!(v[0].file, dir.path().join("a.ply"));
        assert_eq!(v[0].class, "chair");
        assert!((v[0].view_angle.unwrap() - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
        assert_eq!(v[0].line, 3);
        assert_eq!(v[1].file, dir.path().join("sub/b, c.pcd"));
        assert_eq!(v[1].view_angle, None);
        assert_eq!(v[1].line, 5);
    }

    #[test]
    fn bad_listings_name_the_line_and_field() {
        for (text, needle) in [
            ("", "is empty"),
            (
                "file,label\na.ply,chair\n",
                "lacks a column `file` or `class`",
            ),
            ("file,class\n", "lists no views"),
            ("file,class\n,chair\n", "views.csv:2: field `file` is empty"),
            (
                "file,class,view_angle_deg\na.ply,chair,north\n",
                "`north` is not a finite",
            ),
            (
                "file,class\n\"a.ply,chair\n",
                "views.csv:2: has a quote that is not closed",
            ),
        ] {
            let (_d, p) = csv(text);
            let e = read_views_csv(&p).unwrap_err().to_string();
            assert!(e.contains(needle), "{text:?}: {e}");
        }
    }
}
