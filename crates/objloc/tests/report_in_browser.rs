//! `objloc report` as a user opens it: the page is rendered in headless Chromium, every
//! figure must decode, and a screenshot of the page is taken (and kept at
//! `$OBJLOC_SCREENSHOT_OUT` when set: that is how `docs/figures/report.png` is made). Without
//! Chromium the test says so and passes, unless `OBJLOC_REQUIRE_CHROMIUM=1` (set by
//! `.ci/run`, which installs Debian's `chromium`).

mod common;

use common::{objloc_ok as objloc, simulate_and_localize};
use std::path::{Path, PathBuf};
use std::process::Command;

fn chromium() -> Option<PathBuf> {
    let found = ["chromium", "chromium-browser", "google-chrome"]
        .iter()
        .map(|n| PathBuf::from("/usr/bin").join(n))
        .find(|p| p.exists());
    if found.is_none() {
        assert!(
            std::env::var("OBJLOC_REQUIRE_CHROMIUM").as_deref() != Ok("1"),
            "OBJLOC_REQUIRE_CHROMIUM=1 but no chromium in /usr/bin"
        );
        eprintln!("skipped: no headless Chromium (apt-get install chromium)");
    }
    found
}

/// The flags every headless run of the page takes.
const HEADLESS: [&str; 9] = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--virtual-time-budget=10000",
];

/// A screenshot of the top of `page`, `width` × `height` pixels, as PNG bytes.
fn screenshot(browser: &Path, page: &Path, width: u32, height: u32) -> Vec<u8> {
    let profile = tempfile::tempdir().unwrap();
    let shot = profile.path().join("shot.png");
    let out = Command::new(browser)
        .args(HEADLESS)
        .arg("--hide-scrollbars")
        .arg(format!("--window-size={width},{height}"))
        .arg(format!("--screenshot={}", shot.display()))
        .arg(format!(
            "--user-data-dir={}",
            profile.path().join("p").display()
        ))
        .arg(format!("file://{}", page.canonicalize().unwrap().display()))
        .output()
        .expect("chromium runs");
    std::fs::read(&shot).unwrap_or_else(|e| {
        panic!(
            "no screenshot ({e}): {}",
            String::from_utf8_lossy(&out.stderr)
        )
    })
}

/// Width and height from a PNG's IHDR chunk.
fn png_size(bytes: &[u8]) -> (u32, u32) {
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "not a PNG");
    let be = |i: usize| u32::from_be_bytes(bytes[i..i + 4].try_into().unwrap());
    (be(16), be(20))
}

/// The `<body>` attributes after the page's load handler ran: (figures, figures decoded).
fn figures_loaded(browser: &Path, page: &Path) -> (usize, usize) {
    let profile = tempfile::tempdir().unwrap();
    let out = Command::new(browser)
        .args(HEADLESS)
        .arg("--dump-dom")
        .arg(format!("--user-data-dir={}", profile.path().display()))
        .arg(format!("file://{}", page.canonicalize().unwrap().display()))
        .output()
        .expect("chromium runs");
    let dom = String::from_utf8_lossy(&out.stdout);
    let body = dom
        .find("<body")
        .map(|i| &dom[i..i + dom[i..].find('>').unwrap()])
        .unwrap_or_else(|| panic!("no <body> in the rendered page: {dom:.300}"));
    let attr = |name: &str| -> usize {
        let key = format!("{name}=\"");
        let i = body
            .find(&key)
            .unwrap_or_else(|| panic!("no {name} in {body}"))
            + key.len();
        let v = &body[i..i + body[i..].find('"').unwrap()];
        v.parse()
            .unwrap_or_else(|_| panic!("{name} is `{v}`: the load handler did not run"))
    };
    (attr("data-figures"), attr("data-figures-loaded"))
}

