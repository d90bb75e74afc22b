//! Every run of `objloc experiment glsor3d` is reproduced by the `objloc localize` command its
//! `runs.json` records, from the models, dataset and configuration the experiment wrote under
//! `--out`: the same final pose, bit for bit. The experiment and the command run the one
//! Localizer; any difference between them (a setting one applies and the other not, a lossy
//! file) moves the pose.

#[allow(dead_code)] // Only objloc_ok() is used here.
mod common;

#[test]
fn a_glsor3d_experiment_run_is_reproduced_by_its_localize_command() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("glsor3d");
    common::objloc_ok(&[
        "experiment",
        "glsor3d",
        "--seeds",
        "1..1",
        "--sets",
        "pairs",
        "--particles",
        "500",
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    let runs: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("runs.json")).unwrap()).unwrap();
    let runs = runs["runs"].as_array().unwrap();
    // One run of each update: position, class, glsor3d.
    for update in ["position", "class", "glsor3d"] {
        let run = runs
            .iter()
            .find(|r| r["update"] == update)
            .unwrap_or_else(|| panic!("no {update} run"));
        let command = run["command"].as_str().expect("a reproducing command");
        let words: Vec<&str> = command.split_whitespace().collect();
        assert_eq!(words[..2], ["objloc", "localize"], "{command}");
        let mut args: Vec<&str> = words[1..].to_vec();
        args.extend(["--json", "--quiet"]);
        let json = common::objloc_ok_in(&out, &args);
        let steps: serde_json::Value = serde_json::from_slice(&json).unwrap();
        let last = &steps.as_array().unwrap().last().unwrap()["pose"];
        for k in ["x", "y", "theta"] {
            let (a, b) = (
                last[k].as_f64().unwrap(),
                run["final_pose"][k].as_f64().unwrap(),
            );
            assert_eq!(
                a.to_bits(),
                b.to_bits(),
                "{update} {k}: {a} vs {b} ({command})"
            );
        }
    }
}
