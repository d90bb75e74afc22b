//! Writes meshes and objloc's L, M, outer loop and heat to a directory and runs
//! `tests/reference/check_against_libigl.py` on them. Skips (with a message) when python3 with
//! libigl and scipy is absent, unless `OBJLOC_REQUIRE_LIBIGL=1` (set by `.ci/run`, which installs
//! the pinned wheels of `.ci/reference-requirements.txt`); install them with
//! `pip install -r .ci/reference-requirements.txt`.

mod common;
use common::{flat_cloud, full_mesh};
use objloc_pvhk::boundary::outer_boundary;
use objloc_pvhk::heat::HeatOperator;
use objloc_pvhk::synthetic::{SyntheticCamera, SyntheticObject};
use objloc_pvhk::{LaplaceBeltrami, MassLumping, PartialViewMesh, descriptor::reference_vertex};
use std::path::Path;
use std::process::Command;

fn write_case(dir: &Path, name: &str, m: &PartialViewMesh) {
    let bary = LaplaceBeltrami::assemble(m, MassLumping::Barycentric).unwrap();
    let voronoi = LaplaceBeltrami::assemble(m, MassLumping::Voronoi).unwrap();
    let l = bary.stiffness.as_ref();
    let mut stiffness = Vec::new();
    for j in 0..l.ncols() {
        for (&i, &v) in l.row_idx_of_col_raw(j).iter().zip(l.val_of_col(j)) {
            stiffness.push(serde_json::json!([i, j, v]));
        }
    }
    let source = reference_vertex(m);
    let (dt, steps) = (0.002 * m.area(), 5);
    let mut op = HeatOperator::new(&bary, dt).unwrap();
    let mut u = op.first_step(source).unwrap();
    for _ in 1..steps {
        op.step(&mut u).unwrap();
    }
    let json = serde_json::json!({
        "stiffness": stiffness,
        "mass_barycentric": bary.mass,
        "mass_voronoi": voronoi.mass,
        "outer_loop": outer_boundary(m).unwrap().vertices,
        "heat": { "source": source, "dt": dt, "steps": steps, "u": u },
    });
    std::fs::write(dir.join(format!("{name}.obj")), m.to_obj()).unwrap();
    std::fs::write(dir.join(format!("{name}.json")), json.to_string()).unwrap();
}

fn python_has_igl() -> bool {
    Command::new("python3")
        .args(["-c", "import igl, scipy, numpy"])
        .output()
        .is_ok_and(|o| o.status.success())
}

#[test]
fn laplacian_mass_boundary_and_heat_match_libigl_and_scipy() {
    if !python_has_igl() {
        assert!(
            std::env::var("OBJLOC_REQUIRE_LIBIGL").as_deref() != Ok("1"),
            "OBJLOC_REQUIRE_LIBIGL=1 but python3 cannot import igl, scipy and numpy"
        );
        eprintln!(
            "skipped: python3 with libigl + scipy not present (pip install libigl==2.6.1 scipy==1.16.3 numpy==2.3.5)"
        );
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let cam = SyntheticCamera {
        width: 160,
        height: 120,
        focal: 131.25,
        ..SyntheticCamera::default()
    };
    write_case(
        dir.path(),
        "chair_view",
        &full_mesh(&cam.render(&SyntheticObject::chair(), 0.9)),
    );
    write_case(
        dir.path(),
        "box_view",
        &full_mesh(&cam.render(&SyntheticObject::cuboid(0.8, 0.4, 0.5), 0.4)),
    );
    let annulus = |x: f64, y: f64| (0.04..=0.2).contains(&(x * x + y * y).sqrt());
    write_case(
        dir.path(),
        "annulus",
        &full_mesh(&flat_cloud(45, 45, 0.01, 1.0, annulus)),
    );
    let script = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/reference/check_against_libigl.py"
    );
    let out = Command::new("python3")
        .arg(script)
        .arg(dir.path())
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    eprintln!("{text}{}", String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success(), "libigl cross-check failed:\n{text}");
    assert!(text.contains("0 failed"));
}
