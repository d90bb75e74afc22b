//! The papers' printed numbers beside objloc's, for the experiment pages of `objloc report
//! --experiment`: one [`Comparison`] per experiment output (a JSON file of `objloc experiment`),
//! each group a figure or table of a paper with its printed numbers, objloc's measured ones
//! from the JSON, and objloc's drawing of that figure.
//!
//! Only numbers printed in the papers' text are quoted (`shared/seeds/000_*`: GLSOR-3D,
//! Tables I and II; `shared/seeds/001_*`: Park et al. 2009, Table 1, 3, 5 and Fig. 20b, 26b).
//! Where a paper has no counterpart (the kidnap and fused experiments) the table says so.

use crate::html_report::{Comparison, ComparisonGroup, Figure, ReportError};
use serde_json::Value;
use std::path::Path;

/// Mean and median of one error distribution printed by a paper.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PrintedErrors {
    /// Where it is printed.
    pub source: &'static str,
    /// Mean |Δx| (mm), |Δy| (mm), |Δθ| (°).
    pub mean: [f64; 3],
    /// Median |Δx| (mm), |Δy| (mm), |Δθ| (°).
    pub median: [f64; 3],
    /// Test positions.
    pub positions: usize,
}

/// Hybrid maps, home-like environment, 150 test positions (Sec. 5.1, Fig. 20b): "the mean and
/// median errors were less than (38.61 mm, 39.95 mm, 2.91°) and (30.54 mm, 33.47 mm, 2.62°)".
pub const HYBRID_HOME: PrintedErrors = PrintedErrors {
    source: "Fig. 20b",
    mean: [38.61, 39.95, 2.91],
    median: [30.54, 33.47, 2.62],
    positions: 150,
};

/// Hybrid maps, office-like environment, 220 test positions (Sec. 5.2, Fig. 26b):
/// "(38.39 mm, 39.68 mm, 5.26°) and (30.16 mm, 34.98 mm, 4.08°)".
pub const HYBRID_OFFICE: PrintedErrors = PrintedErrors {
    source: "Fig. 26b",
    mean: [38.39, 39.68, 5.26],
    median: [30.16, 34.98, 4.08],
    positions: 220,
};

/// One dynamic test position of the hybrid-map paper: its printed error (x mm, y mm, θ°).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PrintedPosition {
    /// Where it is printed and what it is.
    pub source: &'static str,
    /// Error of the fine pose.
    pub error: [f64; 3],
}

/// Home, dynamic situation, one position relative to node 3 (Table 3, "Error" row; the signs
/// are lost in the text, the magnitudes are printed).
pub const HYBRID_HOME_DYNAMIC: PrintedPosition = PrintedPosition {
    source: "Table 3 (one position, node 3)",
    error: [11.74, 13.58, 0.16],
};

/// Office, dynamic situation, one position near node 2 (Table 5, dynamic "Error" row).
pub const HYBRID_OFFICE_DYNAMIC: PrintedPosition = PrintedPosition {
    source: "Table 5 (one position, node 2)",
    error: [42.09, 16.22, 0.94],
};

/// Node alignment errors of the home's four arcs (Table 1, "Error" column; magnitudes):
/// 1–2, 2–3, 3–4, 3–5.
pub const HYBRID_ALIGNMENT: [[f64; 3]; 4] = [
    [32.63, 39.91, 0.86],
    [45.94, 33.64, 0.72],
    [8.21, 42.14, 1.44],
    [12.42, 16.64, 1.62],
];

/// One row of GLSOR-3D's Tables I and II: final errors, position (m) and angle (°).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PrintedFinal {
    /// Object set as objloc's experiment names it (`single`, `pairs`, `all`).
    pub objects: &'static str,
    /// The update (objloc's name): `glsor3d` (Table I) or `position` (Table II).
    pub update: &'static str,
    /// Mean, median position error (m).
    pub position_m: [f64; 2],
    /// Mean, median angle error (°).
    pub angle_deg: [f64; 2],
}

