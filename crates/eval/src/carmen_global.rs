//! Global localization on real laser logs (issue #18, item 6): windows of a CARMEN log's scans,
//! each localized from a uniform start over the map's free space by the one
//! [`objloc_localizer::Localizer`] with the `scan` preset, fed the raw odometry (the last ODOM
//! line before each FLASER) and the scan at every step.
//!
//! The map is the log's own: an occupancy grid ray-cast from the log's SLAM-corrected laser
//! poses ([`objloc_scanmatch::occupancy_mapping`]), and the reference is those corrected
//! poses. Windows start at evenly spaced scans of the log; the even-numbered windows are the
//! tuning set (every parameter the experiment sets was chosen on them), the odd-numbered ones
//! are held out and reported apart.
//!
//! A window reaches the localizer as the messages a robot would record
//! ([`objloc_bag::carmen::carmen_events`]: odometry, a `float32` laser scan, the identity
//! laser extrinsic) through the one recording driver ([`objloc_bag::drive`]), either directly
//! ([`Source::Log`]) or written to a ROS 2 MCAP with the bag writer, read back and decoded
//! ([`Source::Bag`]); the two give the same estimates bit for bit.

use crate::summary::stats;
use objloc_bag::BagError;
use objloc_bag::carmen::carmen_events;
use objloc_bag::driver::{DriveOptions, Topics, bag_events, drive, order};
use objloc_bag::msg::Message;
use objloc_bag::recording::{ReadOptions, read};
use objloc_bag::writer::write_mcap_events;
use objloc_core::Se2;
use objloc_core::object_map::ObjectMap;
use objloc_core::occupancy_grid::OccupancyGrid;
use objloc_localizer::config::ScanModel;
use objloc_localizer::{Localizer, LocalizerConfig, MapBundle, PlanarScan, Preset};
use objloc_scanmatch::carmen::{CarmenLog, CarmenScan, beam_angle};
use serde::Serialize;

/// Settings of the experiment.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CarmenGlobalConfig {
    /// Windows per log, starting at evenly spaced scans (the first at scan 0, the last ending
    /// at the log's last scan).
    pub windows: usize,
    /// Scans per window.
    pub window_scans: usize,
    /// A window succeeds when every estimate from this scan of the window on (0-based) is
    /// within the bounds.
    pub success_from: usize,
    /// Success bounds: position (metres).
    pub position_m: f64,
    /// Success bounds: heading (degrees).
    pub heading_deg: f64,
    /// Seed of window `w` is `seed + w`.
    pub seed: u64,
    /// The localizer's configuration (the `scan` preset with the settings below).
    #[serde(skip)]
    pub localizer: LocalizerConfig,
    /// Shortest valid range (metres).
    pub range_min: f64,
    /// How each window reaches the localizer.
    pub source: Source,
}

/// How a window's messages reach the localizer.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Source {
    /// The log's messages, in memory, through the recording driver.
    Log,
    /// The same messages written to a ROS 2 MCAP (zstd chunks, CDR) with the bag writer, read
    /// back with the bag reader and decoded, then through the same driver.
    Bag,
}

/// The `scan` preset as this experiment runs it: `particles` (after the preset's dense
/// start), `model` and 60 beams; the preset's own settings (its start density, the exponent
/// of the scan likelihood and the start's climbs) were chosen on the tuning windows (the
/// even-numbered ones) of both logs.
#[must_use]
pub fn experiment_localizer_config(particles: usize, model: ScanModel) -> LocalizerConfig {
    let mut cfg = LocalizerConfig::preset(Preset::Scan);
    cfg.filter.particles = particles;
    cfg.scan.model = model;
    cfg.scan.likelihood_field.beams = 60;
    cfg.scan.beam.beams = 60;
    cfg
}

