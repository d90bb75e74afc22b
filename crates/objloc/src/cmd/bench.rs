//! `objloc bench`: a short run of every hot path, as one JSON object of median milliseconds
//! (the criterion benchmarks of each crate give the full sweeps).

use objloc_core::Se2;
use objloc_core::rng::stream;
use objloc_pf::synthetic_scene::build_scene;
use objloc_pf::{FilterConfig, ParticleFilter};
use objloc_pvhk::synthetic::{SyntheticCamera, SyntheticObject, benchmark_library};
use objloc_pvhk::{PvhkConfig, compute_descriptor};
use objloc_render::world::{builtin_room, room_viewpoint};
use objloc_render::{DepthCamera, NoiseModel, ScanConfig, render_frame, render_scan};
use objloc_scanmatch::Scan;
use objloc_scanmatch::benchmark::Method;
use serde::Serialize;
use std::hint::black_box;
use std::time::Instant;

/// Time the hot paths: filter steps (2 000 and 1 000 000 particles), a PVHK descriptor, a
/// library scan, a depth frame and a scan match.
///
/// Example: `objloc bench --quick --json`
#[derive(clap::Args)]
pub struct Args {
    /// Fewer repetitions (about a minute on two cores instead of several).
    #[arg(long)]
    pub quick: bool,
    /// Print the figures as one JSON object (the default prints one line per figure).
    #[arg(long)]
    pub json: bool,
}

/// The figures, in milliseconds (medians over repetitions).
#[derive(Serialize)]
pub struct BenchReport {
    /// One filter step (predict, glsor3d update with 3 observations, resample, estimate,
    /// recovery) with 2 000 particles on a 1 000-object map.
    pub pf_step_ms_2k: f64,
    /// The same with 1 000 000 particles.
    pub pf_step_ms_1m: f64,
    /// One PVHK descriptor of a 640×480 partial view of a chair (20 567 mesh vertices before
    /// the default decimation).
    pub pvhk_ms_20k: f64,
    /// The same at full resolution (no decimation).
    pub pvhk_ms_20k_full_resolution: f64,
    /// One descriptor against a 5 classes × 360 views library (ρ for every view).
    pub library_scan_ms: f64,
    /// One 640×480 depth frame of the built-in furnished room, with sensor noise.
    pub render_ms_640x480: f64,
    /// One stochastic scan matching alignment of two 360-bin scans of the built-in room.
    pub ssm_ms: f64,
    /// One `Localizer` scan step (odometry motion model, likelihood-field sensor model over 60
    /// beams, resampling, estimate and hypotheses) with 2 000 particles, on the real Intel
    /// lab log and its map ray-cast from the corrected poses (`objloc map from-carmen`); the
    /// median over consecutive scans of the log after 20 scans of global localization (the
    /// `scan` preset's settings, but 2 000 particles from the start, no dense start). `None`
    /// when `../shared/data/laser/intel-corrected.log.gz` is absent. nav2_amcl's own step at
    /// this size is 8.4–10.7 ms on this machine, Beluga's 3.9–5.0 ms (DESIGN.md).
    pub scan_step_ms_2k_60beams: Option<f64>,
    /// How many times faster than real time a 10 Hz laser recording is localized: the whole
    /// intel log (910 scans, taken as 91 s at 10 Hz) through the same Localizer, its recorded
    /// duration over the wall time of all its steps (odometry and scan, global phase included).
    pub scan_realtime_factor_10hz: Option<f64>,
    /// The machine.
    pub machine: Machine,
}

/// Where the figures come from.
#[derive(Serialize)]
pub struct Machine {
    /// Logical cores available to this process.
    pub cores: usize,
    /// The 1-minute load average when the run started (other processes share the cores).
    pub load_average: Option<f64>,
    /// `rustc --version`, when a compiler is on the path.
    pub rustc: Option<String>,
    /// CPU time this run got per core, as a share of its wall time (1.0 = two idle cores for
    /// two threads; well below 1 means the figures are inflated by other processes).
    pub cpu_share: Option<f64>,
}

