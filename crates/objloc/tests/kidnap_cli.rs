//! `objloc experiment kidnap --quick --json` prints the figures the issue asks for.

use std::process::Command;

#[test]
fn quick_kidnap_prints_success_rate_and_steps_to_recover() {
    let out = Command::new(env!("CARGO_BIN_EXE_objloc"))
        .args(["experiment", "kidnap", "--quick", "--json", "--seed", "2"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["trials"], 10);
    let rate = v["success_rate"].as_f64().unwrap();
    assert!((0.0..=1.0).contains(&rate) && rate > 0.5, "{rate}");
    assert!(v["median_steps_to_recover"].as_f64().unwrap() >= 0.0);
    assert!(v["false_alarm_rate"].as_f64().unwrap() < 0.2);
    assert_eq!(v["runs"].as_array().unwrap().len(), 10);
}
