//! The pairs of step noise's RDF term: a Verlet list over a toroidal cell
//! grid (see [`super`], "Optimization"), and each pair's histogram cell and
//! unit vector.

use crate::domain::grid::{HALF_SHELL, TorusGrid};

/// A pair (i, j) within the cut-off, stored under i: its histogram cell m,
/// the fraction of the way to node m + 1, and the unit vector from x_j to x_i.
#[derive(Clone, Copy, Default)]
pub(super) struct Pair {
    pub(super) j: u32,
    pub(super) m: u32,
    pub(super) frac: f64,
    pub(super) ux: f64,
    pub(super) uy: f64,
}

/// The toroidal difference a − b in [−1/2, 1/2] of coordinates in [0, 1),
/// without branches. Not [`torus_delta`](crate::domain::torus::torus_delta),
/// which takes d = 1/2 to −1/2 (its range is [−1/2, 1/2)) and branches: the
/// pairs' unit vectors would change sign at exactly half a period.
#[inline]
pub(super) fn delta(a: f64, b: f64) -> f64 {
    let d = a - b;
    d - f64::from((d > 0.5) as i32 - (d < -0.5) as i32)
}

/// A Verlet list: every pair closer than the cut-off plus a skin at the last
/// rebuild, so it holds every pair closer than the cut-off until some point
/// has moved by half the skin. Stored by first index (j > i).
pub(super) struct Neighbours {
    pub(super) cut: f64,
    pub(super) skin: f64,
    /// False when all pairs are candidates (small N): no rebuild needed.
    pub(super) verlet: bool,
    pub(super) start: Vec<usize>,
    pub(super) js: Vec<u32>,
    pub(super) reference: Vec<[f64; 2]>,
}

/// The pairs within the cut-off, by first index i: `start[i]..start[i + 1]`.
#[derive(Default)]
pub(super) struct Pairs {
    pub(super) start: Vec<usize>,
    pub(super) list: Vec<Pair>,
}

impl Neighbours {
    pub(super) fn new(pts: &[[f64; 2]], cut: f64, skin: f64) -> Self {
        let mut nb = Neighbours {
            cut,
            skin,
            verlet: cut + skin < 1.0 / 3.0,
            start: Vec::new(),
            js: Vec::new(),
            reference: Vec::new(),
        };
        nb.rebuild(pts);
        nb
    }

    pub(super) fn rebuild(&mut self, pts: &[[f64; 2]]) {
        let n = pts.len();
        self.reference = pts.to_vec();
        self.js.clear();
        self.start.clear();
        if !self.verlet {
            self.start.push(0);
            for i in 0..n {
                self.js.extend(i as u32 + 1..n as u32);
                self.start.push(self.js.len());
            }
            return;
        }
        let reach = self.cut + self.skin;
        let reach2 = reach * reach;
        // Cells of side ≥ reach: the neighbours of a point lie in its 3×3 block.
        let grid = TorusGrid::new((1.0 / reach).floor() as usize);
        let lists = grid.lists(pts);
        let mut found: Vec<(u32, u32)> = Vec::new();
        for cx in 0..grid.k() {
            for cy in 0..grid.k() {
                let own = lists.cell(cx * grid.k() + cy);
                let mut visit = |i: u32, j: u32| {
                    let (a, b) = (pts[i as usize], pts[j as usize]);
                    let (dx, dy) = (delta(a[0], b[0]), delta(a[1], b[1]));
                    if dx * dx + dy * dy < reach2 {
                        found.push((i.min(j), i.max(j)));
                    }
                };
                for (a, &i) in own.iter().enumerate() {
                    for &j in &own[a + 1..] {
                        visit(i, j);
                    }
                }
                for (ox, oy) in HALF_SHELL {
                    for &i in own {
                        for &j in lists.cell(grid.offset(cx, cy, ox, oy)) {
                            visit(i, j);
                        }
                    }
                }
            }
        }
        // By first index, keeping the order found within each.
        self.start = vec![0; n + 1];
        for &(i, _) in &found {
            self.start[i as usize + 1] += 1;
        }
        for i in 0..n {
            self.start[i + 1] += self.start[i];
        }
        let mut fill = self.start.clone();
        self.js = vec![0; found.len()];
        for &(i, j) in &found {
            self.js[fill[i as usize]] = j;
            fill[i as usize] += 1;
        }
    }

