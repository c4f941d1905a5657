//! Step blue noise on T²: point sets whose mean power spectrum is the step
//! profile of §7 (E–31), P(ν) = 0 for |ν| < ν0 = α√N and 1 above (ν in cycles
//! per unit side, the integer frequencies of the periodogram), after Heck,
//! Schlömer & Deussen, "Blue noise sampling with controlled aliasing", ACM
//! TOG 32(3), 2013: the "step noise" of Pilleboue et al.'s Fig. 4(m), whose
//! caption fits it with γ = 1 and α = 1/√π.
//!
//! # Target
//!
//! The radial spectrum and the radial distribution function (RDF) g are a
//! Hankel pair: P(ν) = 1 + 2πN ∫ (g(r) − 1) J0(2πνr) r dr and
//! g(r) = 1 + (2π/N) ∫ (P(ν) − 1) J0(2πνr) ν dν (Heck et al.). For the step,
//! ∫_0^{ν0} J0(2πνr) ν dν = ν0 J1(2πν0 r)/(2πr) gives [`target_rdf`]:
//! g(r) = 1 − (ν0/(N r)) J1(k0 r), k0 = 2πν0, with g(0) = 1 − πα². An RDF
//! is never negative, so the step is realizable only for α ≤ 1/√π
//! ([`ALPHA_MAX`]; Heck et al.'s largest step ν_max = √(N/π), an effective
//! Nyquist frequency of √(N/4π)). The default α is that maximum: it is
//! Heck et al.'s choice (their code's `--crit 0.606`, in units of 1/r_max =
//! √(√3N/2), r_max the spacing of the hexagonal packing of N points, is
//! α = 0.606·(√3/2)^{1/2} = 0.5639: 1/√π = 0.5642 to three digits) and the α
//! of Pilleboue et al.'s Fig. 4(m).
//!
//! # Energy
//!
//! With mean spacing s = 1/√N, E = E_g + E_S:
//!
//! - E_g = ∫_0^R (ĝ(r) − ḡ(r))² dr/s, the squared mismatch of the smoothed
//!   RDF estimate ĝ(r) = Σ_{i<j} K(r − d_ij)/(πN(N − 1) r) (d_ij toroidal,
//!   K Gaussian of σ = s/16 cut at 4σ) and the equally smoothed target
//!   ḡ = E\[ĝ\] under g. Pair distances are deposited linearly on nodes Δ = σ/8
//!   apart and the histogram is convolved with K, so E_g is piecewise smooth
//!   and its gradient, through ∂E_g/∂h_m, exact. Heck et al. weight r
//!   uniformly too, over [0, 0.49], and smooth a histogram of N bins on
//!   [0, 1/2] with a Gaussian of 8 bins, σ = 4/N: that is s/16 at their
//!   default N = 4096, which we keep at every N (in spacings) so the pattern
//!   does not change with N. They do not smooth the target.
//! - The cut-off R is the first zero of J0(k0 r) beyond 5 mean spacings and
//!   at or beyond the 6th zero j_{0,6}/k0 (R = 5.10 s at the default α),
//!   capped at 0.49 less the kernel's reach (the RDF of the minimum image
//!   ends at 1/2). At a zero of J0 the truncated target holds all of the
//!   step's neighbour deficit, 2πN ∫_0^R (g − 1) r dr = −1 + J0(k0 R) = −1,
//!   so the pairs beyond R can be uncorrelated; between zeros a ring of
//!   missing or extra pairs forms at R and shows as spectral ripples of period
//!   1/R (up to ±0.4 after long runs with R at 5 and 8 spacings). Six oscillations keep
//!   the blur of the step by the cut-off, about 0.61/R below ν0 (the first
//!   zero of the disk's transform), at 0.21ν0.
//! - E_S = λ · (mean of P(ω) over 0 < |ω| ≤ ν_L), λ = 1,
//!   ν_L = min(max(0.1√N, 1), 12); where the torus is too small for the 6th
//!   zero (small α√N) raised to ν0 − 0.61/R, the band the cut-off blurs; never
//!   above ν0 − 1/2. A long-wavelength density mode barely changes a
//!   short-range RDF, so the lowest rings converge slowly under E_g alone (at
//!   N = 4096, ring 1 still held P = 0.08 after 1000 iterations). Heck et
//!   al.'s all-pairs RDF sees them; this term, O(N·ν_L²) per evaluation, is
//!   our substitute. ∂|S(ω)|²/∂x_i = 4πω Im(conj S(ω) e^{−2πiω·x_i}).
//!
//! # Optimization
//!
//! The start is white noise from the stream (2N uniform variates: x, y of
//! each point), as in Heck et al. E is minimized by L-BFGS ([`crate::optim`];
//! memory 8; Nocedal & Wright, *Numerical Optimization*, Alg. 7.4) with a backtracking
//! Armijo line search (c1 = 10⁻⁴, halving), the step capped so that no point
//! moves more than s/2 per iteration; the first step, and the step after a
//! failed line search, is steepest descent. Heck et al. move the points along
//! a heuristic force F(r) ∝ r⁻² ∫_0^r (ĝ − g) dr' by a trust step
//! T/(√N max|F|), T going from 1 down to 10⁻³ by factors 0.9 after 5
//! iterations without improvement; that schedule, tried here first (with the
//! exact gradient), took 8 000–18 000 iterations at N = 256 and 1024.
//!
//! Pairs come from a Verlet list (cut-off plus a skin of s/2, found with a
//! cell grid, rebuilt once a point has moved s/4), so an evaluation costs
//! O(N(R/s)²) for E_g; the points are kept in a spatial order inside and
//! returned in the order of their draws. All sums run in a fixed order on
//! one thread: a realization is a function of its stream alone.
//!
//! # Termination
//!
//! Converged when E fell by less than 10% over the last 25 iterations, or
//! when no decrease exists even along −∇E. At the default α that is about
//! 150 iterations at N = 256 (0.08 s), 200 at N = 1024 (0.25 s) and 350 at
//! N = 4096 (2 s), release build, one core. If the budget (key `iterations`,
//! default [`DEFAULT_ITERATIONS`]) runs out first, the sampler fails with an
//! error that names the key and says what was reached; it never returns
//! another N. The budget cannot change a realization that converges, so it
//! is part of the spec but not of the stream tag. N = 1 is its white-noise
//! point.
//!
//! # Result
//!
//! Mean periodograms at N = 1024 over 8 realizations (tests/step.rs): at
//! most 0.002 in the radial bins up to 0.8ν0, rising to 0.07 in the last bin
//! below ν0 (the blur), an overshoot to 1.3 just above ν0, then 1 ± 0.15
//! from 1.2ν0 to 2ν0.

