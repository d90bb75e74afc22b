//! CARMEN laser logs (`.log`, or `.log.gz` read through flate2), as described in
//! `shared/data/README.md`.
//!
//! Two records matter: `FLASER n r1 … rn x y θ odom_x odom_y odom_θ ipc_ts host logger_ts`
//! (front laser; `x y θ` is the SLAM-corrected laser pose in the "corrected" logs) and
//! `ODOM x y θ tv rv accel ipc_ts host logger_ts` (raw wheel odometry). Each FLASER is paired
//! with the last ODOM line **before it in the file**, never by timestamp (some logs print
//! timestamps with six significant digits). Other records (`PARAM`, `NEFF`, `SYNC`, comments) are
//! skipped, except `PARAM robot_front_laser_max`, which sets the "no return" range when the caller
//! gives none.

use crate::scan::RangeScan;
use objloc_core::{FormatError, Se2};
use std::f64::consts::PI;
use std::io::{BufRead, BufReader, Read};
use std::path::Path;

/// How a log is read.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CarmenOptions {
    /// Ranges at or above this mean "no return". `None`: the log's `PARAM robot_front_laser_max`
    /// if it has one, else [`CarmenOptions::DEFAULT_MAX_RANGE_M`].
    pub max_range_m: Option<f64>,
    /// The largest beam count a FLASER may claim (bounds memory on hostile input).
    pub max_beams: usize,
    /// The largest (decompressed) log accepted, in bytes.
    pub max_bytes: u64,
}

impl CarmenOptions {
    /// 80 m: below the "no return" codes of the SICK logs (81.83, 81.91) and above any real
    /// indoor return of an 80 m scanner.
    pub const DEFAULT_MAX_RANGE_M: f64 = 80.0;
}

impl Default for CarmenOptions {
    fn default() -> Self {
        CarmenOptions {
            max_range_m: None,
            max_beams: 100_000,
            max_bytes: 1 << 30,
        }
    }
}

/// One FLASER record with its odometry.
#[derive(Debug, Clone, PartialEq)]
pub struct CarmenScan {
    /// Raw ranges (metres), first beam at −90°, counter-clockwise.
    pub ranges: Vec<f64>,
    /// The laser pose printed on the FLASER line (SLAM-corrected in the "corrected" logs).
    pub laser_pose: Se2,
    /// The odometry pose printed on the FLASER line.
    pub flaser_odom: Se2,
    /// The last ODOM record before this line in the file, if any.
    pub odometry: Option<Se2>,
    /// The IPC timestamp (seconds).
    pub timestamp: f64,
    /// The 1-based line of the record, for messages.
    pub line: usize,
}

/// A whole log: its scans in file order.
#[derive(Debug, Clone, PartialEq)]
pub struct CarmenLog {
    /// FLASER records, in file order (scan index = position here).
    pub scans: Vec<CarmenScan>,
    /// Number of ODOM records seen.
    pub odometry_records: usize,
    /// The "no return" range used for [`CarmenScan::to_range_scan`].
    pub max_range_m: f64,
}

/// The bearing of beam `b` of an `n`-beam, 180° scan: `−90° + b·step`, with step = 180°/n for
/// even `n` (180 → 1°, 360 → 0.5°) and 180°/(n − 1) for odd `n` (−90° to +90° inclusive).
#[must_use]
pub fn beam_angle(b: usize, n: usize) -> f64 {
    let step = if n.is_multiple_of(2) || n < 2 {
        PI / n.max(1) as f64
    } else {
        PI / (n - 1) as f64
    };
    -PI / 2.0 + b as f64 * step
}

impl CarmenScan {
    /// The scan as bearings and ranges; a beam is valid when `min_range < r < max_range` (and
    /// below the log's "no return" range, so pass `log.max_range_m` or less).
    #[must_use]
    pub fn to_range_scan(&self, min_range: f64, max_range: f64) -> RangeScan {
        let n = self.ranges.len();
        let angles = (0..n).map(|b| beam_angle(b, n)).collect();
        RangeScan::new(angles, self.ranges.clone(), min_range, max_range)
    }
}

/// Reads a CARMEN log; names ending in `.gz` are decompressed.
pub fn read_carmen(path: &Path, options: &CarmenOptions) -> Result<CarmenLog, FormatError> {
    let file = std::fs::File::open(path).map_err(|e| FormatError::io(path, e))?;
    let gz = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("gz"));
    // take() bounds the decompressed size too, so a gzip bomb stops at max_bytes.
    let raw: Box<dyn Read> = if gz {
        Box::new(flate2::read::GzDecoder::new(file))
    } else {
        Box::new(file)
    };
    parse_carmen(
        BufReader::new(raw.take(options.max_bytes + 1)),
        path,
        options,
    )
}

