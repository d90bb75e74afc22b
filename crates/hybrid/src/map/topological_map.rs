//! The global topological map M = {N, A} (Eq. 3, Sec. 3.2 of the hybrid-map paper): nodes and
//! arcs, the adjacency matrix of Fig. 4, and shortest paths between nodes.
//!
//! An arc A_kj carries the distance d_kj = d_jk and the coordinate transformation (R_kj, t_kj)
//! between the neighbouring nodes, measured by aligning their horizontal depth maps
//! ([`crate::node_alignment`]). Here [`MapArc::transform`] is the pose of node `to` in the frame
//! of node `from`; the reverse direction is its inverse.

use crate::node::Node;
use objloc_core::Se2;
use serde::{Deserialize, Serialize};
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// The version written into (and required of) hybrid-map files.
pub const MAP_FORMAT_VERSION: u32 = 1;

/// An arc between two neighbouring nodes (Eq. 3).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MapArc {
    /// Index of one node.
    pub from: usize,
    /// Index of the other.
    pub to: usize,
    /// d_kj (metres).
    pub distance_m: f64,
    /// (R_kj, t_kj): the pose of `to` in the frame of `from`.
    pub transform: Se2,
}

/// The hybrid map: global topological map of local hybrid maps.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HybridMap {
    /// File format version ([`MAP_FORMAT_VERSION`]).
    pub version: u32,
    /// Length of every feature descriptor.
    pub descriptor_dim: usize,
    /// Radius of each node's boundary (Sec. 5.1.1: 3.5 m).
    pub node_radius_m: f64,
    /// N.
    pub nodes: Vec<Node>,
    /// A.
    pub arcs: Vec<MapArc>,
}

/// A route between two nodes.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Route {
    /// Node indices from start to goal.
    pub nodes: Vec<usize>,
    /// Sum of the arc distances (metres).
    pub distance_m: f64,
    /// The pose of the goal node in the start node's frame, composed along the route.
    pub transform: Se2,
}

impl HybridMap {
    /// The arcs leaving node `k`: (neighbour, distance, pose of the neighbour in k's frame).
    pub fn neighbours(&self, k: usize) -> impl Iterator<Item = (usize, f64, Se2)> + '_ {
        self.arcs.iter().filter_map(move |a| {
            if a.from == k {
                Some((a.to, a.distance_m, a.transform))
            } else if a.to == k {
                Some((a.from, a.distance_m, a.transform.inverse()))
            } else {
                None
            }
        })
    }

    /// The adjacency matrix of distances (Fig. 4): `INFINITY` (the paper's D) between nodes
    /// without an arc, 0 on the diagonal.
    #[must_use]
    pub fn adjacency_matrix(&self) -> Vec<Vec<f64>> {
        let n = self.nodes.len();
        let mut m = vec![vec![f64::INFINITY; n]; n];
        (0..n).for_each(|k| m[k][k] = 0.0);
        for a in &self.arcs {
            let d = a.distance_m.min(m[a.from][a.to]);
            m[a.from][a.to] = d;
            m[a.to][a.from] = d;
        }
        m
    }

    /// Dijkstra's shortest route from node `start` to node `goal` over the arcs, or `None`
    /// when they are not connected (or an index is out of range).
    #[must_use]
    pub fn shortest_path(&self, start: usize, goal: usize) -> Option<Route> {
        let n = self.nodes.len();
        if start >= n || goal >= n {
            return None;
        }
        let (dist, prev) = self.dijkstra(start);
        if !dist[goal].is_finite() {
            return None;
        }
        let mut nodes = vec![goal];
        while let Some(p) = prev[*nodes.last()?] {
            nodes.push(p);
        }
        nodes.reverse();
        let transform = nodes.windows(2).fold(Se2::IDENTITY, |t, w| {
            let step = self
                .neighbours(w[0])
                .find(|(j, ..)| *j == w[1])
                .map_or(Se2::IDENTITY, |(_, _, s)| s);
            t * step
        });
        Some(Route {
            nodes,
            distance_m: dist[goal],
            transform,
        })
    }

    /// Distances from `start` to every node and each node's predecessor on its route.
    fn dijkstra(&self, start: usize) -> (Vec<f64>, Vec<Option<usize>>) {
        let n = self.nodes.len();
        let (mut dist, mut prev) = (vec![f64::INFINITY; n], vec![None; n]);
        let mut heap = BinaryHeap::new();
        dist[start] = 0.0;
        heap.push(Visit(0.0, start));
        while let Some(Visit(d, k)) = heap.pop() {
            if d > dist[k] {
                continue;
            }
            for (j, w, _) in self.neighbours(k) {
                let nd = d + w;
                if nd < dist[j] {
                    dist[j] = nd;
                    prev[j] = Some(k);
                    heap.push(Visit(nd, j));
                }
            }
        }
        (dist, prev)
    }

    /// Chains the arc transforms along shortest routes from node `root` (Fig. 13): every
    /// connected node's `aligned_pose` becomes `root.world_pose ∘ route transform`;
    /// unconnected nodes keep theirs.
    pub fn chain_alignment(&mut self, root: usize) {
        if root >= self.nodes.len() {
            return;
        }
        let origin = self.nodes[root].world_pose;
        for k in 0..self.nodes.len() {
            if let Some(route) = self.shortest_path(root, k) {
                self.nodes[k].aligned_pose = origin * route.transform;
            }
        }
    }
}

/// A heap entry ordered so that the nearest pops first.
#[derive(PartialEq)]
struct Visit(f64, usize);

impl Eq for Visit {}

impl Ord for Visit {
    fn cmp(&self, other: &Self) -> Ordering {
        other.0.total_cmp(&self.0).then(self.1.cmp(&other.1))
    }
}

impl PartialOrd for Visit {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
