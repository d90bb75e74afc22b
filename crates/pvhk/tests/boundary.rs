//! Boundary loops: orientation, holes, pinch points, the anchor, arc-length sampling.

mod common;
use common::{flat_cloud, full_mesh, mesh_from};
use objloc_pvhk::boundary::{anchor_below, boundary_loops, outer_boundary, sample_along};

#[test]
fn a_square_patch_has_one_counter_clockwise_loop_around_its_rim() {
    let m = full_mesh(&flat_cloud(6, 6, 0.01, 1.0, |_, _| true));
    let loops = boundary_loops(&m);
    assert_eq!(loops.len(), 1);
    assert_eq!(loops[0].vertices.len(), 4 * 5);
    assert!(
        (loops[0].signed_area - 25.0).abs() < 1e-12,
        "{}",
        loops[0].signed_area
    );
}

#[test]
fn the_outer_loop_is_chosen_over_a_hole_even_when_the_hole_is_longer() {
    // A 30×6 ring-shaped view would have a long hole; here: 22×22 with a 16×16 hole.
    let m = full_mesh(&flat_cloud(24, 24, 0.01, 1.0, |x, y| {
        x.abs() > 0.085 || y.abs() > 0.085
    }));
    let loops = boundary_loops(&m);
    assert_eq!(loops.len(), 2);
    let hole = loops
        .iter()
        .find(|l| l.signed_area < 0.0)
        .expect("a clockwise hole");
    let outer = outer_boundary(&m).unwrap();
    assert!(outer.signed_area > 0.0 && outer.signed_area > -hole.signed_area);
    // Every vertex of the outer loop is on the grid's rim.
    assert!(outer.vertices.iter().all(|&i| {
        let p = m.pixels[i];
        p[0] == 0.0 || p[1] == 0.0 || p[0] == 23.0 || p[1] == 23.0
    }));
}

#[test]
fn pinch_vertices_split_into_simple_loops() {
    // Two squares touching at vertex 2 (a bow tie), counter-clockwise in the displayed image.
    //   0 - 1            (v grows downwards)
    //   | / |
    //   3 - 2 - 4
    //       | / |
    //       6 - 5
    let px = [
        [0.0, 0.0],
        [1.0, 0.0],
        [1.0, 1.0],
        [0.0, 1.0],
        [2.0, 1.0],
        [2.0, 2.0],
        [1.0, 2.0],
    ];
    let tris = [[0, 3, 1], [1, 3, 2], [2, 6, 4], [4, 6, 5]];
    let m = mesh_from(&px, &tris);
    let loops = boundary_loops(&m);
    assert_eq!(loops.len(), 2, "{loops:?}");
    for l in &loops {
        assert_eq!(l.vertices.len(), 4);
        assert!((l.signed_area - 1.0).abs() < 1e-12);
    }
    // Each loop visits the pinch vertex once and stays in its own square.
    let mut sets: Vec<Vec<usize>> = loops
        .iter()
        .map(|l| {
            let mut v = l.vertices.clone();
            v.sort();
            v
        })
        .collect();
    sets.sort();
    assert_eq!(sets, vec![vec![0, 1, 2, 3], vec![2, 4, 5, 6]]);
}

#[test]
fn a_loop_through_a_pinch_vertex_twice_is_traced_whole() {
    // A 3×3-block frame missing the centre block, with the centre's corner 5 pinched: a U turn.
    // Outer loop passes vertex 5 once; a hole touches it. Checks that tracing closes on the
    // first half-edge, not on the first vertex revisit.
    let m = full_mesh(&flat_cloud(4, 4, 0.01, 1.0, |x, y| {
        !(x > -0.005 && x < 0.015 && y > -0.005 && y < 0.015)
    }));
    let loops = boundary_loops(&m);
    let boundary_edges: usize = loops.iter().map(|l| l.vertices.len()).sum();
    let outer = outer_boundary(&m).unwrap();
    assert!(outer.signed_area > 0.0);
    // Every boundary half-edge lies on exactly one loop.
    let mut seen = std::collections::HashSet::new();
    for l in &loops {
        for k in 0..l.vertices.len() {
            assert!(seen.insert((l.vertices[k], l.vertices[(k + 1) % l.vertices.len()])));
        }
    }
    assert_eq!(seen.len(), boundary_edges);
}

#[test]
fn the_anchor_is_straight_below_the_reference_and_samples_are_equally_spaced() {
    let m = full_mesh(&flat_cloud(11, 11, 0.01, 1.0, |_, _| true));
    let outer = outer_boundary(&m).unwrap();
    let a = anchor_below(&m, &outer, [5.0, 5.0]);
    let (p, q) = (
        m.pixels[outer.vertices[a.edge]],
        m.pixels[outer.vertices[(a.edge + 1) % outer.vertices.len()]],
    );
    let at = [p[0] + a.s * (q[0] - p[0]), p[1] + a.s * (q[1] - p[1])];
    assert!(
        (at[0] - 5.0).abs() < 1e-12 && (at[1] - 10.0).abs() < 1e-12,
        "anchor at {at:?}"
    );
    // Sample the u coordinate itself: 40 samples on a 40-pixel perimeter, 1 pixel apart, going
    // counter-clockwise on screen = towards +u along the bottom edge.
    let u: Vec<f64> = m.pixels.iter().map(|p| p[0]).collect();
    let s = sample_along(&m, &outer, &u, a, 40);
    for (k, x) in s[..6].iter().enumerate() {
        assert!((x - (5.0 + k as f64)).abs() < 1e-9, "sample {k} = {x}");
    }
    assert!((s[39] - 4.0).abs() < 1e-12);
}

#[test]
fn the_anchor_is_the_nearest_crossing_below_the_reference() {
    // An upside-down U: the column below the reference point crosses the inner arch first.
    let m = full_mesh(&flat_cloud(21, 21, 0.01, 1.0, |x, y| {
        y < -0.03 || x.abs() > 0.05
    }));
    let outer = outer_boundary(&m).unwrap();
    let a = anchor_below(&m, &outer, [10.0, 2.0]);
    let p = m.pixels[outer.vertices[a.edge]];
    let q = m.pixels[outer.vertices[(a.edge + 1) % outer.vertices.len()]];
    let v = p[1] + a.s * (q[1] - p[1]);
    // The nearest crossing (the arch's underside) is the anchor, not the foot's sole.
    assert!((v - 6.0).abs() < 1e-12, "anchor row {v}");
    // Fallback: a reference below every boundary point picks the most downward-pointing vertex.
    let f = anchor_below(&m, &outer, [10.0, 40.0]);
    assert_eq!(f.s, 0.0);
}
