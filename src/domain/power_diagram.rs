//! Periodic power diagrams on T² by half-plane clipping: the geometry under
//! the capacity-constrained (BNOT) and farthest-point (FPO) samplers.
//!
//! The power cell of site i with weight w_i is
//! V_i = {x : |x − x_i|² − w_i ≤ |x − x_j|² − w_j for every site j}
//! (Aurenhammer 1987; de Goes et al. 2012, §3). With all weights equal it is
//! the Voronoi cell. On the torus, every periodic image x_j + z (z ∈ Z²) is a
//! site. Each cell is computed on its own, exactly: start from the unit
//! square centred at x_i (the bisectors with x_i's own images x_i ± e_k) and
//! clip it by the half-plane of every site image j that can reach it,
//! x·d ≤ (|d|² + w_i − w_j)/2 with d = x_j + z − x_i (x relative to x_i).
//! A site at distance |d| cannot cut a cell whose vertices lie within R of
//! x_i once |d| ≥ R + √(R² + w_max − w_i) (the security radius of Lévy &
//! Bonneel's Voronoi-by-clipping, extended to weights), so the search walks
//! rings of a bucket grid outward and stops there. This is the cell-by-cell
//! construction Geogram uses for semi-discrete optimal transport; it needs no
//! global triangulation, so periodicity costs nothing but the image offsets,
//! and cells are independent, so they can be computed in parallel with
//! results independent of the thread count.

use rayon::prelude::*;

/// A label for an edge of a cell that lies on the bisector with one of the
/// site's own periodic images (it carries no coupling to another site).
pub const SELF_EDGE: u32 = u32::MAX;

/// One edge of a power cell, shared with the site `neighbor`'s image at offset `d`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Edge {
    /// The neighbour's index, or [`SELF_EDGE`].
    pub neighbor: u32,
    /// The edge's length.
    pub length: f64,
    /// The distance |x_j + z − x_i| to that neighbour image.
    pub distance: f64,
}

/// The site image that cut an edge: its index ([`SELF_EDGE`] for the
/// site's own images and the initial square) and offset d = x_j + z − x_i.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Source {
    /// The site's index, or [`SELF_EDGE`].
    pub site: u32,
    /// The image's offset from the cell's site.
    pub offset: [f64; 2],
}

const SQUARE: Source = Source {
    site: SELF_EDGE,
    offset: [0.0, 0.0],
};

/// A power cell: its polygon (relative to its site), area, centroid and edges.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Cell {
    /// The vertices, counter-clockwise, relative to the site (not wrapped).
    pub vertices: Vec<[f64; 2]>,
    /// What made the edge from vertex k to vertex k + 1: the site image
    /// whose bisector it lies on.
    pub labels: Vec<Source>,
    /// The area |V_i|; 0 for an empty cell.
    pub area: f64,
    /// The centroid relative to the site (0 for an empty cell).
    pub centroid: [f64; 2],
}

impl Cell {
    /// The edges shared with other sites (edges on bisectors with the site's
    /// own images carry no coupling and are left out); `i` is the cell's site.
    pub fn edges(&self, i: usize) -> Vec<Edge> {
        let m = self.vertices.len();
        let mut out = Vec::with_capacity(m);
        for k in 0..m {
            let Source { site, offset } = self.labels[k];
            if site == SELF_EDGE || site as usize == i {
                continue;
            }
            let a = self.vertices[k];
            let b = self.vertices[(k + 1) % m];
            let length = (b[0] - a[0]).hypot(b[1] - a[1]);
            if length > 0.0 {
                out.push(Edge {
                    neighbor: site,
                    length,
                    distance: offset[0].hypot(offset[1]),
                });
            }
        }
        out
    }

    /// The largest distance from the site to a vertex (0 for an empty cell).
    pub fn radius(&self) -> f64 {
        self.vertices
            .iter()
            .map(|v| v[0] * v[0] + v[1] * v[1])
            .fold(0.0, f64::max)
            .sqrt()
    }
}

/// A bucket grid of k × k cells over the torus, for neighbour searches.
#[derive(Debug, Clone)]
pub struct SiteGrid {
    k: usize,
    buckets: Vec<Vec<u32>>,
}

impl SiteGrid {
    /// A grid for `sites`, with about two sites per bucket.
    pub fn new(sites: &[[f64; 2]]) -> Self {
        let k = ((sites.len() as f64 / 2.0).sqrt().floor() as usize).clamp(1, 4096);
        let mut g = SiteGrid {
            k,
            buckets: vec![Vec::new(); k * k],
        };
        for (i, &p) in sites.iter().enumerate() {
            g.insert(i, p);
        }
        g
    }

