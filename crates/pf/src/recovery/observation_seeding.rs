//! Poses consistent with what the robot sees now, for re-seeding a filter that has lost track
//! (sensor resetting, Lenser & Veloso 2000; the proposal of augmented MCL, Probabilistic
//! Robotics Table 8.3, drawn from the observations rather than uniformly).
//!
//! With two or more observations, an ordered pair of observations is matched to an ordered pair
//! of distinct map objects of compatible separation, which fixes the pose exactly (a two-point
//! alignment); with one, the robot lies on the circle of radius `‖T̃‖` around a map object, with
//! its heading fixed by the bearing. Each seed is jittered by σ_T and must lie in free space.
//!
//! The appearance evidence of the frame steers the single-observation proposal: the object is
//! drawn in proportion to how well its class explains the descriptor (update `class`), and with
//! the `glsor3d` tables the view angle too, which puts the robot at a point of the circle
//! rather than anywhere on it (the inverse of Eq. 6: the robot is at direction `θ_k + v` from
//! object `k`).

use crate::free_space::FreeSpace;
use crate::landmark_index::LandmarkIndex;
use crate::landmark_likelihood::Appearance;
use objloc_core::Se2;
use objloc_core::odometry::standard_normal;
use rand::{Rng, RngExt};
use std::cell::OnceCell;

/// Draws up to `count` poses consistent with the observed positions `T̃_n` (robot frame).
/// Returns fewer (possibly none) when few consistent free poses exist; at most `50·count` draws.
pub fn seed_from_observations<R: Rng + ?Sized>(
    free: &FreeSpace,
    index: &LandmarkIndex,
    positions: &[[f64; 2]],
    appearance: &Appearance,
    sigma: f64,
    count: usize,
    rng: &mut R,
) -> Vec<Se2> {
    let k = index.landmarks.len();
    let mut out = Vec::with_capacity(count);
    if positions.is_empty() || k == 0 {
        return out;
    }
    // Built on first use: pairs propose most poses, and a proposal costs an `exp` per class
    // and view bin.
    let proposals: Vec<OnceCell<SingleProposal>> =
        (0..positions.len()).map(|_| OnceCell::new()).collect();
    let proposal =
        |n: usize| proposals[n].get_or_init(|| SingleProposal::new(index, appearance, n));
    for _ in 0..50 * count {
        if out.len() == count {
            break;
        }
        let pose = if positions.len() >= 2 && k >= 2 && rng.random::<f64>() < 0.8 {
            seed_pair(index, positions, sigma, rng)
        } else {
            Some(seed_single(index, positions, proposal, rng))
        };
        let Some(p) = pose else { continue };
        let p = Se2::new(
            p.x + sigma * standard_normal(rng),
            p.y + sigma * standard_normal(rng),
            p.theta
                + 0.5 * sigma / positions[0][0].hypot(positions[0][1]).max(0.5)
                    * standard_normal(rng),
        );
        if free.contains(p.x, p.y) {
            out.push(p);
        }
    }
    out
}

/// For one observation, the cumulative appearance weight over (class, view bin), each class
/// weighted by its number of objects; an object of the drawn class is then drawn uniformly.
/// This is the proposal over (object, view bin) ∝ `p(d_n | c_k, v)`, at a cost that does not
/// grow with the map.
struct SingleProposal {
    bins: usize,
    cdf: Vec<f64>,
    members: Vec<Vec<usize>>,
}

impl SingleProposal {
    fn new(index: &LandmarkIndex, appearance: &Appearance, n: usize) -> Self {
        let mut members = vec![Vec::new(); index.classes.len().max(1)];
        for (k, o) in index.landmarks.iter().enumerate() {
            if let Some(m) = members.get_mut(o.class) {
                m.push(k);
            }
        }
        let (bins, weight): (usize, Box<dyn Fn(usize, usize) -> f64>) = match appearance {
            Appearance::None => (1, Box::new(|_, _| 0.0)),
            Appearance::Class { classes, log_p } => (
                1,
                Box::new(move |c, _| {
                    log_p
                        .get(n * classes + c)
                        .copied()
                        .unwrap_or(f64::NEG_INFINITY)
                }),
            ),
            Appearance::View {
                classes,
                bins,
                log_p,
            } => (
                *bins,
                Box::new(move |c, b| {
                    log_p
                        .get((n * classes + c) * bins + b)
                        .copied()
                        .unwrap_or(f64::NEG_INFINITY)
                }),
            ),
        };
        let logs: Vec<f64> = (0..members.len())
            .flat_map(|c| (0..bins).map(move |b| (c, b)))
            .map(|(c, b)| {
                if members[c].is_empty() {
                    f64::NEG_INFINITY
                } else {
                    weight(c, b)
                }
            })
            .collect();
        let m = logs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let mut total = 0.0;
        let cdf = logs
            .iter()
            .enumerate()
            .map(|(i, l)| {
                let count = members[i / bins].len() as f64;
                total += count * if m.is_finite() { (l - m).exp() } else { 1.0 };
                total
            })
            .collect();
        SingleProposal { bins, cdf, members }
    }