use crate::domain::PointSet;
use crate::domain::grid::{HALF_SHELL, TorusGrid};
use crate::domain::torus::wrap;
use crate::error::{Error, Result};
use crate::optim::{self, Armijo, Options, Status, Stop, minimize};
use crate::rng::{Stream, uniform};
use crate::sampler::cache::shared;
use crate::sampler::{TorusSampler, check_positive};
use crate::special::bessel::{j0_zero, j1};
use crate::special::quadrature::gauss_legendre;
use crate::spectrum::periodogram::phases;
use crate::theory::Profile;
use std::f64::consts::PI;

/// The generator's version in the realization caches: change it whenever
/// a change of the algorithm changes the points it makes.
const VERSION: &str = "step-1";

/// α = 1/√π, the largest realizable step: g(0) = 1 − πα² = 0.
pub const ALPHA_MAX: f64 = std::f64::consts::FRAC_2_SQRT_PI / 2.0;
/// The default α.
pub const DEFAULT_ALPHA: f64 = ALPHA_MAX;
/// The default iteration budget.
pub const DEFAULT_ITERATIONS: usize = 3000;
/// The largest budget the key `iterations` accepts.
pub const MAX_ITERATIONS: usize = 10_000_000;

/// The constants of the optimization (see the module documentation).
#[derive(Debug, Clone, Copy)]
struct Tuning {
    /// Kernel standard deviation σ, in mean spacings 1/√N.
    sigma: f64,
    /// Histogram nodes per σ.
    nodes_per_sigma: usize,
    /// The kernel is cut at this many σ.
    kernel_sigmas: f64,
    /// The least cut-off R of the RDF match, in mean spacings.
    min_cutoff: f64,
    /// Verlet skin, in mean spacings.
    skin: f64,
    /// Frequencies 0 < |ω| ≤ max(1, low·√N) enter the spectral term.
    low: f64,
    /// Weight λ of the spectral term (the mean of P over its frequencies).
    lambda: f64,
    /// L-BFGS memory.
    memory: usize,
    /// Largest move of a point in one iteration, in mean spacings.
    max_move: f64,
    /// Converged when E fell by less than `tol`·E over `window` iterations.
    tol: f64,
    /// See `tol`.
    window: usize,
}

/// The constants used by [`Step`].
const TUNING: Tuning = Tuning {
    sigma: 1.0 / 16.0,
    nodes_per_sigma: 8,
    kernel_sigmas: 4.0,
    min_cutoff: 5.0,
    skin: 0.5,
    low: 0.1,
    lambda: 1.0,
    memory: 8,
    max_move: 0.5,
    tol: 0.1,
    window: 25,
};

/// Step blue noise with band width α, in d = 2.
#[derive(Debug, Clone, Copy)]
pub struct Step {
    /// The width of the energy-free band in units of √N: P(ν) = 0 for |ν| < α√N.
    pub alpha: f64,
    /// The iteration budget.
    pub iterations: usize,
}

impl Default for Step {
    fn default() -> Self {
        Step {
            alpha: DEFAULT_ALPHA,
            iterations: DEFAULT_ITERATIONS,
        }
    }
}