    fn bucket(&self, p: [f64; 2]) -> (usize, usize) {
        let f = |x: f64| ((x * self.k as f64) as usize).min(self.k - 1);
        (f(p[0]), f(p[1]))
    }

    /// Adds site i at p.
    pub fn insert(&mut self, i: usize, p: [f64; 2]) {
        let (a, b) = self.bucket(p);
        self.buckets[a * self.k + b].push(i as u32);
    }

    /// Removes site i, which was inserted at p.
    pub fn remove(&mut self, i: usize, p: [f64; 2]) {
        let (a, b) = self.bucket(p);
        let v = &mut self.buckets[a * self.k + b];
        if let Some(pos) = v.iter().position(|&s| s as usize == i) {
            v.swap_remove(pos);
        }
    }
}

/// Clips a convex polygon (vertices with edge labels) by a·x ≤ b; the new
/// edge along the line gets `label`. Returns true when the polygon changed.
fn clip(
    poly: &mut Vec<([f64; 2], Source)>,
    scratch: &mut Vec<([f64; 2], Source)>,
    a: [f64; 2],
    b: f64,
    label: Source,
) -> bool {
    let m = poly.len();
    if m == 0 {
        return false;
    }
    let side = |v: [f64; 2]| a[0] * v[0] + a[1] * v[1] - b;
    if poly.iter().all(|&(v, _)| side(v) <= 0.0) {
        return false;
    }
    scratch.clear();
    for k in 0..m {
        let (p, lp) = poly[k];
        let (q, _) = poly[(k + 1) % m];
        let (sp, sq) = (side(p), side(q));
        if sp <= 0.0 {
            scratch.push((p, lp));
        }
        if (sp <= 0.0) != (sq <= 0.0) {
            let t = sp / (sp - sq);
            let x = [p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])];
            // Leaving the half-plane: the next edge runs along the clip line.
            // Entering: it continues the edge from p to q.
            scratch.push((x, if sp <= 0.0 { label } else { lp }));
        }
    }
    std::mem::swap(poly, scratch);
    true
}

/// Reusable buffers for [`power_cell_with`]: the polygon, its clipped copy
/// and the candidate sites (each cell would otherwise allocate all three).
#[derive(Debug, Default)]
pub struct Scratch {
    poly: Vec<([f64; 2], Source)>,
    clipped: Vec<([f64; 2], Source)>,
    candidates: Vec<(f64, usize, [f64; 2])>,
}

/// The power cell of site `i` among `sites` (in [0, 1)²) with `weights`
/// (`None`: all equal, the Voronoi cell); `w_max` bounds the weights.
pub fn power_cell(
    i: usize,
    sites: &[[f64; 2]],
    weights: Option<&[f64]>,
    w_max: f64,
    grid: &SiteGrid,
) -> Cell {
    let mut cell = Cell::default();
    power_cell_with(
        &mut Scratch::default(),
        i,
        sites,
        weights,
        w_max,
        grid,
        &mut cell,
    );
    cell
}

/// [`power_cell`] with reused buffers, written over `out` (whose vectors
/// are reused too: FPO recomputes a dozen cells per move).
pub fn power_cell_with(
    buffers: &mut Scratch,
    i: usize,
    sites: &[[f64; 2]],
    weights: Option<&[f64]>,
    w_max: f64,
    grid: &SiteGrid,
    out: &mut Cell,
) {
    let xi = sites[i];
    let wi = weights.map_or(0.0, |w| w[i]);
    let dw = weights.map_or(0.0, |_| w_max - wi).max(0.0);
    let Scratch {
        poly,
        clipped: scratch,
        candidates,
    } = buffers;
    poly.clear();
    poly.extend([
        ([-0.5, -0.5], SQUARE),
        ([0.5, -0.5], SQUARE),
        ([0.5, 0.5], SQUARE),
        ([-0.5, 0.5], SQUARE),
    ]);
    let k = grid.k as isize;
    let h = 1.0 / grid.k as f64;
    let (ci, cj) = grid.bucket(xi);
    let mut radius2 = 0.5f64;
    // Ring t lies outside the (2t − 1)² block of buckets about x_i's bucket,
    // so its sites are at least (t − 1)h + (x_i's distance to its bucket's
    // boundary) away.
    let (fx, fy) = (xi[0] - ci as f64 * h, xi[1] - cj as f64 * h);
    let inset = fx.min(h - fx).min(fy).min(h - fy).max(0.0);
    let max_ring = 3 * grid.k as isize + 2;
    // The images of the sites in ring t, with their offsets d from x_i.
    let ring = |t: isize, out: &mut Vec<(f64, usize, [f64; 2])>| {
        for da in -t..=t {
            for db in -t..=t {
                if da.abs() != t && db.abs() != t {
                    continue;
                }
                let (za, a) = periods(ci as isize + da, k);
                let (zb, b) = periods(cj as isize + db, k);
                let (za, zb) = (za as f64, zb as f64);
                let bucket = &grid.buckets[(a * k + b) as usize];
                for &j in bucket {
                    let j = j as usize;
                    if j == i && da == 0 && db == 0 {
                        continue;
                    }
                    let d = [sites[j][0] + za - xi[0], sites[j][1] + zb - xi[1]];
                    out.push((d[0] * d[0] + d[1] * d[1], j, d));
                }
            }
        }
    };
    candidates.clear();
    // Rings 0 and 1 together, then ring by ring while a ring can still cut.
    ring(0, candidates);
    ring(1, candidates);
    let mut t = 1;
    loop {
        for &(d2, j, d) in candidates.iter() {
            if poly.is_empty() {
                break;
            }
            let wj = weights.map_or(0.0, |w| w[j]);
            // Site j's half-plane x·d ≤ (|d|² + w_i − w_j)/2 cuts a polygon
            // within radius R of x_i only if R|d| exceeds its right side.
            let rhs = 0.5 * (d2 + wi - wj);
            if d2 == 0.0 || rhs > 0.0 && rhs * rhs >= radius2 * d2 {
                continue;
            }
            let label = Source {
                site: if j == i { SELF_EDGE } else { j as u32 },
                offset: d,
            };
            if clip(poly, scratch, d, rhs, label) {
                radius2 = poly
                    .iter()
                    .map(|(v, _)| v[0] * v[0] + v[1] * v[1])
                    .fold(0.0, f64::max);
            }
        }
        t += 1;
        let reach = radius2.sqrt() + (radius2 + dw).sqrt();
        if poly.is_empty() || t > max_ring || (t - 1) as f64 * h + inset >= reach {
            break;
        }
        candidates.clear();
        ring(t, candidates);
    }
    finish(poly, out)
}