/// GLSOR-3D Table I (with descriptors) and Table II (without: position only). The paper's
/// "5 Obj." row has no objloc counterpart and is left out.
pub const GLSOR3D_TABLES: [PrintedFinal; 5] = [
    PrintedFinal {
        objects: "single",
        update: "glsor3d",
        position_m: [0.2279, 0.2057],
        angle_deg: [7.4610, 6.6865],
    },
    PrintedFinal {
        objects: "pairs",
        update: "glsor3d",
        position_m: [0.1271, 0.1243],
        angle_deg: [2.9535, 2.5121],
    },
    PrintedFinal {
        objects: "all",
        update: "glsor3d",
        position_m: [0.1847, 0.1586],
        angle_deg: [5.0142, 4.8695],
    },
    PrintedFinal {
        objects: "pairs",
        update: "position",
        position_m: [2.5232, 3.1588],
        angle_deg: [118.3304, 174.0345],
    },
    PrintedFinal {
        objects: "all",
        update: "position",
        position_m: [1.7716, 0.2894],
        angle_deg: [69.1357, 7.3522],
    },
];

fn num(v: &Value, key: &str) -> Option<f64> {
    v.get(key)?.as_f64()
}

fn triple(v: [f64; 3], unit: [&str; 3]) -> String {
    format!(
        "{:.2} {}, {:.2} {}, {:.2}{}",
        v[0], unit[0], v[1], unit[1], v[2], unit[2]
    )
}

const MM_DEG: [&str; 3] = ["mm", "mm", "°"];

/// A figure of `dir` if the file is there.
fn figure(dir: &Path, name: &str, caption: String) -> Result<Option<Figure>, ReportError> {
    let path = dir.join(name);
    if path.is_file() {
        Figure::from_file(&path, caption).map(Some)
    } else {
        Ok(None)
    }
}

/// The comparison for one experiment output `json` (the file's parsed contents), whose
/// figures are in `dir`; `None` for a file that is no experiment's result.
///
/// # Errors
/// A figure file exists but cannot be read.
pub fn comparison(dir: &Path, name: &str, json: &Value) -> Result<Option<Comparison>, ReportError> {
    if json.pointer("/config/env").is_some() && json.get("per_trial").is_some() {
        return hybrid(dir, name, json).map(Some);
    }
    let rows = json.get("rows").and_then(Value::as_array);
    if let Some(rows) = rows {
        if rows.iter().any(|r| r.get("update").is_some()) {
            return glsor3d(dir, name, rows).map(Some);
        }
        if rows.iter().any(|r| r.get("mode").is_some()) {
            return Ok(Some(fused(name, rows)));
        }
    }
    if json.get("detection_rate").is_some() && json.get("false_alarm_rate").is_some() {
        return Ok(Some(kidnap(name, json)));
    }
    Ok(None)
}