    /// An object and a view angle (`None` when the appearance says nothing about it).
    fn draw<R: Rng + ?Sized>(&self, rng: &mut R) -> (usize, Option<f64>) {
        let total = self.cdf.last().copied().unwrap_or(0.0);
        let u = rng.random::<f64>() * total;
        let i = self.cdf.partition_point(|&c| c < u).min(self.cdf.len() - 1);
        let class = &self.members[i / self.bins];
        let k = if class.is_empty() {
            0
        } else {
            class[rng.random_range(0..class.len())]
        };
        let view = (self.bins > 1).then(|| (i % self.bins) as f64 + rng.random::<f64>() - 0.5);
        (
            k,
            view.map(|b| b * std::f64::consts::TAU / self.bins as f64),
        )
    }
}

/// One observation matched to one object: a pose on the circle around it, at the drawn view
/// angle when the appearance gives one.
fn seed_single<'a, R: Rng + ?Sized>(
    index: &LandmarkIndex,
    positions: &[[f64; 2]],
    proposal: impl Fn(usize) -> &'a SingleProposal,
    rng: &mut R,
) -> Se2 {
    let n = rng.random_range(0..positions.len());
    let t = positions[n];
    let (k, view) = proposal(n).draw(rng);
    let o = index.landmarks[k];
    let phi = view.map_or_else(
        || rng.random::<f64>() * std::f64::consts::TAU,
        |v| o.theta + v,
    );
    let r = t[0].hypot(t[1]);
    let (x, y) = (o.x + r * phi.cos(), o.y + r * phi.sin());
    // The object is at bearing atan2(t) in the robot frame and at direction φ + π in the world.
    let theta = phi + std::f64::consts::PI - t[1].atan2(t[0]);
    Se2::new(x, y, theta)
}

/// Two observations matched to two distinct objects: the pose aligning both exactly.
fn seed_pair<R: Rng + ?Sized>(
    index: &LandmarkIndex,
    positions: &[[f64; 2]],
    sigma: f64,
    rng: &mut R,
) -> Option<Se2> {
    let n1 = rng.random_range(0..positions.len());
    let n2 = (n1 + 1 + rng.random_range(0..positions.len() - 1)) % positions.len();
    let k1 = rng.random_range(0..index.landmarks.len());
    let k2 = (k1 + 1 + rng.random_range(0..index.landmarks.len() - 1)) % index.landmarks.len();
    let (a, b) = (positions[n1], positions[n2]);
    let (p, q) = (index.landmarks[k1], index.landmarks[k2]);
    let (dr, dw) = ([b[0] - a[0], b[1] - a[1]], [q.x - p.x, q.y - p.y]);
    // Separations must agree within the noise of two positions (3σ·√2).
    if (dr[0].hypot(dr[1]) - dw[0].hypot(dw[1])).abs() > 3.0 * std::f64::consts::SQRT_2 * sigma {
        return None;
    }
    let theta = dw[1].atan2(dw[0]) - dr[1].atan2(dr[0]);
    let rot = Se2::new(0.0, 0.0, theta).rotate_vector(a);
    Some(Se2::new(p.x - rot[0], p.y - rot[1], theta))
}

#[cfg(test)]
mod tests {
    use super::*;
    use objloc_core::object_map::{Bounds, MAP_VERSION, MapObject, ObjectMap};
    use objloc_core::rng::stream;

    #[test]
    fn pair_seeds_land_on_the_true_pose() {
        let obj = |id, x, y| MapObject {
            id,
            class: "c".into(),
            x,
            y,
            theta: 0.0,
            radius: None,
        };
        let map = ObjectMap {
            version: MAP_VERSION,
            bounds: Bounds {
                min: [0.0, 0.0],
                max: [10.0, 10.0],
            },
            free_space: None,
            objects: vec![obj(1, 5.0, 2.0), obj(2, 6.0, 4.0), obj(3, 7.2, 1.6)],
        };
        let index = LandmarkIndex::new(&map, 0.9);
        let truth = Se2::new(2.0, 3.0, -0.3);
        let inv = truth.inverse();
        let positions: Vec<[f64; 2]> = map
            .objects
            .iter()
            .map(|o| inv.transform_point([o.x, o.y]))
            .collect();
        let seeds = seed_from_observations(
            &FreeSpace::new(&map),
            &index,
            &positions,
            &Appearance::None,
            0.05,
            500,
            &mut stream(1, &[]),
        );
        assert_eq!(seeds.len(), 500);
        let near = seeds
            .iter()
            .filter(|s| s.distance(&truth) < 0.2 && s.heading_error(&truth) < 0.1)
            .count();
        // Pair seeds (80 %) hit the truth when both pairs are matched right; the triangle is
        // scalene, so wrong pairs are mostly rejected by their separation.
        assert!(near > 100, "{near} of 500 near the truth");
    }
}
