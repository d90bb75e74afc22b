//! One self-contained HTML page of a run or an experiment: sections of text, tables and PNG
//! figures, the figures embedded as data URIs so that `index.html` can be mailed or archived
//! alone and opens offline.
//!
//! The page carries a few lines of script that count the figures the browser could decode and
//! write the count into `<body data-figures-loaded>`; objloc's headless-browser test reads it.

use base64::Engine;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Why a report could not be written.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// The output directory or the page could not be written.
    #[error("{path}: cannot write the report: {source}")]
    Write {
        /// The file or directory.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
    /// A figure file named in the report could not be read.
    #[error("{path}: cannot read the figure: {source}")]
    Figure {
        /// The figure file.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
}

/// A page: a title, a few lines of introduction, and sections.
#[derive(Debug, Clone, Default)]
pub struct Report {
    /// The page title (also the first heading).
    pub title: String,
    /// Paragraphs under the title: what was run, with which command.
    pub intro: Vec<String>,
    /// The sections, in order.
    pub sections: Vec<Section>,
}

/// One section: a heading, then paragraphs, comparisons, tables and figures, in that order.
#[derive(Debug, Clone, Default)]
pub struct Section {
    /// The section heading.
    pub heading: String,
    /// Paragraphs of plain text.
    pub paragraphs: Vec<String>,
    /// The papers' numbers beside objloc's, each with objloc's figure.
    pub comparisons: Vec<Comparison>,
    /// Tables of values.
    pub tables: Vec<Table>,
    /// PNG figures.
    pub figures: Vec<Figure>,
}

/// A table: a caption, column names and rows of already formatted cells.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Table {
    /// Shown above the table.
    pub caption: String,
    /// Column names.
    pub header: Vec<String>,
    /// Rows of cells, each as long as `header`.
    pub rows: Vec<Vec<String>>,
}

/// One table of a paper's printed numbers beside objloc's measured ones: per group (a figure
/// or table of the paper) rows of (quantity, paper, objloc), then objloc's figure of it across
/// the table's width.
#[derive(Debug, Clone, Default)]
pub struct Comparison {
    /// Shown above the table.
    pub caption: String,
    /// One group per figure or table of the paper.
    pub groups: Vec<ComparisonGroup>,
}

/// The rows of one of a paper's figures or tables, and objloc's figure of it.
#[derive(Debug, Clone, Default)]
pub struct ComparisonGroup {
    /// Which figure or table of the paper, e.g. "Fig. 20b (home, 150 positions)".
    pub reference: String,
    /// Rows of (quantity, the paper's printed number, objloc's measured number).
    pub rows: Vec<Vec<String>>,
    /// objloc's drawing of the figure, shown under the rows.
    pub figure: Option<Figure>,
}

/// A PNG figure and its caption.
#[derive(Debug, Clone)]
pub struct Figure {
    /// Shown under the figure.
    pub caption: String,
    /// The encoded PNG.
    pub png: Vec<u8>,
}

impl Figure {
    /// Reads a PNG file; the caption is given.
    pub fn from_file(path: &Path, caption: impl Into<String>) -> Result<Self, ReportError> {
        let png = std::fs::read(path).map_err(|source| ReportError::Figure {
            path: path.display().to_string(),
            source,
        })?;
        Ok(Self {
            caption: caption.into(),
            png,
        })
    }
}

impl Report {
    /// The whole page as one HTML document.
    #[must_use]
    pub fn to_html(&self) -> String {
        let figures: usize = self
            .sections
            .iter()
            .map(|s| {
                s.figures.len()
                    + s.comparisons
                        .iter()
                        .flat_map(|c| &c.groups)
                        .filter(|g| g.figure.is_some())
                        .count()
            })
            .sum();
        let mut h = String::new();
        let _ = write!(
            h,
            "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
             <title>{}</title>\n<style>{STYLE}</style>\n</head>\n\
             <body data-figures=\"{figures}\" data-figures-loaded=\"pending\">\n<h1>{}</h1>\n",
            escape(&self.title),
            escape(&self.title)
        );
        for p in &self.intro {
            let _ = writeln!(h, "<p>{}</p>", escape(p));
        }
        if self.sections.len() > 1 {
            h.push_str("<nav><ul>\n");
            for (i, s) in self.sections.iter().enumerate() {
                let _ = writeln!(h, "<li><a href=\"#s{i}\">{}</a></li>", escape(&s.heading));
            }
            h.push_str("</ul></nav>\n");
        }
        for (i, s) in self.sections.iter().enumerate() {
            let _ = writeln!(h, "<section id=\"s{i}\">\n<h2>{}</h2>", escape(&s.heading));
            for p in &s.paragraphs {
                let _ = writeln!(h, "<p>{}</p>", escape(p));
            }
            for c in &s.comparisons {
                write_comparison(&mut h, c);
            }
            for t in &s.tables {
                write_table(&mut h, t);
            }
            for f in &s.figures {
                write_figure(&mut h, f);
                h.push('\n');
            }
            h.push_str("</section>\n");
        }
        h.push_str(SCRIPT);
        h.push_str("</body>\n</html>\n");
        h
    }

    /// Writes `dir/index.html` (creating `dir`), atomically; returns its path.
    pub fn write(&self, dir: &Path) -> Result<PathBuf, ReportError> {
        std::fs::create_dir_all(dir).map_err(|source| ReportError::Write {
            path: dir.display().to_string(),
            source,
        })?;
        let path = dir.join("index.html");
        objloc_core::error::write_atomic(&path, self.to_html().as_bytes()).map_err(|e| {
            ReportError::Write {
                path: path.display().to_string(),
                source: std::io::Error::other(e.to_string()),
            }
        })?;
        Ok(path)
    }
}