#[test]
fn run_and_experiment_reports_load_every_figure() {
    let Some(browser) = chromium() else { return };
    let dir = tempfile::tempdir().unwrap();
    let p = |s: &str| dir.path().join(s).display().to_string();
    simulate_and_localize(
        dir.path(),
        "2",
        &["--particles-ply", &p("particles"), "--snapshot-every", "10"],
    );
    objloc(&[
        "report",
        "--dataset",
        &p("ds"),
        "--est",
        &p("est.tum"),
        "--particles",
        &p("particles"),
        "--out",
        &p("run"),
    ]);
    let page = dir.path().join("run/index.html");
    let (total, loaded) = figures_loaded(&browser, &page);
    assert_eq!(
        total, 7,
        "trajectories, timeline, four belief panels, the animation"
    );
    assert_eq!(loaded, total);
    let html = std::fs::read_to_string(&page).unwrap();
    for heading in ["Timeline", "Belief", "Animation"] {
        assert!(html.contains(&format!("<h2>{heading}</h2>")), "{heading}");
    }
    // The animation is an APNG: its acTL chunk comes before the first image data.
    let anim = std::fs::read(dir.path().join("run/animation.png")).unwrap();
    let actl = anim.windows(4).position(|w| w == b"acTL").expect("acTL");
    let idat = anim.windows(4).position(|w| w == b"IDAT").unwrap();
    assert!(actl < idat);
    let frames = u32::from_be_bytes(anim[actl + 4..actl + 8].try_into().unwrap());
    assert!(frames >= 3, "{frames} frames");

    let shot = screenshot(&browser, &page, 1100, 1800);
    assert_eq!(png_size(&shot), (1100, 1800));
    if let Ok(keep) = std::env::var("OBJLOC_SCREENSHOT_OUT") {
        std::fs::write(&keep, &shot).unwrap();
    }

    // An experiment directory: its figures (here the run's) and a JSON of rows.
    let exp = dir.path().join("exp/sub");
    std::fs::create_dir_all(&exp).unwrap();
    std::fs::copy(
        dir.path().join("run/timeline.png"),
        exp.join("fig7_error_per_step.png"),
    )
    .unwrap();
    std::fs::write(
        exp.join("rows.json"),
        r#"[{"update": "glsor3d", "success_rate": 1.0}]"#,
    )
    .unwrap();
    // A broken figure must be caught by the check, not counted as loaded.
    std::fs::write(dir.path().join("exp/broken.png"), b"not a png").unwrap();
    objloc(&[
        "report",
        "--experiment",
        &p("exp"),
        "--out",
        &p("exp-report"),
    ]);
    let page = dir.path().join("exp-report/index.html");
    let html = std::fs::read_to_string(&page).unwrap();
    assert!(html.contains("<td>glsor3d</td>"));
    assert!(html.contains("GLSOR-3D Fig. 7"));
    assert_eq!(figures_loaded(&browser, &page), (2, 1));
}

#[test]
fn the_hybrid_experiment_page_sets_the_paper_beside_objloc() {
    let Some(browser) = chromium() else { return };
    let dir = tempfile::tempdir().unwrap();
    let p = |s: &str| dir.path().join(s).display().to_string();
    objloc(&[
        "experiment",
        "hybrid",
        "--env",
        "home",
        "--positions",
        "6",
        "--out",
        &p("hybrid"),
    ]);
    let run = dir.path().join("hybrid/home-static");
    for f in [
        "fig13_alignment_map.png",
        "fig16_sample_convergence.png",
        "fig20_error_distribution.png",
        "hybrid.json",
    ] {
        assert!(run.join(f).is_file(), "{f}");
    }
    objloc(&["report", "--experiment", &p("hybrid"), "--out", &p("page")]);
    let page = dir.path().join("page/index.html");
    let html = std::fs::read_to_string(&page).unwrap();
    // The paper's printed numbers (Fig. 20b) beside objloc's measured ones (hybrid.json).
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("hybrid.json")).unwrap()).unwrap();
    let ours = format!(
        "{:.2} mm, {:.2} mm, {:.2}° (6 positions)",
        json["mean_abs_x_mm"].as_f64().unwrap(),
        json["mean_abs_y_mm"].as_f64().unwrap(),
        json["mean_abs_theta_deg"].as_f64().unwrap()
    );
    let row = format!("<td>38.61 mm, 39.95 mm, 2.91°</td><td>{ours}</td>");
    assert!(html.contains(&row), "no row {row}");
    assert!(html.contains("<table class=\"comparison\">"));
    assert!(html.contains("Fig. 20b (home, 150 positions)"));
    // The three figures sit in the comparison table, each once, and all decode.
    assert_eq!(figures_loaded(&browser, &page), (3, 3));
    let shot = screenshot(&browser, &page, 1100, 1400);
    assert_eq!(png_size(&shot), (1100, 1400));
    if let Ok(keep) = std::env::var("OBJLOC_EXPERIMENT_SCREENSHOT_OUT") {
        std::fs::write(&keep, &shot).unwrap();
    }
}
