//! Every `Example: `…`` of every `--help` runs, and exits 0, against the files the repository
//! ships: the test walks every subcommand (nested ones too), reads its `--help`, and runs each
//! example with `sh` in a scratch directory where `crates/` and `fuzz/` are the workspace's and
//! everything an example writes lands in the scratch directory.
//!
//! An example may use what an earlier one writes (`objloc eval` the `est.tum` of
//! `objloc localize`'s example): [`ORDER`] runs the writers first. Examples that name the
//! shared data (`../shared/data`, not in the repository) are skipped, with the reason printed,
//! only where it is absent.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

/// Subcommands in the order their examples run: those whose examples write files that later
/// examples read come first. Subcommands not listed run last, in the order `--help` lists them.
const ORDER: &[&str] = &[
    "simulate",
    "render",
    "export-map",
    "localize",
    "eval",
    "demo",
    "config show",
    "config",
    "config check",
    "model",
    "model build",
    "recognize",
    "recognize-eval",
    "segment",
    "hybrid build",
    "hybrid localize",
    "hybrid",
    "experiment glsor3d",
    "experiment",
    "experiment kidnap",
    "experiment hybrid",
    "experiment fused",
    "report",
    "scanmatch-bench",
    "bench",
];

/// Subcommands whose examples read the shared data by default, without naming it.
const NEEDS_SHARED_DATA: &[&str] = &["experiment fused"];

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .canonicalize()
        .expect("the workspace root")
}

fn help(path: &[String]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_objloc"))
        .args(path)
        .arg("--help")
        .output()
        .expect("the objloc binary runs");
    assert!(out.status.success(), "objloc {path:?} --help failed");
    String::from_utf8(out.stdout).expect("UTF-8 help")
}

/// The subcommand names of a `--help`'s `Commands:` section (`help` left out).
fn subcommands(help: &str) -> Vec<String> {
    help.lines()
        .skip_while(|l| l.trim() != "Commands:")
        .skip(1)
        .take_while(|l| l.starts_with("  "))
        .filter_map(|l| l.split_whitespace().next())
        .filter(|name| *name != "help")
        .map(str::to_string)
        .collect()
}

/// The commands of every ``Example: `…` `` in a help text.
fn examples(help: &str) -> Vec<String> {
    let mut found = Vec::new();
    let mut rest = help;
    while let Some(i) = rest.find("Example: `") {
        rest = &rest[i + "Example: `".len()..];
        let end = rest.find('`').expect("an example's closing backtick");
        found.push(rest[..end].to_string());
        rest = &rest[end..];
    }
    found
}

/// Every subcommand path (`["model", "build"]`) with its examples, in `--help` order.
fn walk(path: Vec<String>, into: &mut Vec<(Vec<String>, Vec<String>)>) {
    let text = help(&path);
    let subs = subcommands(&text);
    if !path.is_empty() {
        into.push((path.clone(), examples(&text)));
    }
    for s in subs {
        let mut p = path.clone();
        p.push(s);
        walk(p, into);
    }
}

#[test]
fn every_help_example_runs_against_shipped_files() {
    let ws = workspace();
    let shared = ws.join("../shared/data");
    let have_shared = shared.is_dir();
    // scratch/ws is the working directory: ../shared resolves as it does from the workspace.
    let scratch = tempfile::tempdir().unwrap();
    let cwd = scratch.path().join("ws");
    std::fs::create_dir(&cwd).unwrap();
    for shipped in ["crates", "fuzz"] {
        std::os::unix::fs::symlink(ws.join(shipped), cwd.join(shipped)).unwrap();
    }
    if have_shared {
        std::os::unix::fs::symlink(ws.join("../shared"), scratch.path().join("shared")).unwrap();
    }
    let bin_dir = Path::new(env!("CARGO_BIN_EXE_objloc")).parent().unwrap();
    let path_var = format!(
        "{}:{}",
        bin_dir.display(),
        std::env::var("PATH").unwrap_or_default()
    );

    let mut all = Vec::new();
    walk(Vec::new(), &mut all);
    assert!(all.len() > 15, "the walk found only {all:?}");
    let mut by_name: BTreeMap<String, Vec<String>> = BTreeMap::new();
    let mut discovered = Vec::new();
    for (path, ex) in all {
        let name = path.join(" ");
        assert!(
            !ex.is_empty(),
            "`objloc {name} --help` has no \"Example: `objloc …`\""
        );
        for e in &ex {
            assert!(
                e.starts_with("objloc "),
                "`objloc {name} --help`: example `{e}` does not start with `objloc `"
            );
        }
        discovered.push(name.clone());
        by_name.insert(name, ex);
    }
    let mut order: Vec<&str> = ORDER
        .iter()
        .copied()
        .filter(|n| by_name.contains_key(*n))
        .collect();
    for n in &discovered {
        if !ORDER.contains(&n.as_str()) {
            order.push(n);
        }
    }

    let mut ran: Vec<String> = Vec::new();
    let mut failures = Vec::new();
    for name in order {
        for example in &by_name[name] {
            if ran.contains(example) {
                continue; // the same command under two subcommands runs once
            }
            let needs_shared = example.contains("../shared/data")
                || NEEDS_SHARED_DATA.contains(&name)
                    && !example.contains("--data ")
                    && !example.contains("--mesh-dir ");
            if needs_shared && !have_shared {
                println!(
                    "skipped `{example}` (objloc {name}): it needs ../shared/data, which is \
                     absent here and is not part of the repository"
                );
                continue;
            }
            let start = Instant::now();
            let out = Command::new("sh")
                .arg("-c")
                .arg(example)
                .current_dir(&cwd)
                .env("PATH", &path_var)
                .output()
                .expect("sh runs");
            println!("{:6.1} s  {example}", start.elapsed().as_secs_f64());
            if !out.status.success() {
                failures.push(format!(
                    "`{example}` (objloc {name}) exited {:?}: {}",
                    out.status.code(),
                    String::from_utf8_lossy(&out.stderr).trim()
                ));
            }
            ran.push(example.clone());
        }
    }
    assert!(
        failures.is_empty(),
        "{} example(s) failed:\n{}",
        failures.len(),
        failures.join("\n")
    );
}
