//! A toroidal cell grid on T² for near-neighbour queries.
//!
//! T² = [0, 1)² is cut into k × k square cells of side 1/k; point p lies in
//! cell (⌊k·p_x⌋, ⌊k·p_y⌋) (clamped to k − 1 against rounding), numbered
//! i·k + j. Two points closer than 1/k lie in the same or in neighbouring
//! cells, toroidally (cell indices modulo k), so a search for the neighbours
//! within r of a point visits the cells within ⌊r·k⌋ + 1 of its own instead of
//! all N points. [`CellLists`] buckets a static set by cell (a stable
//! counting sort: O(N + k²)); samplers that insert points one at a time keep
//! their own per-cell storage and use the grid for the indexing.

/// A k × k grid of cells over T².
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TorusGrid {
    k: usize,
}

/// The cells at offsets (1, 0), (−1, 1), (0, 1) and (1, 1): with the cell
/// itself, every unordered pair of neighbouring cells exactly once (for k ≥ 3).
pub const HALF_SHELL: [(isize, isize); 4] = [(1, 0), (-1, 1), (0, 1), (1, 1)];

impl TorusGrid {
    /// k cells per axis, k ≥ 1.
    pub fn new(k: usize) -> Self {
        assert!(k >= 1, "a grid has at least one cell");
        TorusGrid { k }
    }

    /// Cells per axis.
    pub fn k(&self) -> usize {
        self.k
    }

    /// The number of cells, k².
    pub fn cells(&self) -> usize {
        self.k * self.k
    }

    /// The cell (i, j) of p ∈ [0, 1)².
    #[inline]
    pub fn cell(&self, p: [f64; 2]) -> (usize, usize) {
        let i = ((p[0] * self.k as f64) as usize).min(self.k - 1);
        let j = ((p[1] * self.k as f64) as usize).min(self.k - 1);
        (i, j)
    }

    /// The number i·k + j of p's cell.
    #[inline]
    pub fn index(&self, p: [f64; 2]) -> usize {
        let (i, j) = self.cell(p);
        i * self.k + j
    }

    /// The number of cell (i + di, j + dj), indices modulo k.
    #[inline]
    pub fn offset(&self, i: usize, j: usize, di: isize, dj: isize) -> usize {
        let k = self.k as isize;
        ((i as isize + di).rem_euclid(k) * k + (j as isize + dj).rem_euclid(k)) as usize
    }

    /// The numbers of the cells within `reach` cells of (i, j) along each
    /// axis (the (2·reach + 1)² block, reach capped at ⌊k/2⌋), row by row:
    /// offsets di, then dj, from −reach to reach. For even k and reach k/2
    /// the outermost rows and columns coincide and are listed twice.
    pub fn near(&self, i: usize, j: usize, reach: usize) -> impl Iterator<Item = usize> + '_ {
        let reach = reach.min(self.k / 2) as isize;
        (-reach..=reach).flat_map(move |di| {
            let row = self.wrap(i, di) * self.k;
            (-reach..=reach).map(move |dj| row + self.wrap(j, dj))
        })
    }

    /// True when `f` holds for one of the cells of [`TorusGrid::near`]
    /// (stopping at the first): the same cells in the same order, as plain
    /// loops. Samplers that test every dart against its neighbourhood call
    /// this in their innermost loop.
    #[inline]
    pub fn any_near(
        &self,
        i: usize,
        j: usize,
        reach: usize,
        mut f: impl FnMut(usize) -> bool,
    ) -> bool {
        let reach = reach.min(self.k / 2) as isize;
        for di in -reach..=reach {
            let row = self.wrap(i, di) * self.k;
            for dj in -reach..=reach {
                if f(row + self.wrap(j, dj)) {
                    return true;
                }
            }
        }
        false
    }

    /// (c + d) mod k for a cell index c < k and |d| ≤ k, without the
    /// division of `rem_euclid`.
    #[inline]
    fn wrap(&self, c: usize, d: isize) -> usize {
        let (k, v) = (self.k as isize, c as isize + d);
        (if v < 0 {
            v + k
        } else if v >= k {
            v - k
        } else {
            v
        }) as usize
    }

    /// The points bucketed by cell.
    pub fn lists(&self, points: &[[f64; 2]]) -> CellLists {
        let keys: Vec<usize> = points.iter().map(|&p| self.index(p)).collect();
        let (start, order) = counting_sort(&keys, self.cells());
        CellLists { start, order }
    }
}

/// Point indices bucketed by cell: cell c holds `order[start[c]..start[c + 1]]`,
/// in increasing index order.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CellLists {
    /// Where each cell's indices begin in `order` (k² + 1 entries).
    pub start: Vec<usize>,
    /// The point indices, cell by cell.
    pub order: Vec<u32>,
}

impl CellLists {
    /// The indices of the points in cell c.
    #[inline]
    pub fn cell(&self, c: usize) -> &[u32] {
        &self.order[self.start[c]..self.start[c + 1]]
    }
}