/// (a div k, a mod k), Euclidean: the period and the bucket of index a.
/// Rings reach one period past either side for all but the widest cells,
/// which are answered without a division.
#[inline]
fn periods(a: isize, k: isize) -> (isize, isize) {
    if (0..k).contains(&a) {
        (0, a)
    } else if (-k..0).contains(&a) {
        (-1, a + k)
    } else if (k..2 * k).contains(&a) {
        (1, a - k)
    } else {
        (a.div_euclid(k), a.rem_euclid(k))
    }
}

/// The cell of polygon `poly` into `out`: area and centroid by the
/// shoelace formula.
fn finish(poly: &[([f64; 2], Source)], out: &mut Cell) {
    let m = poly.len();
    let (mut a2, mut cx, mut cy) = (0.0, 0.0, 0.0);
    for k in 0..m {
        let p = poly[k].0;
        let q = poly[(k + 1) % m].0;
        let cross = p[0] * q[1] - q[0] * p[1];
        a2 += cross;
        cx += (p[0] + q[0]) * cross;
        cy += (p[1] + q[1]) * cross;
    }
    let area = 0.5 * a2;
    out.vertices.clear();
    out.labels.clear();
    if m < 3 || area <= 0.0 {
        (out.area, out.centroid) = (0.0, [0.0, 0.0]);
        return;
    }
    out.vertices.extend(poly.iter().map(|p| p.0));
    out.labels.extend(poly.iter().map(|p| p.1));
    out.area = area;
    out.centroid = [cx / (3.0 * a2), cy / (3.0 * a2)];
}

