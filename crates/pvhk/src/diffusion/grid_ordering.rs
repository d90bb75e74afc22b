//! A nested-dissection elimination order for the heat operator of a pixel-grid mesh, from the
//! vertices' pixel coordinates alone (George 1973).
//!
//! Grid triangles join pixels at most one grid step apart in each image direction, so the
//! vertices of one grid column (or row) separate the vertices left of it from those right of
//! it. Eliminating both halves first, recursively, and the separator last bounds the fill of the
//! Cholesky factor by O(n log n) on an n-vertex grid and needs no graph analysis, where the
//! approximate minimum degree ordering spent about a fifth of the factorisation time of a
//! 20 000-vertex view on ordering alone.

/// Pieces at most this large are eliminated in grid order.
const LEAF: usize = 64;

/// The elimination order (`order[k]` = the vertex eliminated k-th) of vertices at integer
/// grid positions `cells` (pixel position / stride).
#[must_use]
pub fn nested_dissection(cells: &[[i64; 2]]) -> Vec<usize> {
    let mut ids: Vec<usize> = (0..cells.len()).collect();
    let mut order = Vec::with_capacity(cells.len());
    dissect(cells, &mut ids, &mut order);
    order
}

fn dissect(cells: &[[i64; 2]], ids: &mut [usize], order: &mut Vec<usize>) {
    if ids.len() <= LEAF {
        ids.sort_unstable_by_key(|&i| (cells[i][1], cells[i][0]));
        order.extend_from_slice(ids);
        return;
    }
    let span = |axis: usize| {
        let (lo, hi) = ids.iter().fold((i64::MAX, i64::MIN), |(lo, hi), &i| {
            (lo.min(cells[i][axis]), hi.max(cells[i][axis]))
        });
        hi - lo
    };
    // Cut across the longer extent, at the median vertex's line.
    let axis = usize::from(span(1) > span(0));
    if span(axis) < 2 {
        ids.sort_unstable_by_key(|&i| (cells[i][1], cells[i][0]));
        order.extend_from_slice(ids);
        return;
    }
    let mid = ids.len() / 2;
    ids.select_nth_unstable_by_key(mid, |&i| cells[i][axis]);
    let line = cells[ids[mid]][axis];
    // Three-way partition around the line, O(n) per level.
    let (mut below, mut i, mut above) = (0, 0, ids.len());
    while i < above {
        let c = cells[ids[i]][axis];
        if c < line {
            ids.swap(below, i);
            below += 1;
            i += 1;
        } else if c > line {
            above -= 1;
            ids.swap(i, above);
        } else {
            i += 1;
        }
    }
    let (low, rest) = ids.split_at_mut(below);
    let (separator, high) = rest.split_at_mut(above - below);
    dissect(cells, low, order);
    dissect(cells, high, order);
    order.extend_from_slice(separator);
}

#[cfg(test)]
mod tests {
    use super::nested_dissection;

    #[test]
    fn the_order_is_a_permutation_with_the_middle_column_last() {
        // A 40 × 10 grid: the first cut is the column x = 20, eliminated last.
        let cells: Vec<[i64; 2]> = (0..10).flat_map(|y| (0..40).map(move |x| [x, y])).collect();
        let order = nested_dissection(&cells);
        let mut seen = order.clone();
        seen.sort_unstable();
        assert_eq!(seen, (0..cells.len()).collect::<Vec<_>>());
        assert!(order[order.len() - 10..].iter().all(|&i| cells[i][0] == 20));
    }
}
