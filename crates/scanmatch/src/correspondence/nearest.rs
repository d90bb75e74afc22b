//! Nearest-neighbour queries on a 2D point set, behind a small trait so that the k-d tree
//! (kiddo 6) can be swapped or checked against brute force.

use kiddo::{ImmutableKdTree, SquaredEuclidean};
use std::num::NonZero;

/// Nearest-neighbour queries over a fixed set of points, indexed as given.
pub trait NearestNeighbors {
    /// The nearest point to `q`: `(index, squared distance)`, or `None` when the set is empty.
    fn nearest(&self, q: [f64; 2]) -> Option<(usize, f64)>;

    /// Up to `k` nearest points, nearest first: `(index, squared distance)`.
    fn k_nearest(&self, q: [f64; 2], k: usize) -> Vec<(usize, f64)>;
}

/// A kiddo k-d tree over 2D points.
pub struct KdTree2 {
    tree: Option<ImmutableKdTree<f64, 2>>,
    len: usize,
}

impl KdTree2 {
    /// Builds the tree (an empty or unbuildable set answers every query with nothing).
    #[must_use]
    pub fn new(points: &[[f64; 2]]) -> Self {
        let tree = if points.is_empty() {
            None
        } else {
            ImmutableKdTree::new_from_slice(points).ok()
        };
        KdTree2 {
            tree,
            len: points.len(),
        }
    }
}

impl NearestNeighbors for KdTree2 {
    fn nearest(&self, q: [f64; 2]) -> Option<(usize, f64)> {
        let tree = self.tree.as_ref()?;
        let n = tree
            .query(&q)
            .nearest_one::<SquaredEuclidean<f64>>()
            .execute();
        Some((n.item as usize, n.distance))
    }

    fn k_nearest(&self, q: [f64; 2], k: usize) -> Vec<(usize, f64)> {
        let (Some(tree), Some(k)) = (self.tree.as_ref(), NonZero::new(k.min(self.len))) else {
            return Vec::new();
        };
        tree.query(&q)
            .nearest_n::<SquaredEuclidean<f64>>(k)
            .execute()
            .into_iter()
            .map(|r| (r.item as usize, r.distance))
            .collect()
    }
}

/// Exhaustive search: the reference the k-d tree is tested against.
pub struct BruteForce(pub Vec<[f64; 2]>);

impl NearestNeighbors for BruteForce {
    fn nearest(&self, q: [f64; 2]) -> Option<(usize, f64)> {
        self.k_nearest(q, 1).first().copied()
    }

    fn k_nearest(&self, q: [f64; 2], k: usize) -> Vec<(usize, f64)> {
        let mut all: Vec<(usize, f64)> = self
            .0
            .iter()
            .enumerate()
            .map(|(i, p)| (i, (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)))
            .collect();
        all.sort_by(|a, b| a.1.total_cmp(&b.1));
        all.truncate(k);
        all
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::RngExt;

    #[test]
    fn kd_tree_agrees_with_brute_force() {
        let mut rng = objloc_core::rng::stream(3, &[1]);
        let pts: Vec<[f64; 2]> = (0..500)
            .map(|_| [rng.random_range(-5.0..5.0), rng.random_range(-5.0..5.0)])
            .collect();
        let (tree, brute) = (KdTree2::new(&pts), BruteForce(pts.clone()));
        for _ in 0..200 {
            let q = [rng.random_range(-6.0..6.0), rng.random_range(-6.0..6.0)];
            assert!((tree.nearest(q).unwrap().1 - brute.nearest(q).unwrap().1).abs() < 1e-12);
            let (a, b) = (tree.k_nearest(q, 5), brute.k_nearest(q, 5));
            assert_eq!(a.len(), 5);
            for (x, y) in a.iter().zip(&b) {
                assert!((x.1 - y.1).abs() < 1e-12);
            }
        }
        assert!(KdTree2::new(&[]).nearest([0.0, 0.0]).is_none());
    }
}