impl CarmenGlobalConfig {
    /// The protocol: 10 windows of 60 scans, success from scan 30 on within 0.2 m and
    /// 5°, 2000 particles.
    #[must_use]
    pub fn new(particles: usize, model: ScanModel, seed: u64) -> Self {
        CarmenGlobalConfig {
            windows: 10,
            window_scans: 60,
            success_from: 30,
            position_m: 0.2,
            heading_deg: 5.0,
            seed,
            localizer: experiment_localizer_config(particles, model),
            range_min: 0.05,
            source: Source::Log,
        }
    }
}

/// One window.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WindowResult {
    /// Window number (even: tuning, odd: held out).
    pub window: usize,
    /// Its first scan's index in the log.
    pub first_scan: usize,
    /// Whether it is a tuning window.
    pub tuning: bool,
    /// Within the bounds at every scan from `success_from` on.
    pub success: bool,
    /// Scans until the estimate is within the bounds and stays there to the end of the window
    /// (1 = from the first scan); `None`: not within them at the last scan.
    pub scans_to_converge: Option<usize>,
    /// Median position error (metres) over the scans from convergence on.
    pub median_error_after_m: Option<f64>,
    /// Median heading error (degrees) over the same scans.
    pub median_heading_error_after_deg: Option<f64>,
    /// Position error at every scan (metres).
    pub position_errors_m: Vec<f64>,
    /// Heading error at every scan (degrees).
    pub heading_errors_deg: Vec<f64>,
}

/// The figures of a set of windows.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WindowSummary {
    /// Windows in the set.
    pub windows: usize,
    /// Share of them that succeeded.
    pub success_rate: f64,
    /// Median scans to converge over the windows that converged.
    pub median_scans_to_converge: Option<f64>,
    /// Median, over the windows that converged, of their median error after convergence.
    pub median_error_after_m: Option<f64>,
    /// The same for the heading (degrees).
    pub median_heading_error_after_deg: Option<f64>,
}

/// The experiment on one log with one model.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CarmenGlobalResult {
    /// The log's name.
    pub log: String,
    /// The scan model.
    pub model: String,
    /// Particles (after the first step).
    pub particles: usize,
    /// Particles of the uniform start (the preset's start density times the free area).
    pub start_particles: usize,
    /// Beams weighed per scan.
    pub beams: usize,
    /// Scans in the log.
    pub log_scans: usize,
    /// How the windows reached the localizer.
    pub source: Source,
    /// The map: cells, resolution.
    pub map: MapSummary,
    /// The tuning windows (even-numbered).
    pub tuning: WindowSummary,
    /// The held-out windows (odd-numbered).
    pub held_out: WindowSummary,
    /// All windows.
    pub all: WindowSummary,
    /// Localizer steps per second of wall time over the run (the CPU it got).
    pub steps_per_second: f64,
    /// Every window.
    pub per_window: Vec<WindowResult>,
}

/// What map the windows were localized in.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MapSummary {
    /// Cells per row.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// Cell side (metres).
    pub resolution: f64,
    /// Free area (m²), the uniform start's support.
    pub free_area_m2: f64,
}

/// The first scan of each of `windows` windows of `len` scans over `n` scans, evenly spaced.
#[must_use]
pub fn window_starts(n: usize, windows: usize, len: usize) -> Vec<usize> {
    let last = n.saturating_sub(len);
    match windows {
        0 => Vec::new(),
        1 => vec![0],
        w => (0..w).map(|k| k * last / (w - 1)).collect(),
    }
}

/// A CARMEN scan as the localizer takes it: bearings from −90°, the robot at the laser (the
/// logs' corrected pose is the laser's), ranges at or above the log's "no return" range
/// invalid.
#[must_use]
pub fn planar_scan(scan: &CarmenScan, no_return: f64, range_min: f64) -> PlanarScan {
    let n = scan.ranges.len();
    PlanarScan {
        angle_min: beam_angle(0, n),
        angle_increment: if n > 1 {
            beam_angle(1, n) - beam_angle(0, n)
        } else {
            1.0
        },
        ranges: scan.ranges.clone(),
        range_min,
        // Just below the code, so "no return" readings are out of range.
        range_max: no_return * (1.0 - 1e-9),
        robot_from_laser: Se2::default(),
    }
}