/// Parses a CARMEN log from any reader; `path` only names the source in errors.
pub fn parse_carmen(
    reader: impl BufRead,
    path: &Path,
    options: &CarmenOptions,
) -> Result<CarmenLog, FormatError> {
    let mut scans = Vec::new();
    let (mut odometry, mut odometry_records, mut param_max) = (None, 0usize, None);
    let mut bytes = 0u64;
    for (index, line) in reader.lines().enumerate() {
        let number = index + 1;
        let line = line.map_err(|e| match e.kind() {
            std::io::ErrorKind::InvalidData => FormatError::line(path, number, "not UTF-8 text"),
            _ => FormatError::io(path, e),
        })?;
        bytes += line.len() as u64 + 1;
        if bytes > options.max_bytes {
            return Err(FormatError::TooLarge {
                path: path.into(),
                size: bytes,
                limit: options.max_bytes,
            });
        }
        let mut tokens = line.split_ascii_whitespace();
        match tokens.next() {
            Some("FLASER") => {
                let mut scan = parse_flaser(tokens, options.max_beams)
                    .map_err(|p| FormatError::line(path, number, format!("FLASER: {p}")))?;
                scan.odometry = odometry;
                scan.line = number;
                scans.push(scan);
            }
            Some("ODOM") => {
                let v = numbers(&mut tokens, 3, "x y θ")
                    .map_err(|p| FormatError::line(path, number, format!("ODOM: {p}")))?;
                odometry = Some(Se2::new(v[0], v[1], v[2]));
                odometry_records += 1;
            }
            Some("PARAM") if tokens.next() == Some("robot_front_laser_max") => {
                param_max = tokens
                    .next()
                    .and_then(|t| t.parse::<f64>().ok())
                    .filter(|r| *r > 0.0);
            }
            _ => {}
        }
    }
    let max_range_m = options
        .max_range_m
        .or(param_max)
        .unwrap_or(CarmenOptions::DEFAULT_MAX_RANGE_M);
    Ok(CarmenLog {
        scans,
        odometry_records,
        max_range_m,
    })
}

/// Parses the fields after `FLASER`; the error says what was expected.
fn parse_flaser<'a>(
    mut tokens: impl Iterator<Item = &'a str>,
    max_beams: usize,
) -> Result<CarmenScan, String> {
    let n_token = tokens.next().ok_or("missing the beam count n")?;
    let n: usize = n_token
        .parse()
        .map_err(|_| format!("beam count `{n_token}` is not a non-negative integer"))?;
    if n > max_beams {
        return Err(format!(
            "claims {n} beams, more than the {max_beams} accepted"
        ));
    }
    // Collect the rest first: a line claiming more beams than it holds is refused before any
    // allocation proportional to n.
    let rest: Vec<&str> = tokens.collect();
    if rest.len() < n + 6 {
        return Err(format!(
            "claims {n} beams but has only {} fields after n (expected n ranges + x y θ odom_x odom_y odom_θ)",
            rest.len()
        ));
    }
    let mut it = rest.iter().copied();
    let ranges = numbers(&mut it, n, "a range")?;
    if let Some(bad) = ranges.iter().position(|r| *r < 0.0) {
        return Err(format!(
            "range {} is {}, expected ≥ 0",
            bad + 1,
            ranges[bad]
        ));
    }
    let pose = numbers(&mut it, 6, "the laser and odometry poses")?;
    let timestamp = it.next().and_then(|t| t.parse().ok()).unwrap_or(f64::NAN);
    Ok(CarmenScan {
        ranges,
        laser_pose: Se2::new(pose[0], pose[1], pose[2]),
        flaser_odom: Se2::new(pose[3], pose[4], pose[5]),
        odometry: None,
        timestamp,
        line: 0,
    })
}

/// Reads `count` finite numbers.
fn numbers<'a>(
    tokens: &mut impl Iterator<Item = &'a str>,
    count: usize,
    what: &str,
) -> Result<Vec<f64>, String> {
    let mut out = Vec::with_capacity(count);
    for k in 0..count {
        let t = tokens
            .next()
            .ok_or_else(|| format!("line ends after {k} of {count} numbers ({what})"))?;
        match t.parse::<f64>() {
            Ok(v) if v.is_finite() => out.push(v),
            _ => {
                return Err(format!(
                    "`{t}` is not a finite number ({what}, field {})",
                    k + 1
                ));
            }
        }
    }
    Ok(out)
}
