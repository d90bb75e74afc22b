//! The adjacency matrix and Dijkstra routes of the topological map (Sec. 3.2, Fig. 4).

use objloc_core::Se2;
use objloc_hybrid::Node;
use objloc_hybrid::topological_map::{HybridMap, MAP_FORMAT_VERSION, MapArc};
use objloc_scanmatch::DepthMap360;

fn node(k: u32) -> Node {
    Node {
        id: k,
        name: format!("n{k}"),
        world_pose: Se2::IDENTITY,
        aligned_pose: Se2::IDENTITY,
        depth_map: DepthMap360::default(),
        objects: vec![],
    }
}

fn arc(from: usize, to: usize, d: f64) -> MapArc {
    MapArc {
        from,
        to,
        distance_m: d,
        transform: Se2::new(d, 0.0, 0.5),
    }
}

fn graph() -> HybridMap {
    // 0 —1— 1 —1— 2 —1— 3, plus a long shortcut 0 —5— 3 and an isolated node 4.
    HybridMap {
        version: MAP_FORMAT_VERSION,
        descriptor_dim: 36,
        node_radius_m: 3.5,
        nodes: (0..5).map(node).collect(),
        arcs: vec![
            arc(0, 1, 1.0),
            arc(1, 2, 1.0),
            arc(2, 3, 1.0),
            arc(0, 3, 5.0),
        ],
    }
}

#[test]
fn dijkstra_takes_the_short_way_round() {
    let m = graph();
    let r = m.shortest_path(0, 3).unwrap();
    assert_eq!(r.nodes, vec![0, 1, 2, 3]);
    assert!((r.distance_m - 3.0).abs() < 1e-12);
    // Composed transform: three steps of (1, 0, 0.5) rad.
    let step = Se2::new(1.0, 0.0, 0.5);
    let want = step * step * step;
    assert!(r.transform.distance(&want) < 1e-12 && r.transform.heading_error(&want) < 1e-12);
    // Backwards the arcs are inverted.
    let back = m.shortest_path(3, 0).unwrap();
    assert_eq!(back.nodes, vec![3, 2, 1, 0]);
    assert!(back.transform.distance(&want.inverse()) < 1e-9);
    assert!(m.shortest_path(0, 4).is_none());
    assert!(m.shortest_path(0, 9).is_none());
    assert_eq!(m.shortest_path(2, 2).unwrap().nodes, vec![2]);
}

#[test]
fn the_adjacency_matrix_holds_distances_and_d_elsewhere() {
    let a = graph().adjacency_matrix();
    assert_eq!(a[0][1], 1.0);
    assert_eq!(a[3][0], 5.0);
    assert!(a[1][3].is_infinite() && a[4][0].is_infinite());
    assert_eq!(a[2][2], 0.0);
}

#[test]
fn chaining_puts_nodes_where_the_arcs_say() {
    let mut m = graph();
    m.chain_alignment(0);
    let step = Se2::new(1.0, 0.0, 0.5);
    assert!(m.nodes[2].aligned_pose.distance(&(step * step)) < 1e-12);
}