fn hybrid(dir: &Path, name: &str, json: &Value) -> Result<Comparison, ReportError> {
    let env = json
        .pointer("/config/env")
        .and_then(Value::as_str)
        .unwrap_or("home");
    let dynamic = json
        .pointer("/config/dynamic")
        .and_then(Value::as_bool)
        .unwrap_or(false);
    let (printed, single) = match env {
        "office" => (HYBRID_OFFICE, HYBRID_OFFICE_DYNAMIC),
        _ => (HYBRID_HOME, HYBRID_HOME_DYNAMIC),
    };
    let trials = num(json, "trials").unwrap_or(0.0);
    let mean = [
        num(json, "mean_abs_x_mm"),
        num(json, "mean_abs_y_mm"),
        num(json, "mean_abs_theta_deg"),
    ];
    let median = [
        num(json, "median_abs_x_mm"),
        num(json, "median_abs_y_mm"),
        num(json, "median_abs_theta_deg"),
    ];
    let show = |v: [Option<f64>; 3]| match v {
        [Some(a), Some(b), Some(c)] => triple([a, b, c], MM_DEG),
        _ => "-".into(),
    };
    let success = num(json, "success_rate").map_or("-".into(), |s| format!("{:.1} %", 100.0 * s));
    let scene = if dynamic { "dynamic" } else { "static" };
    let mut groups = Vec::new();
    let fig20 = figure(
        dir,
        "fig20_error_distribution.png",
        format!(
            "objloc's Fig. {}: truth and estimate at every test position, and the error \
             distribution with the paper's mean dashed",
            if env == "office" { "26" } else { "20" }
        ),
    )?;
    if dynamic {
        groups.push(ComparisonGroup {
            reference: format!("{} ({env}, dynamic)", single.source),
            rows: vec![
                vec![
                    "|error| x, y, θ".into(),
                    triple(single.error, MM_DEG),
                    format!("mean {} over {trials:.0} positions", show(mean)),
                ],
                vec!["median".into(), "- (one position)".into(), show(median)],
                vec![
                    "success (right node, < 0.1 m, < 2°)".into(),
                    "- (not reported)".into(),
                    success.clone(),
                ],
            ],
            figure: fig20,
        });
    } else {
        groups.push(ComparisonGroup {
            reference: format!(
                "{} ({env}, {} positions)",
                printed.source, printed.positions
            ),
            rows: vec![
                vec![
                    "mean |Δx|, |Δy|, |Δθ|".into(),
                    triple(printed.mean, MM_DEG),
                    format!("{} ({trials:.0} positions)", show(mean)),
                ],
                vec![
                    "median |Δx|, |Δy|, |Δθ|".into(),
                    triple(printed.median, MM_DEG),
                    show(median),
                ],
                vec![
                    "success (right node, < 0.1 m, < 2°)".into(),
                    "- (not reported)".into(),
                    success.clone(),
                ],
            ],
            figure: fig20,
        });
    }
    let alignment: Vec<[f64; 3]> = json
        .get("alignment")
        .and_then(Value::as_array)
        .map(|a| {
            a.iter()
                .filter_map(|r| {
                    let e = r.get("error")?.as_array()?;
                    Some([
                        e.first()?.as_f64()?,
                        e.get(1)?.as_f64()?,
                        e.get(2)?.as_f64()?,
                    ])
                })
                .collect()
        })
        .unwrap_or_default();
    let mean_abs = |rows: &[[f64; 3]]| -> [f64; 3] {
        let n = rows.len().max(1) as f64;
        std::array::from_fn(|k| rows.iter().map(|r| r[k].abs()).sum::<f64>() / n)
    };
    let paper_alignment = if env == "home" {
        format!(
            "{} (mean of the 4 printed |errors|)",
            triple(mean_abs(&HYBRID_ALIGNMENT), MM_DEG)
        )
    } else {
        "- (Fig. 22 prints no numbers)".into()
    };
    groups.push(ComparisonGroup {
        reference: if env == "home" {
            "Table 1, Fig. 13 (node alignment)".into()
        } else {
            "Fig. 22 (node alignment)".into()
        },
        rows: vec![vec![
            "mean |alignment error| x, y, θ per arc".into(),
            paper_alignment,
            if alignment.is_empty() {
                "-".into()
            } else {
                format!(
                    "{} ({} arcs)",
                    triple(mean_abs(&alignment), MM_DEG),
                    alignment.len()
                )
            },
        ]],
        figure: figure(
            dir,
            "fig13_alignment_map.png",
            format!(
                "objloc's Fig. {}: every node's depth map in its aligned frame, over the true \
                 walls",
                if env == "office" { "22" } else { "13" }
            ),
        )?,
    });
    groups.push(ComparisonGroup {
        reference: "Fig. 16 (samples converging into the correct node)".into(),
        rows: vec![vec![
            "numbers".into(),
            "- (a figure only: 300 samples, the last snapshot after the 8th iteration)".into(),
            format!(
                "mean {:.0} SSM iterations per position",
                json.get("per_trial")
                    .and_then(Value::as_array)
                    .map_or(f64::NAN, |t| {
                        let it: Vec<f64> = t
                            .iter()
                            .filter_map(|r| r.get("iterations")?.as_f64())
                            .collect();
                        it.iter().sum::<f64>() / it.len().max(1) as f64
                    })
            ),
        ]],
        figure: figure(
            dir,
            "fig16_sample_convergence.png",
            "objloc's Fig. 16: the samples at the start, after the 3rd iteration and at the end"
                .into(),
        )?,
    });
    Ok(Comparison {
        caption: format!("hybrid maps, {env}, {scene} ({name}): the paper beside objloc"),
        groups,
    })
}