/// The target RDF of the step spectrum (E–31 with γ = 1) at N points:
/// g(r) = 1 − (ν0/(N r)) J1(2πν0 r), ν0 = α√N; g(0) = 1 − πα².
pub fn target_rdf(alpha: f64, n: usize, r: f64) -> f64 {
    let nu0 = alpha * (n as f64).sqrt();
    let x = 2.0 * PI * nu0 * r;
    if x < 1e-6 {
        // J1(x)/x = 1/2 − x²/16 + …
        1.0 - PI * nu0 * nu0 / n as f64 * (1.0 - x * x / 8.0)
    } else {
        1.0 - nu0 / (n as f64 * r) * j1(x)
    }
}

/// What one optimization did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Report {
    /// L-BFGS iterations run.
    pub iterations: usize,
    /// Energy evaluations (line-search trials included).
    pub evaluations: usize,
    /// The energy E of the white-noise start.
    pub initial_energy: f64,
    /// The energy E of the returned set.
    pub final_energy: f64,
    /// Its RDF part E_g.
    pub final_rdf_energy: f64,
    /// The cut-off R of the RDF match, in mean spacings.
    pub cutoff: f64,
}

/// The smoothed-RDF mismatch E_g at one N, discretized.
struct Rdf {
    n: usize,
    /// Histogram node spacing Δ; nodes t_m = mΔ, m = 0..=nodes.
    delta: f64,
    nodes: usize,
    /// Evaluation points r_k = (k + 1/2)Δ, k < evals.
    evals: usize,
    /// K((j + 1/2)Δ) at index j + half_width + 1.
    kernel: Vec<f64>,
    half_width: isize,
    /// The equally smoothed target at r_k.
    target: Vec<f64>,
    /// Pairs closer than this enter the histogram.
    pair_cutoff: f64,
    /// Δ in mean spacings: the quadrature weight of E_g.
    weight: f64,
}

/// A pair (i, j) within the cut-off, stored under i: its histogram cell m,
/// the fraction of the way to node m + 1, and the unit vector from x_j to x_i.
#[derive(Clone, Copy, Default)]
struct Pair {
    j: u32,
    m: u32,
    frac: f64,
    ux: f64,
    uy: f64,
}

impl Rdf {
    fn new(alpha: f64, n: usize, tu: &Tuning) -> Self {
        let s = 1.0 / (n as f64).sqrt();
        let sigma = tu.sigma * s;
        let delta = sigma / tu.nodes_per_sigma as f64;
        let half_width = (tu.kernel_sigmas * tu.nodes_per_sigma as f64).ceil() as isize;
        let reach = (half_width + 1) as f64 * delta;
        let r = cutoff(alpha, n, tu.min_cutoff * s, 0.49 - reach);
        let evals = ((r / delta).round() as usize).max(1);
        let nodes = evals + half_width as usize + 2;
        let norm = 1.0 / (sigma * (2.0 * PI).sqrt());
        let kernel = (-half_width - 1..=half_width)
            .map(|j| {
                let x = (j as f64 + 0.5) * delta;
                if x.abs() <= tu.kernel_sigmas * sigma {
                    norm * (-0.5 * (x / sigma).powi(2)).exp()
                } else {
                    0.0
                }
            })
            .collect();
        let mut rdf = Rdf {
            n,
            delta,
            nodes,
            evals,
            kernel,
            half_width,
            target: Vec::new(),
            pair_cutoff: nodes as f64 * delta,
            weight: delta / s,
        };
        // E[h_m] = πN(N − 1) T_m with T_m = ∫ Λ_m(t) t g0(t) dt, Λ_m the hat
        // function of node m: the target is the estimator's expectation.
        let (gx, gw) = gauss_legendre(8);
        let tm: Vec<f64> = (0..=nodes)
            .map(|m| {
                let c = m as f64 * delta;
                let mut acc = 0.0;
                for (a, b) in [(c - delta, c), (c, c + delta)] {
                    if b <= 0.0 {
                        continue;
                    }
                    let a = a.max(0.0);
                    let (mid, half) = ((a + b) / 2.0, (b - a) / 2.0);
                    for (x, w) in gx.iter().zip(&gw) {
                        let t = mid + half * x;
                        let hat = 1.0 - (t - c).abs() / delta;
                        acc += w * half * hat * t * target_rdf(alpha, n, t);
                    }
                }
                acc
            })
            .collect();
        rdf.target = rdf.smooth(&tm, 1.0);
        rdf
    }

    fn cutoff_spacings(&self) -> f64 {
        self.evals as f64 * self.delta * (self.n as f64).sqrt()
    }

    #[inline]
    fn kern(&self, j: isize) -> f64 {
        let idx = j + self.half_width + 1;
        if idx < 0 {
            0.0
        } else {
            self.kernel.get(idx as usize).copied().unwrap_or(0.0)
        }
    }

    /// (1/(c r_k)) Σ_m h_m K(r_k − t_m) for every k.
    fn smooth(&self, h: &[f64], c: f64) -> Vec<f64> {
        let hw = self.half_width;
        (0..self.evals)
            .map(|k| {
                let r = (k as f64 + 0.5) * self.delta;
                let lo = (k as isize - hw).max(0) as usize;
                let hi = ((k as isize + hw + 1) as usize).min(self.nodes);
                let mut acc = 0.0;
                for (m, hm) in h.iter().enumerate().take(hi + 1).skip(lo) {
                    acc += hm * self.kern(k as isize - m as isize);
                }
                acc / (c * r)
            })
            .collect()
    }

