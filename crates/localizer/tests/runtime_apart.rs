//! The runtime stands apart: no crate the Localizer is built from reaches the simulator, the
//! evaluation, the experiments or the plotting code, directly or through another crate.

use std::collections::{BTreeSet, VecDeque};
use std::path::{Path, PathBuf};

/// The workspace's crates by package name, with their directories.
fn workspace_crates(root: &Path) -> Vec<(String, PathBuf)> {
    let text = std::fs::read_to_string(root.join("Cargo.toml")).unwrap();
    let doc: toml::Table = text.parse().unwrap();
    let deps = doc["workspace"]["dependencies"].as_table().unwrap();
    deps.iter()
        .filter_map(|(name, v)| {
            let path = v.as_table()?.get("path")?.as_str()?;
            Some((name.clone(), root.join(path)))
        })
        .collect()
}

/// The normal (not dev) dependencies of the crate in `dir`.
fn dependencies(dir: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(dir.join("Cargo.toml")).unwrap();
    let doc: toml::Table = text.parse().unwrap();
    doc.get("dependencies")
        .and_then(|d| d.as_table())
        .map(|d| d.keys().cloned().collect())
        .unwrap_or_default()
}

#[test]
fn the_runtime_reaches_no_simulator_evaluation_or_plotting_crate() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let crates = workspace_crates(&root);
    let forbidden = [
        "objloc-sim",
        "objloc-eval",
        "objloc-glsor3d",
        "objloc-fused",
        "objloc-worlds",
        "objloc-hybrid-sim",
        "plotters",
    ];
    let mut seen = BTreeSet::new();
    let mut queue = VecDeque::from([("objloc-localizer".to_string(), Vec::<String>::new())]);
    while let Some((name, path)) = queue.pop_front() {
        assert!(
            !forbidden.contains(&name.as_str()),
            "the runtime reaches `{name}` through {}",
            path.join(" → ")
        );
        if !seen.insert(name.clone()) {
            continue;
        }
        let Some((_, dir)) = crates.iter().find(|(n, _)| *n == name) else {
            continue; // an external crate: only its name is checked
        };
        for d in dependencies(dir) {
            let mut p = path.clone();
            p.push(name.clone());
            queue.push_back((d, p));
        }
    }
    assert!(
        seen.contains("objloc-perception") && seen.contains("objloc-pf"),
        "{seen:?}"
    );
}