fn write_figure(h: &mut String, f: &Figure) {
    let data = base64::engine::general_purpose::STANDARD.encode(&f.png);
    let _ = write!(
        h,
        "<figure><img class=\"figure\" alt=\"{c}\" src=\"data:image/png;base64,{data}\">\
         <figcaption>{c}</figcaption></figure>",
        c = escape(&f.caption)
    );
}

fn write_comparison(h: &mut String, c: &Comparison) {
    h.push_str("<table class=\"comparison\">\n");
    if !c.caption.is_empty() {
        let _ = writeln!(h, "<caption>{}</caption>", escape(&c.caption));
    }
    h.push_str(
        "<thead><tr><th>paper</th><th>quantity</th><th>paper (printed)</th>\
         <th>objloc (measured)</th></tr></thead>\n<tbody>\n",
    );
    for g in &c.groups {
        for (i, r) in g.rows.iter().enumerate() {
            h.push_str("<tr>");
            if i == 0 {
                let _ = write!(
                    h,
                    "<th rowspan=\"{}\" scope=\"rowgroup\">{}</th>",
                    g.rows.len(),
                    escape(&g.reference)
                );
            }
            for cell in r {
                let _ = write!(h, "<td>{}</td>", escape(cell));
            }
            h.push_str("</tr>\n");
        }
        if let Some(f) = &g.figure {
            h.push_str("<tr><td class=\"figure\" colspan=\"4\">");
            write_figure(h, f);
            h.push_str("</td></tr>\n");
        }
    }
    h.push_str("</tbody></table>\n");
}

fn write_table(h: &mut String, t: &Table) {
    h.push_str("<table>\n");
    if !t.caption.is_empty() {
        let _ = writeln!(h, "<caption>{}</caption>", escape(&t.caption));
    }
    h.push_str("<thead><tr>");
    for c in &t.header {
        let _ = write!(h, "<th>{}</th>", escape(c));
    }
    h.push_str("</tr></thead>\n<tbody>\n");
    for r in &t.rows {
        h.push_str("<tr>");
        for c in r {
            let _ = write!(h, "<td>{}</td>", escape(c));
        }
        h.push_str("</tr>\n");
    }
    h.push_str("</tbody></table>\n");
}

/// Escapes the five characters that HTML text and attribute values must not contain raw.
#[must_use]
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            _ => out.push(c),
        }
    }
    out
}

const STYLE: &str = "body{font-family:sans-serif;max-width:1000px;margin:2em auto;padding:0 1em;\
color:#222}h1{font-size:1.6em}h2{border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:2em}\
table{border-collapse:collapse;margin:1em 0;font-size:.9em}caption{text-align:left;\
font-weight:bold;padding:.3em 0}th,td{border:1px solid #ccc;padding:.25em .6em;text-align:right}\
th{background:#f3f3f3}td:first-child,th:first-child{text-align:left}figure{margin:1em 0}\
img.figure{max-width:100%;border:1px solid #ddd}figcaption{color:#555;font-size:.9em}\
table.comparison{width:100%}table.comparison th[scope]{text-align:left;vertical-align:top;\
background:#fafafa}td.figure{text-align:left}";

const SCRIPT: &str = "<script>\nwindow.addEventListener('load', function () {\n  \
var imgs = document.querySelectorAll('img.figure');\n  var ok = 0;\n  \
imgs.forEach(function (i) { if (i.complete && i.naturalWidth > 0) { ok += 1; } });\n  \
document.body.setAttribute('data-figures-loaded', String(ok));\n});\n</script>\n";

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_page_escapes_text_and_embeds_figures() {
        let r = Report {
            title: "run <1>".into(),
            intro: vec!["a & b".into()],
            sections: vec![Section {
                heading: "errors".into(),
                tables: vec![Table {
                    caption: "t".into(),
                    header: vec!["k".into(), "v".into()],
                    rows: vec![vec!["x".into(), "\"1\"".into()]],
                }],
                figures: vec![Figure {
                    caption: "fig".into(),
                    png: vec![0x89, b'P', b'N', b'G'],
                }],
                ..Section::default()
            }],
        };
        let h = r.to_html();
        assert!(h.contains("<h1>run &lt;1&gt;</h1>"));
        assert!(h.contains("<p>a &amp; b</p>"));
        assert!(h.contains("<td>&quot;1&quot;</td>"));
        assert!(h.contains("data:image/png;base64,iVBORw=="));
        assert!(h.contains("data-figures=\"1\""));
        // A comparison: its group heads span their rows, its figure is counted and shown once.
        let mut c = r.clone();
        c.sections[0].comparisons.push(Comparison {
            caption: "paper vs objloc".into(),
            groups: vec![ComparisonGroup {
                reference: "Fig. 20b".into(),
                rows: vec![
                    vec!["mean".into(), "38.61 mm".into(), "2.9 mm".into()],
                    vec!["median".into(), "30.54 mm".into(), "2.1 mm".into()],
                ],
                figure: Some(Figure {
                    caption: "objloc's".into(),
                    png: vec![1, 2, 3],
                }),
            }],
        });
        let hc = c.to_html();
        assert!(hc.contains("data-figures=\"2\""));
        assert!(hc.contains(
            "<tr><th rowspan=\"2\" scope=\"rowgroup\">Fig. 20b</th><td>mean</td>\
             <td>38.61 mm</td><td>2.9 mm</td></tr>"
        ));
        assert!(hc.contains("<td class=\"figure\" colspan=\"4\"><figure><img class=\"figure\""));
        assert_eq!(hc.matches("base64,AQID").count(), 1);
        let dir = tempfile::tempdir().unwrap();
        let p = r.write(&dir.path().join("out")).unwrap();
        assert_eq!(std::fs::read_to_string(p).unwrap(), h);
    }
}