/// Runs the subcommand.
pub fn run(a: &Args) -> anyhow::Result<()> {
    let reps = |quick: usize, full: usize| if a.quick { quick } else { full };
    let machine = Machine {
        cores: std::thread::available_parallelism().map_or(1, |n| n.get()),
        load_average: std::fs::read_to_string("/proc/loadavg")
            .ok()
            .and_then(|s| s.split_whitespace().next()?.parse().ok()),
        rustc: std::process::Command::new("rustc")
            .arg("--version")
            .output()
            .ok()
            .and_then(|o| String::from_utf8(o.stdout).ok())
            .map(|s| s.trim().to_string()),
        cpu_share: None,
    };
    let (cpu0, wall0) = (process_cpu_s(), Instant::now());
    let mut report = BenchReport {
        pf_step_ms_2k: filter_step_ms(2_000, reps(30, 200))?,
        pf_step_ms_1m: filter_step_ms(1_000_000, reps(3, 10))?,
        pvhk_ms_20k: descriptor_ms(true, reps(5, 30))?,
        pvhk_ms_20k_full_resolution: descriptor_ms(false, reps(3, 10))?,
        library_scan_ms: library_scan_ms(reps(20, 200))?,
        render_ms_640x480: render_ms(reps(5, 30)),
        ssm_ms: ssm_ms(reps(5, 30)),
        scan_step_ms_2k_60beams: None,
        scan_realtime_factor_10hz: None,
        machine,
    };
    if let Some((ms, factor)) = scan_step_ms(reps(60, 300))? {
        report.scan_step_ms_2k_60beams = Some(ms);
        report.scan_realtime_factor_10hz = Some(factor);
    }
    let cores = report.machine.cores as f64;
    report.machine.cpu_share = process_cpu_s()
        .zip(cpu0)
        .map(|(c1, c0)| (c1 - c0) / wall0.elapsed().as_secs_f64() / cores);
    if a.json {
        super::print_json(&report)?;
    } else {
        let v = serde_json::to_value(&report)?;
        for (k, v) in v.as_object().into_iter().flatten() {
            outln!("{k}: {v}");
        }
    }
    Ok(())
}

/// CPU seconds of this process (all threads) from `/proc/self/stat`; `None` without `/proc`.
fn process_cpu_s() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    let fields: Vec<&str> = stat[stat.rfind(')')? + 2..].split_whitespace().collect();
    let ticks = fields.get(11)?.parse::<f64>().ok()? + fields.get(12)?.parse::<f64>().ok()?;
    // The kernel's USER_HZ is 100 on every Linux target.
    Some(ticks / 100.0)
}