    fn pair_norm(&self) -> f64 {
        PI * self.n as f64 * (self.n as f64 - 1.0)
    }

    /// The smoothed RDF estimate ĝ(r_k) of `pairs` and E_g.
    fn evaluate(&self, pairs: &Pairs) -> (Vec<f64>, f64) {
        let mut h = vec![0.0; self.nodes + 1];
        for p in &pairs.list {
            h[p.m as usize] += 1.0 - p.frac;
            h[p.m as usize + 1] += p.frac;
        }
        let g = self.smooth(&h, self.pair_norm());
        let e = g
            .iter()
            .zip(&self.target)
            .map(|(a, b)| (a - b) * (a - b))
            .sum::<f64>()
            * self.weight;
        (g, e)
    }

    /// Adds ∂E_g/∂x_i to `grad`.
    fn gradient(&self, pairs: &Pairs, g: &[f64], grad: &mut [[f64; 2]]) {
        let c = self.pair_norm();
        let w: Vec<f64> = (0..self.evals)
            .map(|k| {
                let r = (k as f64 + 0.5) * self.delta;
                2.0 * self.weight * (g[k] - self.target[k]) / (c * r)
            })
            .collect();
        // φ_m = ∂E_g/∂h_m; a pair in [t_m, t_{m+1}) has ∂E_g/∂d = (φ_{m+1} − φ_m)/Δ.
        let hw = self.half_width;
        let phi: Vec<f64> = (0..=self.nodes)
            .map(|m| {
                let lo = (m as isize - hw - 1).max(0) as usize;
                let hi = ((m as isize + hw) as usize).min(self.evals - 1);
                let mut acc = 0.0;
                for (k, wk) in w.iter().enumerate().take(hi + 1).skip(lo) {
                    acc += wk * self.kern(k as isize - m as isize);
                }
                acc
            })
            .collect();
        let inv = 1.0 / self.delta;
        for i in 0..grad.len() {
            let (mut gx, mut gy) = (0.0, 0.0);
            for p in &pairs.list[pairs.start[i]..pairs.start[i + 1]] {
                let dd = (phi[p.m as usize + 1] - phi[p.m as usize]) * inv;
                let (fx, fy) = (dd * p.ux, dd * p.uy);
                gx += fx;
                gy += fy;
                grad[p.j as usize][0] -= fx;
                grad[p.j as usize][1] -= fy;
            }
            grad[i][0] += gx;
            grad[i][1] += gy;
        }
    }
}

/// The cut-off R: the first zero j_{0,i}/k0 of J0(k0 r), k0 = 2πα√N, with
/// i ≥ MIN_ZERO and R ≥ `least`; or the last zero below `cap` if that one is
/// beyond `cap` (or `cap` itself if no zero is below it).
fn cutoff(alpha: f64, n: usize, least: f64, cap: f64) -> f64 {
    let k0 = 2.0 * PI * alpha * (n as f64).sqrt();
    let mut best = None;
    for i in 1.. {
        let r = j0_zero(i) / k0;
        if r > cap {
            break;
        }
        best = Some(r);
        if r >= least && i >= MIN_ZERO {
            break;
        }
    }
    best.unwrap_or(cap)
}

/// A cut-off R blurs the step over about BLUR/R below ν0: the first zero of
/// the disk's transform J1(2πνR)/(νR) is at ν = j_{1,1}/(2πR) = 0.61/R.
const BLUR: f64 = 0.61;

/// The spectral band reaches at most this |ω| (the rule 0.1√N up to N = 14 400).
const LOW_MAX: f64 = 12.0;

/// The cut-off is at least the MIN_ZERO-th zero of J0(k0 r).
const MIN_ZERO: usize = 6;

/// The toroidal difference a − b in [−1/2, 1/2] of coordinates in [0, 1),
/// without branches. Not [`torus_delta`](crate::domain::torus::torus_delta),
/// which takes d = 1/2 to −1/2 (its range is [−1/2, 1/2)) and branches: the
/// pairs' unit vectors would change sign at exactly half a period.
#[inline]
fn delta(a: f64, b: f64) -> f64 {
    let d = a - b;
    d - f64::from((d > 0.5) as i32 - (d < -0.5) as i32)
}

/// A Verlet list: every pair closer than the cut-off plus a skin at the last
/// rebuild, so it holds every pair closer than the cut-off until some point
/// has moved by half the skin. Stored by first index (j > i).
struct Neighbours {
    cut: f64,
    skin: f64,
    /// False when all pairs are candidates (small N): no rebuild needed.
    verlet: bool,
    start: Vec<usize>,
    js: Vec<u32>,
    reference: Vec<[f64; 2]>,
}

/// The pairs within the cut-off, by first index i: `start[i]..start[i + 1]`.
#[derive(Default)]
struct Pairs {
    start: Vec<usize>,
    list: Vec<Pair>,
}