fn glsor3d(dir: &Path, name: &str, rows: &[Value]) -> Result<Comparison, ReportError> {
    let find = |objects: &str, update: &str| {
        rows.iter().find(|r| {
            r.get("objects").and_then(Value::as_str) == Some(objects)
                && r.get("update").and_then(Value::as_str) == Some(update)
        })
    };
    let mut table1 = Vec::new();
    let mut table2 = Vec::new();
    for p in GLSOR3D_TABLES {
        let ours = find(p.objects, p.update).map_or("- (not run)".to_string(), |r| {
            format!(
                "{:.3}, {:.3} m; {:.2}, {:.2}° ({:.0} runs, {:.0} % within 0.3 m, 10°)",
                num(r, "mean_position_m").unwrap_or(f64::NAN),
                num(r, "median_position_m").unwrap_or(f64::NAN),
                num(r, "mean_heading_deg").unwrap_or(f64::NAN),
                num(r, "median_heading_deg").unwrap_or(f64::NAN),
                num(r, "runs").unwrap_or(0.0),
                100.0 * num(r, "success_rate").unwrap_or(f64::NAN),
            )
        });
        let row = vec![
            format!(
                "{}, mean and median",
                match p.objects {
                    "single" => "single objects",
                    "pairs" => "object pairs",
                    _ => "all objects",
                }
            ),
            format!(
                "{:.3}, {:.3} m; {:.2}, {:.2}°",
                p.position_m[0], p.position_m[1], p.angle_deg[0], p.angle_deg[1]
            ),
            ours,
        ];
        if p.update == "glsor3d" {
            table1.push(row);
        } else {
            table2.push(row);
        }
    }
    Ok(Comparison {
        caption: format!("GLSOR-3D ({name}): the paper's final errors beside objloc's"),
        groups: vec![
            ComparisonGroup {
                reference: "Table I (with descriptors; objloc's glsor3d update)".into(),
                rows: table1,
                figure: figure(
                    dir,
                    "fig7_error_per_step.png",
                    "objloc's Fig. 7: mean error per step of each update (the paper's Fig. 7 \
                     prints no numbers)"
                        .into(),
                )?,
            },
            ComparisonGroup {
                reference: "Table II (without descriptors; objloc's position update)".into(),
                rows: table2,
                figure: None,
            },
        ],
    })
}

fn fused(name: &str, rows: &[Value]) -> Comparison {
    let table = rows
        .iter()
        .map(|r| {
            vec![
                format!(
                    "{} mode, mean final error",
                    r.get("mode").and_then(Value::as_str).unwrap_or("?")
                ),
                "- (neither paper fuses objects and layout)".into(),
                format!(
                    "{:.3} m, {:.2}° (median {:.3} m, {:.2}°; {:.0} % succeed)",
                    num(r, "mean_final_position_m").unwrap_or(f64::NAN),
                    num(r, "mean_final_heading_deg").unwrap_or(f64::NAN),
                    num(r, "median_final_position_m").unwrap_or(f64::NAN),
                    num(r, "median_final_heading_deg").unwrap_or(f64::NAN),
                    100.0 * num(r, "success_rate").unwrap_or(f64::NAN),
                ),
            ]
        })
        .collect();
    Comparison {
        caption: format!(
            "objects and layout in one filter ({name}); for scale, the papers' own: GLSOR-3D \
             Table I all objects 0.185 m, 5.01° mean; hybrid maps Fig. 20b home 38.61, 39.95 mm, \
             2.91° mean"
        ),
        groups: vec![ComparisonGroup {
            reference: "no counterpart in either paper".into(),
            rows: table,
            figure: None,
        }],
    }
}