/// Every power cell, in site order (computed in parallel; each cell depends
/// only on the sites and weights, so the result does not depend on threads).
pub fn power_diagram(sites: &[[f64; 2]], weights: Option<&[f64]>) -> Vec<Cell> {
    let grid = SiteGrid::new(sites);
    let w_max = weights.map_or(0.0, |w| w.iter().copied().fold(f64::NEG_INFINITY, f64::max));
    (0..sites.len())
        .into_par_iter()
        .map_init(Scratch::default, |b, i| {
            let mut cell = Cell::default();
            power_cell_with(b, i, sites, weights, w_max, &grid, &mut cell);
            cell
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::{stream, uniform};

    fn random_sites(n: usize, seed: u64) -> Vec<[f64; 2]> {
        let mut r = stream(seed, "pd-test", n as u64, 0);
        (0..n).map(|_| [uniform(&mut r), uniform(&mut r)]).collect()
    }

    #[test]
    fn periods_are_euclidean_division() {
        // Oracle: std's div_euclid and rem_euclid, over five periods.
        for k in 1..=7isize {
            for a in -3 * k..3 * k {
                assert_eq!(
                    periods(a, k),
                    (a.div_euclid(k), a.rem_euclid(k)),
                    "{a} / {k}"
                );
            }
        }
    }

    #[test]
    fn cells_tile_the_torus() {
        // The cells partition T²: their areas sum to 1, for Voronoi and for
        // random small weights, at N where images matter (1, 2, 3) and not.
        for n in [1usize, 2, 3, 10, 500] {
            let sites = random_sites(n, 7);
            let mut r = stream(8, "pd-w", n as u64, 0);
            let w: Vec<f64> = (0..n).map(|_| 0.2 * uniform(&mut r) / n as f64).collect();
            for weights in [None, Some(&w[..])] {
                let cells = power_diagram(&sites, weights);
                let total: f64 = cells.iter().map(|c| c.area).sum();
                assert!((total - 1.0).abs() < 1e-12, "N = {n}: total area {total}");
            }
        }
    }

    #[test]
    fn voronoi_cell_of_a_square_lattice_is_its_square() {
        // An 8 × 8 lattice: every Voronoi cell is the 1/8 square about its
        // site, with four edges of length 1/8 to neighbours at distance 1/8.
        let sites: Vec<[f64; 2]> = (0..64)
            .map(|c| [((c / 8) as f64 + 0.5) / 8.0, ((c % 8) as f64 + 0.3) / 8.0])
            .collect();
        let cells = power_diagram(&sites, None);
        for (i, c) in cells.iter().enumerate() {
            assert!((c.area - 1.0 / 64.0).abs() < 1e-15);
            assert!(c.centroid[0].abs() < 1e-15 && c.centroid[1].abs() < 1e-15);
            let e = c.edges(i);
            let total: f64 = e.iter().map(|e| e.length).sum();
            assert!((total - 0.5).abs() < 1e-14, "perimeter {total}");
            // Diagonal neighbours touch at a corner: edges of roundoff length.
            assert!(
                e.iter()
                    .all(|e| (e.distance - 0.125).abs() < 1e-14 || e.length < 1e-15)
            );
        }
    }

    #[test]
    fn power_cells_match_brute_force_membership() {
        // Independent oracle: a point x belongs to cell i when i minimizes
        // |x − x_j − z|² − w_j over all sites and images z ∈ {−1, 0, 1}².
        // Cell areas from clipping agree with a 400² midpoint-rule count
        // within the count's resolution (≤ perimeter·h per cell).
        let n = 40;
        let sites = random_sites(n, 11);
        let mut r = stream(12, "pd-w", n as u64, 0);
        let w: Vec<f64> = (0..n).map(|_| 0.5 * uniform(&mut r) / n as f64).collect();
        let cells = power_diagram(&sites, Some(&w));
        let m = 400;
        let mut count = vec![0usize; n];
        for a in 0..m {
            for b in 0..m {
                let x = [(a as f64 + 0.5) / m as f64, (b as f64 + 0.5) / m as f64];
                let mut best = (f64::INFINITY, 0);
                for (j, s) in sites.iter().enumerate() {
                    for zx in -1..=1 {
                        for zy in -1..=1 {
                            let dx = x[0] - s[0] - zx as f64;
                            let dy = x[1] - s[1] - zy as f64;
                            let p = dx * dx + dy * dy - w[j];
                            if p < best.0 {
                                best = (p, j);
                            }
                        }
                    }
                }
                count[best.1] += 1;
            }
        }
        for i in 0..n {
            let est = count[i] as f64 / (m * m) as f64;
            let per: f64 = {
                let v = &cells[i].vertices;
                (0..v.len())
                    .map(|k| {
                        let (p, q) = (v[k], v[(k + 1) % v.len()]);
                        (q[0] - p[0]).hypot(q[1] - p[1])
                    })
                    .sum()
            };
            let tol = per / m as f64;
            assert!(
                (est - cells[i].area).abs() <= tol,
                "cell {i}: clipped {} vs counted {est} (tol {tol})",
                cells[i].area
            );
        }
    }

    #[test]
    fn edges_are_shared_symmetrically() {
        // Cell i's edge to j has the length of cell j's edge to i (the
        // Laplacian of BNOT's Newton step is symmetric).
        let n = 200;
        let sites = random_sites(n, 13);
        let cells = power_diagram(&sites, None);
        let edges: Vec<Vec<Edge>> = (0..n).map(|i| cells[i].edges(i)).collect();
        for i in 0..n {
            for e in &edges[i] {
                let j = e.neighbor as usize;
                let back: f64 = edges[j]
                    .iter()
                    .filter(|f| f.neighbor as usize == i)
                    .map(|f| f.length)
                    .sum();
                let fwd: f64 = edges[i]
                    .iter()
                    .filter(|f| f.neighbor as usize == j)
                    .map(|f| f.length)
                    .sum();
                assert!((back - fwd).abs() < 1e-12, "{i}-{j}: {fwd} vs {back}");
            }
        }
    }
}
