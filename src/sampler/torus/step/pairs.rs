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
        out.list.resize(self.js.len(), Pair::default());
        out.start.clear();
        out.start.push(0);
        let bins = Binning {
            cut2: self.cut * self.cut,
            inv: 1.0 / delta_r,
            // 0 ≤ x ≤ inv/√2 < 2^31: the node m = ⌊x⌋ (capped at the
            // last) is an exact integer in an f64.
            top: (nodes - 1) as f64,
        };
        let mut len = 0;
        for (i, &a) in pts.iter().enumerate() {
            let js = &self.js[self.start[i]..self.start[i + 1]];
            for js in js.chunks(CHUNK) {
                len = candidates(Chunk { a, js, pts, bins }, &mut out.list, len);
            }
            out.start.push(len);
        }
        out.list.truncate(len);
    }
}

/// Candidates per pass of [`candidates_any`]: a Verlet list holds about 50
/// per point at the default α.
const CHUNK: usize = 64;

/// What a pair's fields need: the squared cut-off, 1/Δ and the last node.
#[derive(Clone, Copy)]
struct Binning {
    cut2: f64,
    inv: f64,
    top: f64,
}

/// The candidates (a, pts\[j\]) for j in `js`, at most [`CHUNK`] of them.
#[derive(Clone, Copy)]
struct Chunk<'a> {
    a: [f64; 2],
    js: &'a [u32],
    pts: &'a [[f64; 2]],
    bins: Binning,
}

/// The pairs of a [`Chunk`] that lie within the cut-off, written to `list` from `len` on; returns the new length. Three
/// passes: gather the offsets, compute every candidate's fields in a loop
/// the compiler vectorizes (square roots and divisions, four at a time with
/// AVX), then a branch-free compaction (every candidate is written, the
/// kept ones advance). Each field is the one IEEE operation it was in a
/// single scalar loop, so the pairs are the same bits on any CPU.
#[inline(always)]
fn candidates_any(chunk: Chunk<'_>, list: &mut [Pair], mut len: usize) -> usize {
    let Chunk { a, js, pts, bins } = chunk;
    let n = js.len().min(CHUNK);
    let (mut ux, mut uy) = ([0.0f64; CHUNK], [0.0f64; CHUNK]);
    for t in 0..n {
        [ux[t], uy[t]] = pts[js[t] as usize];
    }
    let Binning { cut2, inv, top } = bins;
    let (mut m, mut frac, mut keep) = ([0.0f64; CHUNK], [0.0f64; CHUNK], [false; CHUNK]);
    for t in 0..CHUNK {
        ux[t] = delta(a[0], ux[t]);
        uy[t] = delta(a[1], uy[t]);
        let d2 = ux[t] * ux[t] + uy[t] * uy[t];
        let d = d2.sqrt();
        let x = d * inv;
        m[t] = x.trunc().min(top);
        frac[t] = x - m[t];
        ux[t] /= d;
        uy[t] /= d;
        keep[t] = (d2 < cut2) & (d2 > 0.0);
    }
    for t in 0..n {
        list[len] = Pair {
            j: js[t],
            m: m[t] as u32,
            frac: frac[t],
            ux: ux[t],
            uy: uy[t],
        };
        len += keep[t] as usize;
    }
    len
}

/// [`candidates_any`] compiled with AVX enabled: the same operations (no
/// FMA contraction), so the same bits.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
unsafe fn candidates_avx(chunk: Chunk<'_>, list: &mut [Pair], len: usize) -> usize {
    candidates_any(chunk, list, len)
}

/// [`candidates_any`] on the widest vector unit the CPU has.
fn candidates(chunk: Chunk<'_>, list: &mut [Pair], len: usize) -> usize {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx") {
        // SAFETY: the CPU supports AVX (checked just above), the only
        // requirement of `candidates_avx`.
        return unsafe { candidates_avx(chunk, list, len) };
    }
    candidates_any(chunk, list, len)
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

    #[test]
    fn pair_fields_are_the_bits_of_one_scalar_pass() {
        // Oracle: each pair's fields computed alone, one IEEE operation at a
        // time, as the scalar loop before the chunked kernel did. N = 64:
        // all pairs are candidates (no Verlet list), 63 of them under the
        // first point, so chunks end inside lists; coincident points are
        // dropped.
        let n = 64;
        let mut pts = white(n, 9);
        pts[7] = pts[3];
        let rdf = Rdf::new(DEFAULT_ALPHA, n, &TUNING);
        let mut nb = Neighbours::new(&pts, rdf.pair_cutoff, 0.0);
        let mut pairs = Pairs::default();
        nb.pairs(&pts, rdf.delta, rdf.nodes, &mut pairs);
        let (cut2, inv) = (rdf.pair_cutoff * rdf.pair_cutoff, 1.0 / rdf.delta);
        let mut kept = 0;
        for i in 0..n {
            let mine = &pairs.list[pairs.start[i]..pairs.start[i + 1]];
            let mut expect = Vec::new();
            for j in i + 1..n {
                let (ux, uy) = (delta(pts[i][0], pts[j][0]), delta(pts[i][1], pts[j][1]));
                let d2 = ux * ux + uy * uy;
                if d2 < cut2 && d2 > 0.0 {
                    let d = d2.sqrt();
                    let x = d * inv;
                    let m = (x as i32).min(rdf.nodes as i32 - 1);
                    let frac = x - f64::from(m);
                    expect.push((
                        j as u32,
                        m as u32,
                        frac.to_bits(),
                        (ux / d).to_bits(),
                        (uy / d).to_bits(),
                    ));
                }
            }
            let got: Vec<_> = mine
                .iter()
                .map(|p| (p.j, p.m, p.frac.to_bits(), p.ux.to_bits(), p.uy.to_bits()))
                .collect();
            assert_eq!(got, expect, "pairs of point {i}");
            kept += got.len();
        }
        assert!(kept > 200, "{kept} pairs: too few to test");
    }
}
