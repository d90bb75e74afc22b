//! Sampling a scan-ordered polyline at whole degrees: the depth map of the hybrid-map paper
//! read as depth *at* h degrees (Eq. 1 and, after the move of Eq. 21, z_st(h') of Eq. 22).

use crate::depth_map::BINS;
use crate::similarity::fast_atan2;
use std::sync::LazyLock;

/// Whether consecutive points at ranges `ra`, `rb` and distance `gap` apart lie on one surface:
/// closer than 5 cm plus three times the arc of 1° at their range (a surface inclined up to ~70°
/// to the ray still connects; a depth jump does not).
#[must_use]
pub fn connected(ra: f64, rb: f64, gap: f64) -> bool {
    gap < 0.05 + 3.0 * ra.max(rb) * std::f64::consts::PI / 180.0
}

/// Unit vectors of the whole-degree rays.
static RAYS: LazyLock<[[f64; 2]; BINS]> = LazyLock::new(|| {
    let mut rays = [[0.0; 2]; BINS];
    for (h, r) in rays.iter_mut().enumerate() {
        let (s, c) = (h as f64).to_radians().sin_cos();
        *r = [c, s];
    }
    rays
});

/// ⌊x⌋ for |x| < 2⁶² without a libm call (the build has no SSE4.1 `roundsd`, and `floor`,
/// `ceil`, `round` were a fifth of the cost of rendering).
pub(crate) fn floor_i(x: f64) -> i64 {
    let t = x as i64;
    if (t as f64) > x { t - 1 } else { t }
}

/// ⌈x⌉, as [`floor_i`].
fn ceil_i(x: f64) -> i64 {
    -floor_i(-x)
}

/// The bin of whole degree `h`, for |h| < 2⁶² (`rem_euclid` without a division).
fn wrap(h: i64) -> usize {
    let m = BINS as i64;
    let h = if (0..m).contains(&h) {
        h
    } else {
        h.rem_euclid(m)
    };
    h as usize
}

/// A point of the polyline with its polar coordinates (degrees).
#[derive(Clone, Copy)]
struct Vertex {
    p: [f64; 2],
    range: f64,
    deg: f64,
}

/// Z-buffers a scan-ordered point sequence into `out` (ranges per whole degree, `INFINITY` =
/// empty): each connected segment is intersected with the rays at the whole degrees it spans;
/// a point connected to neither neighbour goes to its nearest bin.
pub fn render(points: impl Iterator<Item = [f64; 2]>, out: &mut [f64; BINS]) {
    let rays = &*RAYS;
    let put = |h: i64, r: f64, out: &mut [f64; BINS]| {
        let slot = &mut out[wrap(h)];
        if r > 0.0 && r < *slot {
            *slot = r;
        }
    };
    let (mut prev, mut prev_linked): (Option<Vertex>, bool) = (None, false);
    for p in points {
        let v = Vertex {
            p,
            range: (p[0] * p[0] + p[1] * p[1]).sqrt(),
            deg: fast_atan2(p[1], p[0]).to_degrees(),
        };
        let d = prev.map_or([0.0; 2], |a| [p[0] - a.p[0], p[1] - a.p[1]]);
        let linked =
            prev.is_some_and(|a| connected(a.range, v.range, (d[0] * d[0] + d[1] * d[1]).sqrt()));
        match prev {
            Some(a) if linked => {
                // Both directions are in (−180°, 180°]: one turn at most separates them.
                let mut delta = v.deg - a.deg;
                if delta > 180.0 {
                    delta -= 360.0;
                } else if delta < -180.0 {
                    delta += 360.0;
                }
                // A segment spanning more than 10° passes close to the sensor: no reliable ranges.
                if delta.abs() <= 10.0 {
                    let (lo, hi) = (a.deg.min(a.deg + delta), a.deg.max(a.deg + delta));
                    let cross = a.p[0] * d[1] - a.p[1] * d[0];
                    for h in ceil_i(lo)..=floor_i(hi) {
                        let [c, s] = rays[wrap(h)];
                        let den = c * d[1] - s * d[0];
                        if den.abs() > 1e-12 {
                            put(h, cross / den, out);
                        }
                    }
                }
            }
            Some(a) if !prev_linked => put(floor_i(a.deg + 0.5), a.range, out),
            _ => {}
        }
        (prev, prev_linked) = (Some(v), linked);
    }
    if let Some(a) = prev.filter(|_| !prev_linked) {
        put(floor_i(a.deg + 0.5), a.range, out);
    }
}