fn kidnap(name: &str, json: &Value) -> Comparison {
    let pct = |k: &str| num(json, k).map_or("-".into(), |v| format!("{:.1} %", 100.0 * v));
    let steps = |k: &str| num(json, k).map_or("-".into(), |v| format!("{v:.1}"));
    let none = || "- (no kidnap experiment in either paper)".to_string();
    Comparison {
        caption: format!("kidnapped robot ({name})"),
        groups: vec![ComparisonGroup {
            reference: "no counterpart in either paper".into(),
            rows: vec![
                vec!["recovered".into(), none(), pct("success_rate")],
                vec![
                    "median steps to recover".into(),
                    none(),
                    steps("median_steps_to_recover"),
                ],
                vec![
                    "failure flag raised after the kidnap".into(),
                    none(),
                    pct("detection_rate"),
                ],
                vec![
                    "false alarms while localized".into(),
                    none(),
                    pct("false_alarm_rate"),
                ],
            ],
            figure: None,
        }],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_hybrid_result_is_set_against_fig_20b() {
        let dir = tempfile::tempdir().unwrap();
        let json: Value = serde_json::from_str(
            r#"{"config": {"env": "home", "dynamic": false}, "trials": 30,
                "mean_abs_x_mm": 2.5, "mean_abs_y_mm": 4.0, "mean_abs_theta_deg": 0.15,
                "median_abs_x_mm": 2.0, "median_abs_y_mm": 3.0, "median_abs_theta_deg": 0.1,
                "success_rate": 1.0, "alignment": [{"error": [-3.0, 1.0, 0.1]}],
                "per_trial": [{"iterations": 7}, {"iterations": 9}]}"#,
        )
        .unwrap();
        let c = comparison(dir.path(), "hybrid.json", &json)
            .unwrap()
            .unwrap();
        let g = &c.groups[0];
        assert_eq!(g.reference, "Fig. 20b (home, 150 positions)");
        assert_eq!(g.rows[0][1], "38.61 mm, 39.95 mm, 2.91°");
        assert_eq!(g.rows[0][2], "2.50 mm, 4.00 mm, 0.15° (30 positions)");
        assert!(g.figure.is_none(), "no PNG in the directory");
        assert_eq!(c.groups[1].rows[0][2], "3.00 mm, 1.00 mm, 0.10° (1 arcs)");
        assert_eq!(c.groups[2].rows[0][2], "mean 8 SSM iterations per position");
        // The office quotes Fig. 26b, dynamic runs the one printed dynamic position.
        let mut office = json.clone();
        office["config"]["env"] = "office".into();
        office["config"]["dynamic"] = true.into();
        let c = comparison(dir.path(), "h", &office).unwrap().unwrap();
        assert_eq!(
            c.groups[0].reference,
            "Table 5 (one position, node 2) (office, dynamic)"
        );
        assert_eq!(c.groups[0].rows[0][1], "42.09 mm, 16.22 mm, 0.94°");
    }

    #[test]
    fn glsor3d_rows_meet_tables_i_and_ii_and_other_json_is_left() {
        let dir = tempfile::tempdir().unwrap();
        let json: Value = serde_json::from_str(
            r#"{"rows": [{"objects": "pairs", "update": "glsor3d", "runs": 30,
                "mean_position_m": 0.093, "median_position_m": 0.065, "mean_heading_deg": 2.0,
                "median_heading_deg": 1.4, "success_rate": 1.0}]}"#,
        )
        .unwrap();
        let c = comparison(dir.path(), "runs.json", &json).unwrap().unwrap();
        let t1 = &c.groups[0].rows;
        assert_eq!(t1.len(), 3);
        assert_eq!(t1[1][1], "0.127, 0.124 m; 2.95, 2.51°");
        assert!(
            t1[1][2].starts_with("0.093, 0.065 m; 2.00, 1.40° (30 runs"),
            "{}",
            t1[1][2]
        );
        assert_eq!(t1[0][2], "- (not run)");
        let other: Value = serde_json::from_str(r#"{"rows": [{"a": 1}]}"#).unwrap();
        assert!(comparison(dir.path(), "x", &other).unwrap().is_none());
    }
}
