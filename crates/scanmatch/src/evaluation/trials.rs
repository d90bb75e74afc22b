//! The fixed Table 4 trials of `shared/data/laser/table4-trials-k1.csv`.
//!
//! Columns (header required, any order): `log` (intel, fr079), `k`, `trial`, scan indices `i`,
//! `j` (0-based FLASER counts), the reference relative pose `ref_x ref_y ref_th` =
//! inverse(corrected_i) ∘ corrected_j, the perturbation `pert_*` and the start `init_*` =
//! ref ∘ pert (metres, radians). Scan j is matched onto scan i.

use objloc_core::{FormatError, Se2};
use std::path::Path;

/// One trial.
#[derive(Debug, Clone, PartialEq)]
pub struct Trial {
    /// Log name as in the file (`intel`, `fr079`).
    pub log: String,
    /// Pair spacing (j − i).
    pub k: usize,
    /// Trial number within the log.
    pub trial: usize,
    /// Reference scan index.
    pub i: usize,
    /// Current scan index.
    pub j: usize,
    /// inverse(corrected_i) ∘ corrected_j.
    pub reference: Se2,
    /// The perturbation applied to the reference.
    pub perturbation: Se2,
    /// The matcher's start, reference ∘ perturbation.
    pub initial: Se2,
}

const COLUMNS: [&str; 14] = [
    "log", "k", "trial", "i", "j", "ref_x", "ref_y", "ref_th", "pert_x", "pert_y", "pert_th",
    "init_x", "init_y", "init_th",
];

/// Reads the trials file (at most 16 MiB).
pub fn load_trials(path: &Path) -> Result<Vec<Trial>, FormatError> {
    let text = objloc_core::error::read_text_limited(path, 16 << 20)?;
    parse_trials(&text, path)
}

/// Parses trials text; `path` only names the source in errors.
pub fn parse_trials(text: &str, path: &Path) -> Result<Vec<Trial>, FormatError> {
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    let (_, header) = lines
        .next()
        .ok_or_else(|| FormatError::file(path, "is empty, expected a CSV header"))?;
    let names: Vec<&str> = header.split(',').map(str::trim).collect();
    let mut column = [0usize; 14];
    for (slot, want) in column.iter_mut().zip(COLUMNS) {
        *slot = names.iter().position(|n| *n == want).ok_or_else(|| {
            FormatError::line(
                path,
                1,
                format!(
                    "header lacks column `{want}` (expected {})",
                    COLUMNS.join(",")
                ),
            )
        })?;
    }
    let mut trials = Vec::new();
    for (index, line) in lines {
        let number = index + 1;
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        if fields.len() != names.len() {
            return Err(FormatError::line(
                path,
                number,
                format!("has {} fields, expected {}", fields.len(), names.len()),
            ));
        }
        let get = |c: usize| fields[column[c]];
        let int = |c: usize| {
            get(c).parse::<usize>().map_err(|_| {
                FormatError::line(
                    path,
                    number,
                    format!(
                        "`{}` = `{}` is not a non-negative integer",
                        COLUMNS[c],
                        get(c)
                    ),
                )
            })
        };
        let num = |c: usize| match get(c).parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(FormatError::line(
                path,
                number,
                format!("`{}` = `{}` is not a finite number", COLUMNS[c], get(c)),
            )),
        };
        let pose = |c: usize| -> Result<Se2, FormatError> {
            Ok(Se2::new(num(c)?, num(c + 1)?, num(c + 2)?))
        };
        trials.push(Trial {
            log: get(0).to_string(),
            k: int(1)?,
            trial: int(2)?,
            i: int(3)?,
            j: int(4)?,
            reference: pose(5)?,
            perturbation: pose(8)?,
            initial: pose(11)?,
        });
    }
    Ok(trials)
}

#[cfg(test)]
mod tests {
    use super::*;

    const HEADER: &str =
        "log,k,trial,i,j,ref_x,ref_y,ref_th,pert_x,pert_y,pert_th,init_x,init_y,init_th";

    #[test]
    fn parses_rows_and_names_bad_fields() {
        let ok = format!("{HEADER}\nintel,1,0,3,4,0.1,0,0.01,0.2,-0.1,0.5,0.3,-0.1,0.51\n");
        let t = parse_trials(&ok, Path::new("t.csv")).unwrap();
        assert_eq!((t[0].i, t[0].j, t[0].log.as_str()), (3, 4, "intel"));
        assert!((t[0].initial.theta - 0.51).abs() < 1e-12);
        let bad = format!("{HEADER}\nintel,1,0,3,4,0.1,zero,0.01,0.2,-0.1,0.5,0.3,-0.1,0.51\n");
        let e = parse_trials(&bad, Path::new("t.csv"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("t.csv:2") && e.contains("ref_y"), "{e}");
        let short = format!("{HEADER}\nintel,1,0\n");
        assert!(
            parse_trials(&short, Path::new("t.csv"))
                .unwrap_err()
                .to_string()
                .contains("3 fields")
        );
        assert!(
            parse_trials("log,k\n", Path::new("t.csv"))
                .unwrap_err()
                .to_string()
                .contains("trial")
        );
    }
}