/// Stable counting sort of indices by key < `nkeys`: (start of each key, order).
pub fn counting_sort(keys: &[usize], nkeys: usize) -> (Vec<usize>, Vec<u32>) {
    let mut start = vec![0usize; nkeys + 1];
    for &c in keys {
        start[c + 1] += 1;
    }
    for c in 0..nkeys {
        start[c + 1] += start[c];
    }
    let mut fill = start.clone();
    let mut order = vec![0u32; keys.len()];
    for (i, &c) in keys.iter().enumerate() {
        order[fill[c]] = i as u32;
        fill[c] += 1;
    }
    (start, order)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::domain::torus::torus_delta;

    /// A fixed scatter of points in [0, 1)² (a Kronecker sequence).
    fn points(n: usize) -> Vec<[f64; 2]> {
        (0..n)
            .map(|i| {
                let t = i as f64 + 0.5;
                [(t * 0.754_877_666_2).fract(), (t * 0.569_840_290_9).fract()]
            })
            .collect()
    }

    #[test]
    fn cells_contain_their_points() {
        let g = TorusGrid::new(7);
        for p in points(500)
            .into_iter()
            .chain([[0.0, 0.0], [1.0 - f64::EPSILON / 2.0; 2]])
        {
            let (i, j) = g.cell(p);
            assert!(i < 7 && j < 7);
            // Oracle: the cell's closed square [i/k, (i+1)/k] × [j/k, (j+1)/k].
            assert!(i as f64 / 7.0 <= p[0] && p[0] <= (i + 1) as f64 / 7.0);
            assert!(j as f64 / 7.0 <= p[1] && p[1] <= (j + 1) as f64 / 7.0);
            assert_eq!(g.index(p), i * 7 + j);
        }
    }

    #[test]
    fn lists_hold_every_point_once_in_index_order() {
        let g = TorusGrid::new(5);
        let pts = points(300);
        let lists = g.lists(&pts);
        let mut seen = vec![false; pts.len()];
        for c in 0..g.cells() {
            let cell = lists.cell(c);
            assert!(cell.windows(2).all(|w| w[0] < w[1]));
            for &i in cell {
                assert_eq!(g.index(pts[i as usize]), c);
                assert!(!seen[i as usize]);
                seen[i as usize] = true;
            }
        }
        assert!(seen.iter().all(|&s| s));
    }

    #[test]
    fn near_cells_find_every_pair_within_the_reach() {
        // Oracle: all pairs by brute force with the toroidal distance.
        let (k, r) = (9usize, 0.13);
        let g = TorusGrid::new(k);
        let pts = points(400);
        let lists = g.lists(&pts);
        let reach = (r * k as f64).floor() as usize + 1;
        for (a, &p) in pts.iter().enumerate() {
            let (i, j) = g.cell(p);
            let mut found: Vec<u32> = g
                .near(i, j, reach)
                .flat_map(|c| lists.cell(c).iter().copied())
                .filter(|&b| {
                    let q = pts[b as usize];
                    let (dx, dy) = (torus_delta(p[0], q[0]), torus_delta(p[1], q[1]));
                    b as usize != a && dx * dx + dy * dy < r * r
                })
                .collect();
            found.sort();
            let brute: Vec<u32> = (0..pts.len() as u32)
                .filter(|&b| {
                    let q = pts[b as usize];
                    let (dx, dy) = (torus_delta(p[0], q[0]), torus_delta(p[1], q[1]));
                    b as usize != a && dx * dx + dy * dy < r * r
                })
                .collect();
            assert_eq!(found, brute, "point {a}");
        }
    }

    #[test]
    fn near_lists_the_block_of_cells_modulo_k() {
        // Oracle: the block of offsets reduced by rem_euclid (`offset`), in
        // the documented order; any_near stops at the first cell it accepts.
        for k in 1..=9usize {
            let g = TorusGrid::new(k);
            for (i, j) in [(0, 0), (k - 1, 0), (k / 2, k - 1), (k - 1, k - 1)] {
                for reach in 0..=k + 1 {
                    let r = reach.min(k / 2) as isize;
                    let expect: Vec<usize> = (-r..=r)
                        .flat_map(|di| (-r..=r).map(move |dj| g.offset(i, j, di, dj)))
                        .collect();
                    assert_eq!(
                        g.near(i, j, reach).collect::<Vec<_>>(),
                        expect,
                        "k {k} reach {reach}"
                    );
                    let target = expect[(expect.len() / 2 + 1).min(expect.len() - 1)];
                    let mut seen = Vec::new();
                    assert!(g.any_near(i, j, reach, |c| {
                        seen.push(c);
                        c == target
                    }));
                    let first = expect.iter().position(|&c| c == target).unwrap();
                    assert_eq!(seen, expect[..=first], "k {k} reach {reach}");
                    assert!(!g.any_near(i, j, reach, |c| c >= k * k));
                }
            }
        }
    }

    #[test]
    fn the_half_shell_visits_each_neighbouring_pair_of_cells_once() {
        // Oracle: the 8-neighbourhood, counted over all ordered pairs.
        for k in [3usize, 4, 6] {
            let g = TorusGrid::new(k);
            let mut count = vec![0usize; g.cells() * g.cells()];
            for i in 0..k {
                for j in 0..k {
                    let c = i * k + j;
                    for &(di, dj) in &HALF_SHELL {
                        let nc = g.offset(i, j, di, dj);
                        count[c.min(nc) * g.cells() + c.max(nc)] += 1;
                    }
                }
            }
            for a in 0..g.cells() {
                for b in a + 1..g.cells() {
                    let (ai, aj, bi, bj) = (a / k, a % k, b / k, b % k);
                    let d = |x: usize, y: usize| {
                        let t = x.abs_diff(y);
                        t.min(k - t)
                    };
                    let adjacent = d(ai, bi) <= 1 && d(aj, bj) <= 1;
                    let expect = usize::from(adjacent);
                    assert_eq!(count[a * g.cells() + b], expect, "k = {k}: {a}, {b}");
                }
            }
        }
    }
}