    /// The pairs of `pts` closer than the cut-off, in a fixed order.
    pub(super) fn pairs(&mut self, pts: &[[f64; 2]], delta_r: f64, nodes: usize, out: &mut Pairs) {
        if self.verlet {
            let limit = 0.25 * self.skin * self.skin;
            let moved = pts.iter().zip(&self.reference).any(|(p, q)| {
                let (dx, dy) = (delta(p[0], q[0]), delta(p[1], q[1]));
                dx * dx + dy * dy > limit
            });
            if moved {
                self.rebuild(pts);
            }
        }
        // Branch-free compaction: every candidate is written, the kept ones advance.
        out.list.resize(self.js.len(), Pair::default());
        out.start.clear();
        out.start.push(0);
        let cut2 = self.cut * self.cut;
        let inv = 1.0 / delta_r;
        let top = nodes as i32 - 1;
        let mut len = 0;
        for (i, a) in pts.iter().enumerate() {
            for &j in &self.js[self.start[i]..self.start[i + 1]] {
                let b = pts[j as usize];
                let ux = delta(a[0], b[0]);
                let uy = delta(a[1], b[1]);
                let d2 = ux * ux + uy * uy;
                let d = d2.sqrt();
                let x = d * inv;
                // x < nodes < 2^31 for the kept pairs; i32 conversions are cheap.
                let m = (x as i32).min(top);
                out.list[len] = Pair {
                    j,
                    m: m as u32,
                    frac: x - f64::from(m),
                    ux: ux / d,
                    uy: uy / d,
                };
                len += ((d2 < cut2) & (d2 > 0.0)) as usize;
            }
            out.start.push(len);
        }
        out.list.truncate(len);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::domain::torus::wrap;
    use crate::rng::{stream, uniform};
    use crate::sampler::torus::step::rdf::Rdf;
    use crate::sampler::torus::step::{DEFAULT_ALPHA, TUNING, white};
    use std::f64::consts::PI;

    #[test]
    fn verlet_pairs_are_all_pairs_within_the_cut_off() {
        let n = 512;
        let pts = white(n, 4);
        let rdf = Rdf::new(DEFAULT_ALPHA, n, &TUNING);
        let s = 1.0 / (n as f64).sqrt();
        let mut nb = Neighbours::new(&pts, rdf.pair_cutoff, TUNING.skin * s);
        // Move every point by less than half the skin: no rebuild, same pairs.
        let mut rng = stream(5, "step-unit-move", 0, 0);
        let moved: Vec<[f64; 2]> = pts
            .iter()
            .map(|p| {
                let a = 2.0 * PI * uniform(&mut rng);
                let r = 0.2 * s * uniform(&mut rng);
                [wrap(p[0] + r * a.cos()), wrap(p[1] + r * a.sin())]
            })
            .collect();
        let mut pairs = Pairs::default();
        nb.pairs(&moved, rdf.delta, rdf.nodes, &mut pairs);
        let mut found: Vec<(usize, usize)> = (0..n)
            .flat_map(|i| {
                pairs.list[pairs.start[i]..pairs.start[i + 1]]
                    .iter()
                    .map(move |p| (i, p.j as usize))
            })
            .collect();
        found.sort();
        let cut = rdf.pair_cutoff;
        let mut brute = Vec::new();
        for i in 0..n {
            for j in i + 1..n {
                let dx = crate::domain::torus::torus_delta(moved[i][0], moved[j][0]);
                let dy = crate::domain::torus::torus_delta(moved[i][1], moved[j][1]);
                if dx * dx + dy * dy < cut * cut {
                    brute.push((i, j));
                }
            }
        }
        assert_eq!(found, brute);
    }
}