/// The median of `reps` timings of `f`, in milliseconds.
fn median_ms(reps: usize, mut f: impl FnMut()) -> f64 {
    let mut t: Vec<f64> = (0..reps.max(1))
        .map(|_| {
            let start = Instant::now();
            f();
            start.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    t.sort_by(f64::total_cmp);
    t[t.len() / 2]
}

/// A converged filter on the synthetic scene (1 000 objects, 3 observations, always resampling),
/// timed over `reps` further steps.
fn filter_step_ms(particles: usize, reps: usize) -> anyhow::Result<f64> {
    let scene = build_scene(1_000, 3, 7);
    let cfg = FilterConfig {
        particles,
        resample_threshold: 1.0,
        ..FilterConfig::default()
    };
    let mut pf = ParticleFilter::new(&scene.map, cfg, 1)?;
    // As long as the criterion benchmark warms up: after 5 steps a million particles are still
    // spread over the map, a different (and slower) state than the converged one timed here.
    let mut frames = scene.frames.iter().cycle();
    for f in frames.by_ref().take(20) {
        pf.step(f.pose, &f.positions, &f.view);
    }
    Ok(median_ms(reps, || {
        let f = frames.next().expect("the frames cycle");
        black_box(pf.step(f.pose, &f.positions, &f.view));
    }))
}

fn descriptor_ms(decimated: bool, reps: usize) -> anyhow::Result<f64> {
    let cam = SyntheticCamera {
        width: 640,
        height: 480,
        focal: 525.0,
        ..SyntheticCamera::default()
    };
    let cloud = cam.render(&SyntheticObject::chair(), 0.6);
    let mut cfg = PvhkConfig::default();
    if !decimated {
        cfg.mesh.max_vertices = None;
    }
    compute_descriptor(&cloud, &cfg)?;
    Ok(median_ms(reps, || {
        black_box(compute_descriptor(black_box(&cloud), &cfg).ok());
    }))
}

/// One descriptor against five synthetic classes × 360 one-degree views
/// ([`objloc_pvhk::synthetic::benchmark_library`], the criterion bench's case).
fn library_scan_ms(reps: usize) -> anyhow::Result<f64> {
    let (lib, query) = benchmark_library(&PvhkConfig::default())?;
    Ok(median_ms(reps, || {
        black_box(lib.likelihoods(black_box(&query)).ok());
    }))
}

fn render_ms(reps: usize) -> f64 {
    let (room, camera, pose, noise) = (
        builtin_room(),
        DepthCamera::default(),
        room_viewpoint(),
        NoiseModel::default(),
    );
    median_ms(reps, || {
        black_box(render_frame(black_box(&room), &camera, pose, &noise, 7));
    })
}

/// SSM between the built-in room's scans from two poses 0.25 m and 8.6° apart, started 0.42 m
/// and 30° off the truth (the Table 4 window of the hybrid-map paper).
fn ssm_ms(reps: usize) -> f64 {
    let room = builtin_room();
    let scan_at = |p: Se2| {
        let s = render_scan(&room, p, &ScanConfig::default(), 7);
        Scan::new(s.points().into_iter().flatten().collect())
    };
    let base = room_viewpoint();
    let (a, b) = (base, base * Se2::new(0.2, -0.15, 0.15));
    let (reference, current) = (scan_at(a), scan_at(b));
    let start = a.between(&b) * Se2::new(0.3, -0.3, 30f64.to_radians());
    let matcher = Method::Ssm.matcher();
    let mut rng = stream(7, &[9]);
    median_ms(reps, || {
        black_box(matcher.align(&reference, &current, start, &mut rng));
    })
}

/// The shared Intel lab log, when present.
pub fn intel_log() -> Option<std::path::PathBuf> {
    let p = std::path::PathBuf::from("../shared/data/laser/intel-corrected.log.gz");
    p.exists().then_some(p)
}

/// [`BenchReport::scan_step_ms_2k_60beams`] and [`BenchReport::scan_realtime_factor_10hz`]:
/// the whole intel log through one Localizer, every step timed.
fn scan_step_ms(reps: usize) -> anyhow::Result<Option<(f64, f64)>> {
    use objloc_eval::carmen_global::{experiment_localizer_config, grid_map_bundle, planar_scan};
    use objloc_localizer::Localizer;
    use objloc_localizer::config::ScanModel;
    let Some(path) = intel_log() else {
        super::progress::note(
            "scan_step_ms_2k_60beams: skipped, ../shared/data/laser/intel-corrected.log.gz is absent",
        );
        return Ok(None);
    };
    let (log, grid) = super::map::carmen_map(&path, 0.05, 30.0)?;
    let mut cfg = experiment_localizer_config(2_000, ScanModel::LikelihoodField);
    // 2 000 particles from the first step on: the dense global start is not what is measured.
    cfg.filter.start_density = None;
    let map = grid_map_bundle(&grid);
    let mut loc = Localizer::new(map, cfg, 1)?;
    let warmup = 20;
    let mut times = Vec::new();
    let mut total = 0.0;
    let scans = log.scans.len().max(warmup + reps);
    for (k, s) in log.scans.iter().take(scans).enumerate() {
        // The log as a 10 Hz recording.
        let stamp = k as f64 * 0.1;
        let scan = planar_scan(s, log.max_range_m, 0.05);
        let start = Instant::now();
        loc.odometry(stamp, s.odometry.unwrap_or(s.flaser_odom))?;
        black_box(loc.scan(stamp, &scan)?);
        let dt = start.elapsed().as_secs_f64();
        total += dt;
        if k >= warmup && times.len() < reps {
            times.push(dt * 1e3);
        }
    }
    times.sort_by(f64::total_cmp);
    let recorded = log.scans.len().min(scans) as f64 * 0.1;
    Ok(times
        .get(times.len() / 2)
        .map(|&ms| (ms, recorded / total.max(1e-12))))
}
