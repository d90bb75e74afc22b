//! One module per subcommand; shared helpers for output and errors.

pub mod bench;
pub mod config;
pub mod demo;
pub mod eval;
pub mod experiment;
pub mod experiment_fused;
pub mod experiment_kidnap;
pub mod export_map;
pub mod hybrid;
pub mod localize;
pub mod model;
pub mod progress;
pub mod render;
pub mod report;
pub mod scanmatch_bench;
pub mod segment;
pub mod simulate;

use objloc_core::FormatError;

/// The error chain on one line: `outer: inner: innermost`.
pub fn one_line(e: &anyhow::Error) -> String {
    let mut parts: Vec<String> = Vec::new();
    for cause in e.chain() {
        let s = cause.to_string();
        if !parts.last().is_some_and(|p| p.contains(&s)) {
            parts.push(s);
        }
    }
    parts.join(": ").replace('\n', " ")
}

/// 3 for malformed input files, 1 otherwise.
pub fn exit_code(e: &anyhow::Error) -> u8 {
    if e.chain().any(|c| c.downcast_ref::<FormatError>().is_some()) {
        3
    } else {
        1
    }
}

/// Prints a value as pretty JSON on standard output.
pub fn print_json<T: serde::Serialize>(value: &T) -> anyhow::Result<()> {
    println!("{}", serde_json::to_string_pretty(value)?);
    Ok(())
}