impl Neighbours {
    fn new(pts: &[[f64; 2]], cut: f64, skin: f64) -> Self {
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

    fn rebuild(&mut self, pts: &[[f64; 2]]) {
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
    fn pairs(&mut self, pts: &[[f64; 2]], delta_r: f64, nodes: usize, out: &mut Pairs) {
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

/// The spectral term E_S = λ · mean of P(ω) over 0 < |ω| ≤ ν_L (a half plane
/// of them: P(−ω) = P(ω)).
struct LowFreq {
    freqs: Vec<(usize, i64)>,
    k: usize,
    scale: f64,
    /// e^{−2πi a x_i} for a chunk of points, at a·CHUNK + i (real, imaginary),
    /// a = 0..=k; likewise y.
    xr: Vec<f64>,
    xi: Vec<f64>,
    yr: Vec<f64>,
    yi: Vec<f64>,
}

/// Points per block of phases in [`LowFreq`]: bounds its memory.
const CHUNK: usize = 1024;

impl LowFreq {
    fn new(n: usize, nu_l: f64, lambda: f64) -> Self {
        let k = nu_l.floor().max(0.0) as i64;
        let mut freqs = Vec::new();
        for a in 0..=k {
            for b in -k..=k {
                let r2 = (a * a + b * b) as f64;
                if (a > 0 || b > 0) && r2 <= nu_l * nu_l {
                    freqs.push((a as usize, b));
                }
            }
        }
        let scale = if freqs.is_empty() {
            0.0
        } else {
            lambda / (freqs.len() as f64 * n as f64)
        };
        let len = (k as usize + 1) * CHUNK;
        LowFreq {
            freqs,
            k: k as usize,
            scale,
            xr: vec![0.0; len],
            xi: vec![0.0; len],
            yr: vec![0.0; len],
            yi: vec![0.0; len],
        }
    }

    /// The phases of a chunk of at most CHUNK points.
    fn set_phases(&mut self, pts: &[[f64; 2]]) {
        let k = self.k;
        let (mut re, mut im) = (vec![0.0; k + 1], vec![0.0; k + 1]);
        for (i, p) in pts.iter().enumerate() {
            phases(p[0], k, &mut re, &mut im);
            for a in 0..=k {
                self.xr[a * CHUNK + i] = re[a];
                self.xi[a * CHUNK + i] = im[a];
            }
            phases(p[1], k, &mut re, &mut im);
            for a in 0..=k {
                self.yr[a * CHUNK + i] = re[a];
                self.yi[a * CHUNK + i] = im[a];
            }
        }
    }

    /// The phase slices of frequency (a, b) for a chunk of `len` points, and
    /// the sign of y's imaginary part (conjugated for b < 0).
    fn slices(&self, a: usize, b: i64, len: usize) -> ([&[f64]; 4], f64) {
        let bu = b.unsigned_abs() as usize;
        let sign = if b >= 0 { 1.0 } else { -1.0 };
        (
            [
                &self.xr[a * CHUNK..][..len],
                &self.xi[a * CHUNK..][..len],
                &self.yr[bu * CHUNK..][..len],
                &self.yi[bu * CHUNK..][..len],
            ],
            sign,
        )
    }

    /// S(ω) for every ω, and E_S.
    fn evaluate(&mut self, pts: &[[f64; 2]], s: &mut Vec<(f64, f64)>) -> f64 {
        s.clear();
        s.resize(self.freqs.len(), (0.0, 0.0));
        if self.freqs.is_empty() {
            return 0.0;
        }
        for chunk in pts.chunks(CHUNK) {
            self.set_phases(chunk);
            let len = chunk.len();
            for (f, &(a, b)) in self.freqs.iter().enumerate() {
                let ([xr, xi, yr, yi], sign) = self.slices(a, b, len);
                // e^{−2πi(ax + by)}; four interleaved partial sums, fixed order.
                let mut acc = [[0.0f64; 2]; 4];
                let quads = len / 4;
                for q in 0..quads {
                    for (l, al) in acc.iter_mut().enumerate() {
                        let i = 4 * q + l;
                        let (ur, ui) = (yr[i], sign * yi[i]);
                        al[0] += xr[i] * ur - xi[i] * ui;
                        al[1] += xr[i] * ui + xi[i] * ur;
                    }
                }
                let mut tail = [0.0f64; 2];
                for i in 4 * quads..len {
                    let (ur, ui) = (yr[i], sign * yi[i]);
                    tail[0] += xr[i] * ur - xi[i] * ui;
                    tail[1] += xr[i] * ui + xi[i] * ur;
                }
                s[f].0 += (acc[0][0] + acc[1][0]) + (acc[2][0] + acc[3][0]) + tail[0];
                s[f].1 += (acc[0][1] + acc[1][1]) + (acc[2][1] + acc[3][1]) + tail[1];
            }
        }
        self.scale * s.iter().map(|(r, i)| r * r + i * i).sum::<f64>()
    }

    /// Adds ∂E_S/∂x_i: ∂|S(ω)|²/∂x_i = 4πω Im(conj(S(ω)) e^{−2πiω·x_i}).
    fn gradient(&mut self, pts: &[[f64; 2]], s: &[(f64, f64)], grad: &mut [[f64; 2]]) {
        if self.freqs.is_empty() {
            return;
        }
        let c = 4.0 * PI * self.scale;
        for (chunk, gchunk) in pts.chunks(CHUNK).zip(grad.chunks_mut(CHUNK)) {
            self.set_phases(chunk);
            let len = chunk.len();
            for (&(a, b), &(sr, si)) in self.freqs.iter().zip(s) {
                let ([xr, xi, yr, yi], sign) = self.slices(a, b, len);
                let (ca, cb) = (c * a as f64, c * b as f64);
                for (i, g) in gchunk.iter_mut().enumerate() {
                    let (ur, ui) = (yr[i], sign * yi[i]);
                    let er = xr[i] * ur - xi[i] * ui;
                    let ei = xr[i] * ui + xi[i] * ur;
                    let t = sr * ei - si * er;
                    g[0] += ca * t;
                    g[1] += cb * t;
                }
            }
        }
    }
}

/// The energy E = E_g + E_S and what its gradient needs.
struct Objective {
    rdf: Rdf,
    low: LowFreq,
    nb: Neighbours,
    evaluations: usize,
}

#[derive(Default)]
struct State {
    pairs: Pairs,
    g: Vec<f64>,
    s: Vec<(f64, f64)>,
    e_rdf: f64,
    energy: f64,
}

impl Objective {
    fn eval(&mut self, pts: &[[f64; 2]], state: &mut State) {
        self.evaluations += 1;
        self.nb
            .pairs(pts, self.rdf.delta, self.rdf.nodes, &mut state.pairs);
        let (g, e_rdf) = self.rdf.evaluate(&state.pairs);
        let e_low = self.low.evaluate(pts, &mut state.s);
        state.g = g;
        state.e_rdf = e_rdf;
        state.energy = e_rdf + e_low;
    }

    /// ∂E/∂x_i at `pts`, whose [`eval`](Self::eval) filled `state`.
    fn gradient(&mut self, pts: &[[f64; 2]], state: &State, grad: &mut [[f64; 2]]) {
        for v in grad.iter_mut() {
            *v = [0.0, 0.0];
        }
        self.rdf.gradient(&state.pairs, &state.g, grad);
        self.low.gradient(pts, &state.s, grad);
    }
}

impl optim::Objective<2> for Objective {
    type State = State;
    fn value(&mut self, pts: &[[f64; 2]], state: &mut State) -> f64 {
        self.eval(pts, state);
        state.energy
    }
    fn gradient(&mut self, pts: &[[f64; 2]], state: &State, grad: &mut [[f64; 2]]) {
        Objective::gradient(self, pts, state, grad);
    }
    /// Points move on the torus: modulo 1.
    fn retract(&self, p: [f64; 2]) -> [f64; 2] {
        [wrap(p[0]), wrap(p[1])]
    }
}

impl TorusSampler for Step {
    fn spec(&self) -> String {
        if self.iterations == DEFAULT_ITERATIONS {
            format!("step:alpha={}", self.alpha)
        } else {
            format!("step:alpha={},iterations={}", self.alpha, self.iterations)
        }
    }
    fn dim(&self) -> usize {
        2
    }
    fn check_n(&self, n: usize) -> Result<()> {
        check_positive(n)
    }
    fn sample(&self, n: usize, rng: &mut Stream) -> Result<PointSet> {
        self.check_n(n)?;
        shared().get_or_make(n, rng, VERSION, |rng| self.generate(n, rng))
    }
    fn homogeneous(&self) -> bool {
        true
    }
    fn profile(&self) -> Option<Profile> {
        Some(Profile::Step { alpha: self.alpha })
    }
    fn stream_tag(&self) -> String {
        format!("torus/step:alpha={}", self.alpha)
    }
}

impl Step {
    /// One realization without the cache ([`TorusSampler::sample`] caches it).
    pub fn generate(&self, n: usize, rng: &mut Stream) -> Result<PointSet> {
        self.generate_with_report(n, rng).map(|(p, _)| p)
    }

    /// One realization and what the optimization did.
    pub fn generate_with_report(&self, n: usize, rng: &mut Stream) -> Result<(PointSet, Report)> {
        self.generate_tuned(n, rng, &TUNING)
    }

    fn generate_tuned(
        &self,
        n: usize,
        rng: &mut Stream,
        tu: &Tuning,
    ) -> Result<(PointSet, Report)> {
        check_positive(n)?;
        check_alpha(self.alpha)?;
        let pts: Vec<[f64; 2]> = (0..n).map(|_| [uniform(rng), uniform(rng)]).collect();
        if n == 1 {
            let report = Report {
                iterations: 0,
                evaluations: 0,
                initial_energy: 0.0,
                final_energy: 0.0,
                final_rdf_energy: 0.0,
                cutoff: 0.0,
            };
            return Ok((to_set(&pts), report));
        }
        let s = 1.0 / (n as f64).sqrt();
        // Work in a spatial order (cells of about two spacings) for locality;
        // the result is put back in the order of the draws.
        let kc = ((n as f64).sqrt() / 2.0).floor().max(1.0) as usize;
        let order = TorusGrid::new(kc).lists(&pts).order;
        let mut pts: Vec<[f64; 2]> = order.iter().map(|&i| pts[i as usize]).collect();
        let rdf = Rdf::new(self.alpha, n, tu);
        let nu0 = self.alpha * (n as f64).sqrt();
        // The spectral band: the lowest rings, and where the torus is too small
        // for MIN_ZERO oscillations of the target, the band the cut-off blurs.
        let k0 = 2.0 * PI * nu0;
        let r_unit = rdf.cutoff_spacings() * s;
        let mut nu_l = (tu.low * (n as f64).sqrt()).clamp(1.0, LOW_MAX);
        if r_unit * k0 < j0_zero(MIN_ZERO) * (1.0 - 1e-9) {
            nu_l = nu_l.max(nu0 - BLUR / r_unit);
        }
        let nu_l = nu_l.min(nu0 - 0.5);
        let mut obj = Objective {
            low: LowFreq::new(n, nu_l, tu.lambda),
            nb: Neighbours::new(&pts, rdf.pair_cutoff, tu.skin * s),
            rdf,
            evaluations: 0,
        };
        let opts = Options {
            memory: tu.memory,
            max_move: tu.max_move * s,
            descent_fraction: 0.25,
            stop: Stop {
                tol: tu.tol,
                window: tu.window,
            },
            armijo: Armijo::default(),
            budget: self.iterations,
        };
        let min = minimize(&mut obj, &mut pts, &opts);
        if min.status == Status::BudgetExhausted {
            let (e, initial_energy) = (min.value, min.initial_value);
            return Err(Error::param(
                "sampler key step:iterations",
                self.iterations,
                format!(
                    "the optimization did not converge within {} iterations at N = {n} (energy {e:.3e}, from {initial_energy:.3e} at the start, still falling by more than {}% per {} iterations); raise the budget, e.g. step:iterations={} (at most {MAX_ITERATIONS})",
                    self.iterations,
                    100.0 * tu.tol,
                    tu.window,
                    (2 * self.iterations).clamp(DEFAULT_ITERATIONS, MAX_ITERATIONS)
                ),
            ));
        }
        let mut out = vec![[0.0; 2]; n];
        for (p, &i) in pts.iter().zip(&order) {
            out[i as usize] = *p;
        }
        let report = Report {
            iterations: min.iterations,
            evaluations: obj.evaluations,
            initial_energy: min.initial_value,
            final_energy: min.state.energy,
            final_rdf_energy: min.state.e_rdf,
            cutoff: obj.rdf.cutoff_spacings(),
        };
        Ok((to_set(&out), report))
    }
}

fn to_set(pts: &[[f64; 2]]) -> PointSet {
    PointSet {
        dim: 2,
        coords: pts.iter().flatten().copied().collect(),
    }
}

/// The RDF mismatch E_g of a point set on T² against the step target at α,
/// as the optimization measures it.
pub fn rdf_mismatch(points: &PointSet, alpha: f64) -> f64 {
    let pts: Vec<[f64; 2]> = points.points().map(|p| [p[0], p[1]]).collect();
    if pts.len() < 2 {
        return 0.0;
    }
    let n = pts.len();
    let rdf = Rdf::new(alpha, n, &TUNING);
    let mut nb = Neighbours::new(&pts, rdf.pair_cutoff, 0.0);
    let mut pairs = Pairs::default();
    nb.pairs(&pts, rdf.delta, rdf.nodes, &mut pairs);
    rdf.evaluate(&pairs).1
}

/// Checks 0 < α ≤ 1/√π.
pub(crate) fn check_alpha(alpha: f64) -> Result<()> {
    if alpha > 0.0 && alpha <= ALPHA_MAX {
        Ok(())
    } else {
        Err(Error::param(
            "sampler key step:alpha",
            alpha,
            format!(
                "a band width with 0 < alpha <= 1/sqrt(pi) = {ALPHA_MAX:.10} (beyond it the target RDF g(0) = 1 - pi alpha^2 is negative: no point set realizes it)"
            ),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optim::lbfgs::max_norm;
    use crate::rng::stream;
    use crate::special::bessel::j0;

    fn white(n: usize, seed: u64) -> Vec<[f64; 2]> {
        let mut rng = stream(seed, "step-unit", n as u64, 0);
        (0..n)
            .map(|_| [uniform(&mut rng), uniform(&mut rng)])
            .collect()
    }

    fn objective(pts: &[[f64; 2]]) -> Objective {
        let n = pts.len();
        let s = 1.0 / (n as f64).sqrt();
        let rdf = Rdf::new(DEFAULT_ALPHA, n, &TUNING);
        Objective {
            low: LowFreq::new(n, (0.1 * (n as f64).sqrt()).max(1.0), 1.0),
            nb: Neighbours::new(pts, rdf.pair_cutoff, TUNING.skin * s),
            rdf,
            evaluations: 0,
        }
    }

    #[test]
    fn gradient_matches_central_differences() {
        // Both pair searches: all pairs (N = 64) and the Verlet list (N = 512).
        for n in [64usize, 512] {
            let pts = white(n, 3);
            let mut obj = objective(&pts);
            assert_eq!(obj.nb.verlet, n == 512);
            let mut st = State::default();
            obj.eval(&pts, &mut st);
            let mut grad = vec![[0.0; 2]; n];
            obj.gradient(&pts, &st, &mut grad);
            let scale = max_norm(&grad);
            let h = 1e-8;
            for i in (0..n).step_by(n / 16) {
                for c in 0..2 {
                    let mut p = pts.clone();
                    p[i][c] = wrap(pts[i][c] + h);
                    obj.eval(&p, &mut st);
                    let up = st.energy;
                    p[i][c] = wrap(pts[i][c] - h);
                    obj.eval(&p, &mut st);
                    let down = st.energy;
                    let fd = (up - down) / (2.0 * h);
                    assert!(
                        (fd - grad[i][c]).abs() < 1e-4 * scale,
                        "N = {n}, point {i}, axis {c}: {fd} vs {}",
                        grad[i][c]
                    );
                }
            }
        }
    }

    #[test]
    fn verlet_pairs_are_all_pairs_within_the_cut_off() {
        let n = 512;
        let pts = white(n, 4);
        let mut obj = objective(&pts);
        // Move every point by less than half the skin: no rebuild, same pairs.
        let s = 1.0 / (n as f64).sqrt();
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
        obj.nb
            .pairs(&moved, obj.rdf.delta, obj.rdf.nodes, &mut pairs);
        let mut found: Vec<(usize, usize)> = (0..n)
            .flat_map(|i| {
                pairs.list[pairs.start[i]..pairs.start[i + 1]]
                    .iter()
                    .map(move |p| (i, p.j as usize))
            })
            .collect();
        found.sort();
        let cut = obj.rdf.pair_cutoff;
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
    fn spectral_term_is_the_mean_periodogram_of_its_band() {
        let n = 300;
        let pts = white(n, 6);
        let mut low = LowFreq::new(n, 2.5, 1.0);
        // Half plane of |ω| ≤ 2.5: (0,1), (0,2) and a = 1, 2 with |b| ≤ 2 or 1.
        assert_eq!(low.freqs.len(), 2 + 5 + 3);
        let mut s = Vec::new();
        let e = low.evaluate(&pts, &mut s);
        let mut mean = 0.0;
        for &(a, b) in &low.freqs {
            let (mut re, mut im) = (0.0, 0.0);
            for p in &pts {
                let t = -2.0 * PI * (a as f64 * p[0] + b as f64 * p[1]);
                re += t.cos();
                im += t.sin();
            }
            mean += (re * re + im * im) / n as f64 / low.freqs.len() as f64;
        }
        assert!((e - mean).abs() < 1e-10 * mean, "{e} vs {mean}");
    }

    #[test]
    fn cut_off_sits_on_a_zero_of_j0() {
        for (alpha, n) in [
            (DEFAULT_ALPHA, 1024usize),
            (DEFAULT_ALPHA, 4096),
            (0.3, 1024),
        ] {
            let rdf = Rdf::new(alpha, n, &TUNING);
            let r = rdf.evals as f64 * rdf.delta;
            let k0 = 2.0 * PI * alpha * (n as f64).sqrt();
            // Within half a node of the zero.
            assert!(j0(k0 * r).abs() < k0 * rdf.delta, "α = {alpha}, N = {n}");
            assert!(rdf.cutoff_spacings() >= 5.0 - 1e-2);
            assert!(k0 * r >= j0_zero(MIN_ZERO) - k0 * rdf.delta);
        }
        // Default α: the 6th zero, 5.10 spacings.
        let rdf = Rdf::new(DEFAULT_ALPHA, 1024, &TUNING);
        assert!((rdf.cutoff_spacings() - j0_zero(6) / (2.0 * PI.sqrt())).abs() < 1e-2);
    }

    #[test]
    fn smoothed_target_tends_to_the_target_away_from_zero() {
        // ḡ(r) = (1/r)∫K(r − t) t g(t) dt = g(r) + σ²(g'' + 2g'/r)/2 + …, σ = s/16: at
        // most about 0.01 where g rises steeply (r ≈ 0.6 s, g'' ≈ 5/s²).
        let n = 1024;
        let rdf = Rdf::new(DEFAULT_ALPHA, n, &TUNING);
        let s = 1.0 / (n as f64).sqrt();
        for k in (0..rdf.evals).step_by(37) {
            let r = (k as f64 + 0.5) * rdf.delta;
            if r < 0.5 * s {
                continue;
            }
            let g = target_rdf(DEFAULT_ALPHA, n, r);
            assert!(
                (rdf.target[k] - g).abs() < 2e-2,
                "r = {r}: {} vs {g}",
                rdf.target[k]
            );
        }
    }
}