/// A map bundle of a grid alone: no objects, bounds the grid's extent (so the free space is
/// the grid's free cells).
#[must_use]
pub fn grid_map_bundle(grid: &OccupancyGrid) -> MapBundle {
    MapBundle::objects(ObjectMap::over_grid(grid)).with_grid(grid.clone())
}

/// The messages of one window (scans `first..first + len` of `log`) and the corrected pose at
/// each scan's stamp. Ranges under `range_min` and the log's "no return" range are out of the
/// scan's valid interval (its `range_max` is the largest `float32` below "no return").
#[must_use]
pub fn window_events(
    log: &CarmenLog,
    first: usize,
    len: usize,
    range_min: f64,
) -> (Vec<objloc_bag::Event>, Vec<objloc_core::tum::StampedPose>) {
    let end = (first + len).min(log.scans.len());
    let window = CarmenLog {
        scans: log.scans[first.min(end)..end].to_vec(),
        odometry_records: log.odometry_records,
        max_range_m: log.max_range_m,
    };
    let mut rec = carmen_events(&window);
    let no_return = log.max_range_m as f32;
    let below = if no_return > 0.0 && no_return.is_finite() {
        f32::from_bits(no_return.to_bits() - 1)
    } else {
        no_return
    };
    for e in &mut rec.events {
        if let Message::LaserScan(s) = &mut e.message {
            s.range_min = range_min as f32;
            s.range_max = below;
        }
    }
    (rec.events, rec.ground_truth)
}

/// Runs one window; the estimate's errors against the corrected poses, scan by scan.
pub fn run_window(
    log: &CarmenLog,
    grid: &OccupancyGrid,
    cfg: &CarmenGlobalConfig,
    window: usize,
    first: usize,
) -> Result<WindowResult, BagError> {
    let (events, truth) = window_events(log, first, cfg.window_scans, cfg.range_min);
    let topics = Topics::default();
    let events = match cfg.source {
        Source::Log => order(events, f64::INFINITY).0,
        Source::Bag => {
            let dir = std::env::temp_dir().join(format!(
                "objloc-carmen-global-{}-{window}",
                std::process::id()
            ));
            std::fs::create_dir_all(&dir).map_err(|e| BagError::Io {
                path: dir.clone(),
                source: e,
            })?;
            let path = dir.join("window.mcap");
            write_mcap_events(&path, &events).map_err(|e| BagError::Stopped(e.to_string()))?;
            let rec = read(&path, &|t| topics.wants(t), &ReadOptions::default());
            let _ = std::fs::remove_dir_all(&dir);
            bag_events(&rec?, &topics, f64::INFINITY)?.0
        }
    };
    let map = grid_map_bundle(grid);
    let mut loc =
        Localizer::new(map, cfg.localizer.clone(), cfg.seed + window as u64).map_err(|source| {
            BagError::Localizer {
                topic: "(map)".into(),
                source,
            }
        })?;
    let (mut pos, mut head) = (Vec::new(), Vec::new());
    let mut truth = truth.iter().peekable();
    drive(
        &events,
        &mut loc,
        &DriveOptions::default(),
        &topics,
        |_, step| {
            let t = step.stamp.as_secs_f64();
            // The corrected pose at the step's stamp (every scan has one).
            while truth.next_if(|g| g.stamp < t).is_some() {}
            let g = truth
                .next_if(|g| g.stamp == t)
                .ok_or_else(|| format!("no corrected pose at stamp {t}"))?;
            let d = g.pose.between(&step.estimate.pose);
            pos.push(d.x.hypot(d.y));
            head.push(objloc_core::angle::wrap_pi(d.theta).abs().to_degrees());
            Ok(())
        },
    )?;
    Ok(summarize_window(window, first, pos, head, cfg))
}

fn summarize_window(
    window: usize,
    first_scan: usize,
    pos: Vec<f64>,
    head: Vec<f64>,
    cfg: &CarmenGlobalConfig,
) -> WindowResult {
    let ok: Vec<bool> = pos
        .iter()
        .zip(&head)
        .map(|(p, h)| *p < cfg.position_m && *h < cfg.heading_deg)
        .collect();
    let success = ok.len() > cfg.success_from && ok[cfg.success_from..].iter().all(|b| *b);
    // The first scan from which every later one is within the bounds.
    let from = ok.iter().rposition(|b| !*b).map_or(0, |k| k + 1);
    let converged = from < ok.len();
    let median = |v: &[f64]| {
        let mut v = v.to_vec();
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    WindowResult {
        window,
        first_scan,
        tuning: window.is_multiple_of(2),
        success,
        scans_to_converge: converged.then_some(from + 1),
        median_error_after_m: converged.then(|| median(&pos[from..])),
        median_heading_error_after_deg: converged.then(|| median(&head[from..])),
        position_errors_m: pos,
        heading_errors_deg: head,
    }
}

/// The figures of some windows.
#[must_use]
pub fn summarize(windows: &[&WindowResult]) -> WindowSummary {
    let n = windows.len();
    let med = |v: Vec<f64>| (!v.is_empty()).then(|| stats(&v).median);
    WindowSummary {
        windows: n,
        success_rate: if n == 0 {
            0.0
        } else {
            windows.iter().filter(|w| w.success).count() as f64 / n as f64
        },
        median_scans_to_converge: med(windows
            .iter()
            .filter_map(|w| w.scans_to_converge.map(|s| s as f64))
            .collect()),
        median_error_after_m: med(windows
            .iter()
            .filter_map(|w| w.median_error_after_m)
            .collect()),
        median_heading_error_after_deg: med(windows
            .iter()
            .filter_map(|w| w.median_heading_error_after_deg)
            .collect()),
    }
}

/// Runs every window of `log` in `grid`; `progress` is called after each window.
pub fn run_carmen_global(
    name: &str,
    log: &CarmenLog,
    grid: &OccupancyGrid,
    cfg: &CarmenGlobalConfig,
    mut progress: impl FnMut(usize, usize),
) -> Result<CarmenGlobalResult, BagError> {
    let starts = window_starts(log.scans.len(), cfg.windows, cfg.window_scans);
    let t0 = std::time::Instant::now();
    let mut per_window = Vec::new();
    for (w, &first) in starts.iter().enumerate() {
        per_window.push(run_window(log, grid, cfg, w, first)?);
        progress(w + 1, starts.len());
    }
    let steps: usize = per_window.iter().map(|w| w.position_errors_m.len()).sum();
    let elapsed = t0.elapsed().as_secs_f64();
    let pick = |f: &dyn Fn(&WindowResult) -> bool| -> Vec<&WindowResult> {
        per_window.iter().filter(|w| f(w)).collect()
    };
    let free = grid
        .cells
        .iter()
        .filter(|c| **c == objloc_core::occupancy_grid::Cell::Free)
        .count();
    let lc = &cfg.localizer;
    Ok(CarmenGlobalResult {
        log: name.to_string(),
        model: match lc.scan.model {
            ScanModel::LikelihoodField => "likelihood-field",
            ScanModel::Beam => "beam",
        }
        .to_string(),
        particles: lc.filter.particles,
        start_particles: objloc_pf::filter::start_count(
            &lc.filter,
            &objloc_pf::free_space::FreeSpace::with_grid(&ObjectMap::over_grid(grid), grid),
        ),
        beams: match lc.scan.model {
            ScanModel::LikelihoodField => lc.scan.likelihood_field.beams,
            ScanModel::Beam => lc.scan.beam.beams,
        },
        log_scans: log.scans.len(),
        source: cfg.source,
        map: MapSummary {
            width: grid.width,
            height: grid.height,
            resolution: grid.resolution,
            free_area_m2: free as f64 * grid.resolution * grid.resolution,
        },
        tuning: summarize(&pick(&|w| w.tuning)),
        held_out: summarize(&pick(&|w| !w.tuning)),
        all: summarize(&pick(&|_| true)),
        steps_per_second: steps as f64 / elapsed.max(1e-9),
        per_window,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_window_through_a_bag_localizes_as_through_the_log() {
        use objloc_scanmatch::carmen::{CarmenOptions, read_carmen};
        use objloc_scanmatch::occupancy_mapping::{MappingConfig, map_from_log};
        let path =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../bag/tests/data/tiny.log");
        let log = read_carmen(&path, &CarmenOptions::default()).unwrap();
        let grid = map_from_log(&log, &MappingConfig::default(), |_| true).unwrap();
        let mut cfg = CarmenGlobalConfig::new(100, ScanModel::LikelihoodField, 3);
        cfg.window_scans = 5;
        cfg.success_from = 2;
        for model in [ScanModel::LikelihoodField, ScanModel::Beam] {
            cfg.localizer.scan.model = model;
            cfg.source = Source::Log;
            let from_log = run_window(&log, &grid, &cfg, 1, 1).unwrap();
            cfg.source = Source::Bag;
            let from_bag = run_window(&log, &grid, &cfg, 1, 1).unwrap();
            assert_eq!(from_log.position_errors_m.len(), 5);
            assert_eq!(from_log, from_bag, "{model:?}");
            // Another seed gives other estimates: the comparison can fail.
            cfg.seed = 4;
            let other = run_window(&log, &grid, &cfg, 1, 1).unwrap();
            assert_ne!(other.position_errors_m, from_bag.position_errors_m);
            cfg.seed = 3;
        }
    }

    #[test]
    fn no_return_ranges_are_out_of_the_scan() {
        use objloc_scanmatch::carmen::{CarmenOptions, read_carmen};
        let path =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../bag/tests/data/tiny.log");
        let log = read_carmen(&path, &CarmenOptions::default()).unwrap();
        let (events, truth) = window_events(&log, 0, 60, 0.05);
        let scans: Vec<_> = events
            .iter()
            .filter_map(|e| match &e.message {
                Message::LaserScan(s) => Some(s),
                _ => None,
            })
            .collect();
        assert_eq!(scans.len(), truth.len());
        for s in scans {
            assert!(s.range_max < log.max_range_m as f32);
            assert_eq!(s.range_min, 0.05);
        }
    }

    #[test]
    fn windows_are_evenly_spaced_and_end_at_the_log_end() {
        assert_eq!(
            window_starts(910, 10, 60),
            vec![0, 94, 188, 283, 377, 472, 566, 661, 755, 850]
        );
        assert_eq!(window_starts(50, 3, 60), vec![0, 0, 0]);
        assert_eq!(window_starts(100, 1, 60), vec![0]);
    }

    #[test]
    fn convergence_is_the_first_scan_from_which_all_stay_within_bounds() {
        let cfg = CarmenGlobalConfig {
            success_from: 2,
            ..CarmenGlobalConfig::new(10, ScanModel::LikelihoodField, 1)
        };
        let w = summarize_window(
            1,
            0,
            vec![3.0, 0.1, 0.5, 0.05, 0.04, 0.03],
            vec![1.0; 6],
            &cfg,
        );
        assert!(!w.success && !w.tuning);
        assert_eq!(w.scans_to_converge, Some(4));
        assert_eq!(w.median_error_after_m, Some(0.04));
        let w = summarize_window(
            0,
            0,
            vec![3.0, 0.5, 0.1, 0.1],
            vec![1.0, 1.0, 1.0, 6.0],
            &cfg,
        );
        assert!(!w.success);
        assert_eq!(w.scans_to_converge, None);
        let w = summarize_window(0, 0, vec![3.0, 0.5, 0.1, 0.1], vec![1.0; 4], &cfg);
        assert!(w.success && w.tuning);
        let s = summarize(&[&w]);
        assert_eq!(
            (s.success_rate, s.median_scans_to_converge),
            (1.0, Some(3.0))
        );
    }
}
