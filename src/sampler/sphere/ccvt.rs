//! Capacity-constrained Voronoi tessellation (CCVT) on S² with the geodesic
//! distance: Balzer, Schlömer & Deussen, "Capacity-constrained point
//! distributions: a variant of Lloyd's method", ACM TOG 28(3) (SIGGRAPH 2009),
//! Algorithm 1, as §8 of Pilleboue et al. 2015 uses it on the sphere (Fig. 3d;
//! Fig. 5 j–l bound its spectrum by quadratic profiles).
//!
//! The uniform density on S² is represented by M = capacity·N discrete
//! points, assigned to N sites with exactly `capacity` points each (M is a
//! multiple of N by construction). The energy is Σ_x d(x, s(x))², d the
//! geodesic distance (the angle). Balzer's Algorithm 1, one pass:
//! - for each pair of sites (i, j), points are exchanged while that lowers
//!   the energy: with h_i(x) = d(x, s_i)² − d(x, s_j)² for the points x of i
//!   (h_j likewise), the points with the largest h_i and h_j swap while
//!   h_i + h_j > ε. Balzer pops two max-heaps; here the few points that can
//!   take part are sorted, which pops in the same order. For two sites this
//!   is the best exchange (their points split at the median of
//!   d(x, s_i)² − d(x, s_j)²). ε = 10⁻¹²·ρ₀² (ρ₀ = 2/√N, the radius of a disk
//!   of area 4π/N) keeps rounding from counting as gain;
//! - then every site whose points changed moves to their centroid, here the
//!   Karcher (Fréchet) mean, the minimizer of Σ d(x, s)²: log/exp-map steps
//!   from the normalized Euclidean mean until a step is below 10⁻⁷·ρ₀. The
//!   move is kept only if it lowers the site's energy. The Euclidean mean
//!   alone would be off by up to 7·10⁻⁶ rad at N = 768 (10⁻⁴·ρ₀) but
//!   1.3·10⁻³ rad at N = 12. (Balzer's code moves the two sites right after
//!   each pair's swaps; moving once per pass, as Algorithm 1 does, took about
//!   as many passes and about 20% less time here.) After the initial assignment
//!   every site moves once, so every final site is the centroid of its points;
//! - stop when a pass makes no swap (Balzer's stability criterion).
//!
//! Every swap lowers the energy by more than ε and no move raises it, so no
//! state repeats and the iteration terminates. From the random start it takes
//! 7–40 passes (N = 12 to 4096, capacity 64). The `iterations` key bounds the
//! passes (default 1000); a pattern not stable by then is an error naming the
//! key and the swaps of the last pass, never fewer points.
//!
//! **Initialization**, as Balzer's code: N independent uniform sites; the
//! points, in random order, each go to the nearest site that still has room.
//!
//! **Pairs.** Balzer's code skips a pair whose bounding circles (each site's
//! farthest point) do not overlap. That is exact: if d(s_i, s_j) > r_i + r_j,
//! the triangle inequality gives h_i < r_i² − r_j² for every point of i and
//! h_j < r_j² − r_i² for every point of j, so no swap gains. A pass takes the
//! pairs with overlapping caps, found with a uniform grid over the sites
//! (about 3 per site once cells are compact, against N/2 for all pairs).
//! While some cells are still spread out (the first 2–3 passes) radii are
//! clipped at [`CLIP_RADII`]·ρ₀ so that a pass stays O(N). A pair whose two
//! sites made no swap in the previous pass is skipped (neither changed since
//! it was last checked). A pass without swaps is confirmed by one more over
//! every overlapping pair, unclipped and unskipped, and only that one ends the
//! run: stability is Balzer's over all N² pairs (checked by brute force in
//! this module's tests).
//!
//! **Discrete points.** Balzer uses random (or regular-grid) points. Random
//! points carry their own white noise: each site holds a fixed number of them,
//! so the sites' count in a region fluctuates as theirs does, over the
//! capacity, and the mean spectrum has a floor of 1/capacity at low l
//! (measured at N = 768: 0.064, 0.026, 0.020, 0.0085 for capacity 16, 32, 64,
//! 128). Here the points are a spherical Fibonacci lattice of M points
//! (equal-area bands, Marques et al. 2013) under a uniform random rotation
//! per realization: near-uniform at every scale, for any M (HEALPix would need
//! M = 12·4^k). The floor goes: the mean of l = 1..4 is 3·10⁻⁶ at N = 768.
//! [`Discrete::Uniform`] keeps Balzer's random points, for comparison.
//!
//! **Capacity.** Stability is reached when no single swap gains, which
//! freezes the sites before the continuous optimum, the sooner the coarser
//! the discrete points: at N = 12 the nearest-neighbour angles span 48–60°
//! at capacity 64 and 59–63° at 4096 (the icosahedron's 63.4°). Balzer's code
//! uses 1024. At N = 768 the spectral peak rises with capacity (1.72, 1.84,
//! 1.89, 2.10 for 16, 32, 64, 128) and the rms deviation of the Voronoi cell
//! areas from 4π/N falls slowly (0.070, 0.064, 0.056, 0.047 for 16, 64, 256,
//! 1024; Poisson disk 0.16): the stable CCVT is a centroidal *power* diagram
//! of equal capacities, about 6% of the discrete points being nearer another
//! site. The default, 64, keeps N = 3072 near 0.5 s on one core; the time
//! grows about linearly with the capacity.
//!
//! **Homogeneity.** The discrete set is uniformly rotated and the initial
//! sites are independent uniform points; every step depends only on
//! distances and indices (the grid only finds pairs, exactly), so the
//! pattern's distribution is rotation-invariant (up to rounding) and
//! [`homogeneous`](SphereSampler::homogeneous) is true.
//!
//! Deterministic from the stream: the rotation, the sites and the order of
//! the points are drawn from it, and every sum runs in a fixed order.

use super::SphereSampler;
use crate::domain::PointSet;
use crate::domain::sphere::{Rotation, normalize, uniform_point};
use crate::error::{Error, Param, Result};
use crate::params::Spec;
use crate::rng::{Stream, permutation};
use crate::sampler::check_positive;
use crate::sampler::descriptor::{
    Cost, Descriptor, Dims, Family, Key, SlopeCheck, SlopeRule, SphereDescriptor,
};
use crate::spectrum::periodogram::frac_product;
use crate::theory::ProfileClass;
use crate::theory::bounds::PaperBounds;
use crate::theory::profile::SpectralProfile;
use std::f64::consts::{PI, TAU};

/// The generator's version in the realization caches: change it whenever
/// a change of the algorithm changes the points it makes.
const VERSION: &str = "sphere-ccvt-1";

/// Discrete points per site by default.
pub const DEFAULT_CAPACITY: usize = 64;
/// The pass budget by default.
pub const DEFAULT_ITERATIONS: usize = 1000;
/// The largest capacity·N (discrete points, 32 bytes each).
pub const MAX_DISCRETE: usize = 1 << 24;
/// Cap radii are clipped at this multiple of ρ₀ = 2/√N during the early passes.
pub const CLIP_RADII: f64 = 3.0;

/// 1/Φ = Φ − 1.
const INV_PHI: f64 = 0.618_033_988_749_894_9;

/// The discrete representation of the uniform density.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Discrete {
    /// A spherical Fibonacci lattice of M points, uniformly rotated.
    Fibonacci,
    /// M independent uniform points (Balzer's random points).
    Uniform,
}

/// Spherical CCVT (Balzer et al. 2009) with geodesic distance.
#[derive(Debug, Clone, Copy)]
pub struct SphereCcvt {
    /// Discrete points per site, ≥ 2.
    pub capacity: usize,
    /// The most passes before giving up, ≥ 1.
    pub iterations: usize,
    /// What the discrete points are.
    pub discrete: Discrete,
}

impl Default for SphereCcvt {
    fn default() -> Self {
        SphereCcvt {
            capacity: DEFAULT_CAPACITY,
            iterations: DEFAULT_ITERATIONS,
            discrete: Discrete::Fibonacci,
        }
    }
}

impl SphereSampler for SphereCcvt {
    fn name(&self) -> &'static str {
        DESCRIPTOR.name
    }
    fn spec(&self) -> String {
        let mut s = format!("ccvt:capacity={}", self.capacity);
        if self.discrete == Discrete::Uniform {
            s.push_str(",discrete=uniform");
        }
        s
    }
    fn check_n(&self, n: usize) -> Result<()> {
        check_positive(n)?;
        if n.saturating_mul(self.capacity) > MAX_DISCRETE {
            return Err(Error::param(
                Param::N,
                n,
                format!(
                    "ccvt:capacity={} allows N up to {} (capacity*N <= {MAX_DISCRETE})",
                    self.capacity,
                    MAX_DISCRETE / self.capacity
                ),
            ));
        }
        Ok(())
    }
    fn sample(&self, n: usize, rng: &mut Stream) -> Result<PointSet> {
        self.check_n(n)?;
        self.generate(n, rng)
    }
    fn homogeneous(&self) -> bool {
        true
    }
    fn profile(&self) -> Option<ProfileClass> {
        // Fig. 5 (j): CCVT on S² is bounded by quadratic (b = 2) profiles.
        Some(ProfileClass::Polynomial { b: 2.0 })
    }
}

/// What a run reached, for diagnostics and tests.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CcvtStats {
    /// Passes made, the confirming pass included.
    pub passes: usize,
    /// Swaps in all.
    pub swaps: usize,
    /// Swaps in the last pass (0 when stable).
    pub last_swaps: usize,
    /// Whether Balzer's stability was reached.
    pub stable: bool,
}

impl SphereCcvt {
    fn generate(&self, n: usize, rng: &mut Stream) -> Result<PointSet> {
        let (sites, stats) = self.run(n, rng);
        if !stats.stable {
            return Err(Error::param(
                Param::sampler_key("ccvt", "iterations"),
                self.iterations,
                format!(
                    "N = {n}, capacity = {} was not stable after {} passes ({} swaps in the last); \
                     raise ccvt:iterations (an integer from 1 to 1000000)",
                    self.capacity, stats.passes, stats.last_swaps
                ),
            ));
        }
        Ok(PointSet::from_points(sites))
    }

    /// The sites after at most `iterations` passes, and what was reached.
    pub fn run(&self, n: usize, rng: &mut Stream) -> (Vec<[f64; 3]>, CcvtStats) {
        let (state, stats) = self.run_state(n, rng);
        (state.sites, stats)
    }

    fn run_state(&self, n: usize, rng: &mut Stream) -> (State, CcvtStats) {
        let points = self.discrete_points(n, rng);
        let sites: Vec<[f64; 3]> = (0..n).map(|_| uniform_point(rng)).collect();
        let mut state = State::new(sites, points, self.capacity, rng);
        let stats = state.optimize(self.iterations);
        (state, stats)
    }

    fn discrete_points(&self, n: usize, rng: &mut Stream) -> Vec<[f64; 3]> {
        let m = n * self.capacity;
        match self.discrete {
            Discrete::Uniform => (0..m).map(|_| uniform_point(rng)).collect(),
            Discrete::Fibonacci => {
                let r = Rotation::uniform(rng);
                (0..m)
                    .map(|j| {
                        let z = 1.0 - (2 * j + 1) as f64 / m as f64;
                        let phi = TAU * frac_product(j as f64, INV_PHI);
                        let s = (1.0 - z * z).max(0.0).sqrt();
                        normalize(r.apply(&[s * phi.cos(), s * phi.sin(), z]))
                    })
                    .collect()
            }
        }
    }
}

#[inline]
fn dot(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// b_n = 2/(n²·C(2n, n)): θ² = Σ_{n≥1} b_n q^n for the squared chord q = |x − s|²
/// (θ = 2·asin(√q/2), and (asin y)² = ½ Σ (2y)^{2n}/(n² C(2n, n))).
const THETA2_SERIES: [f64; 17] = theta2_series();

const fn theta2_series() -> [f64; 17] {
    let mut b = [0.0; 17];
    let mut n = 1u64;
    let mut binom = 2u64; // C(2n, n)
    while n <= 17 {
        // n²·C(2n, n) < 2^53: one correctly rounded division.
        b[n as usize - 1] = 2.0 / ((n * n * binom) as f64);
        binom = binom * (2 * n + 1) * (2 * n + 2) / ((n + 1) * (n + 1));
        n += 1;
    }
    b
}
/// Below this chord², the 17 terms of [`THETA2_SERIES`] are exact to
/// rounding (the terms fall by q/4 ≤ 1/8 each; the first left out is
/// below 10^−16 of θ²); above it, asin.
const SERIES_MAX_Q: f64 = 0.5;
/// Below this chord² (θ < 14.4°) the first 10 terms suffice: (q/4)^10 < 10^−18.
const SHORT_SERIES_MAX_Q: f64 = 1.0 / 16.0;
const SHORT_SERIES_TERMS: usize = 10;

/// The squared geodesic distance θ² between unit vectors, from the squared
/// chord (accurate at small angles, where acos of the dot product is not).
#[inline]
fn theta2(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    theta2_of_chord2(chord2(a, b))
}

#[inline]
fn chord2(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    let d = [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
}

/// θ²/q = Σ_{n≥1} b_n q^{n−1}, from the terms that matter at q.
#[inline]
fn theta2_over_chord2(q: f64) -> f64 {
    let terms = if q < SHORT_SERIES_MAX_Q {
        SHORT_SERIES_TERMS
    } else {
        THETA2_SERIES.len()
    };
    let mut acc = 0.0;
    for &b in THETA2_SERIES[..terms].iter().rev() {
        acc = acc * q + b;
    }
    acc
}

#[inline]
fn theta2_of_chord2(q: f64) -> f64 {
    if q < SERIES_MAX_Q {
        theta2_over_chord2(q) * q
    } else {
        let t = 2.0 * (0.5 * q.sqrt()).min(1.0).asin();
        t * t
    }
}

/// θ/sin θ at chord² q, the factor of the log map: sin θ = √q·√(1 − q/4).
#[inline]
fn log_factor(q: f64) -> f64 {
    if q < SERIES_MAX_Q {
        (theta2_over_chord2(q) / (1.0 - 0.25 * q)).sqrt()
    } else if q < 4.0 - 1e-12 {
        let t = 2.0 * (0.5 * q.sqrt()).min(1.0).asin();
        t / (q * (1.0 - 0.25 * q)).sqrt()
    } else {
        // Antipodal: no direction; the point pulls nowhere.
        0.0
    }
}

/// A uniform grid of cell side h over [−1, 1]³ holding site indices (CSR).
struct Grid {
    h: f64,
    g: usize,
    /// Cell k holds ids[start[k]..end[k]].
    start: Vec<u32>,
    end: Vec<u32>,
    ids: Vec<u32>,
}

impl Grid {
    fn cell_of(&self, p: &[f64; 3]) -> [usize; 3] {
        let f = |x: f64| (((x + 1.0) / self.h) as usize).min(self.g - 1);
        [f(p[0]), f(p[1]), f(p[2])]
    }

    fn new(h: f64, sites: &[[f64; 3]]) -> Grid {
        let g = ((2.0 / h).ceil() as usize).clamp(1, 64);
        let h = 2.0 / g as f64;
        let mut grid = Grid {
            h,
            g,
            start: vec![0; g * g * g + 1],
            end: Vec::new(),
            ids: vec![0; sites.len()],
        };
        let keys: Vec<usize> = sites
            .iter()
            .map(|s| {
                let c = grid.cell_of(s);
                (c[0] * g + c[1]) * g + c[2]
            })
            .collect();
        for &k in &keys {
            grid.start[k + 1] += 1;
        }
        for k in 0..g * g * g {
            grid.start[k + 1] += grid.start[k];
        }
        grid.end = grid.start[..g * g * g].to_vec();
        for (i, &k) in keys.iter().enumerate() {
            grid.ids[grid.end[k] as usize] = i as u32;
            grid.end[k] += 1;
        }
        grid
    }

    fn key(&self, c: [usize; 3]) -> usize {
        (c[0] * self.g + c[1]) * self.g + c[2]
    }

    /// Removes site `i`, at `p`, from its cell (order within a cell is free:
    /// callers break ties by index).
    fn remove(&mut self, i: usize, p: &[f64; 3]) {
        let k = self.key(self.cell_of(p));
        let (a, b) = (self.start[k] as usize, self.end[k] as usize);
        if let Some(pos) = self.ids[a..b].iter().position(|&x| x as usize == i) {
            self.ids.swap(a + pos, b - 1);
            self.end[k] -= 1;
        }
    }

    fn cell(&self, k: usize) -> &[u32] {
        &self.ids[self.start[k] as usize..self.end[k] as usize]
    }

    /// Calls `f` with every site in the cells within `k` cells of `c`.
    fn for_each_near(&self, c: [usize; 3], k: usize, mut f: impl FnMut(usize)) {
        let lo = |x: usize| x.saturating_sub(k);
        let hi = |x: usize| (x + k).min(self.g - 1);
        for x in lo(c[0])..=hi(c[0]) {
            for y in lo(c[1])..=hi(c[1]) {
                let row = (x * self.g + y) * self.g;
                for z in lo(c[2])..=hi(c[2]) {
                    for &i in self.cell(row + z) {
                        f(i as usize);
                    }
                }
            }
        }
    }

    /// Calls `f` with every site in the cells at Chebyshev distance exactly `r` from `c`.
    fn for_each_on_ring(&self, c: [usize; 3], r: usize, mut f: impl FnMut(usize)) {
        let g = self.g as isize;
        let r = r as isize;
        let c = [c[0] as isize, c[1] as isize, c[2] as isize];
        for x in (c[0] - r).max(0)..=(c[0] + r).min(g - 1) {
            for y in (c[1] - r).max(0)..=(c[1] + r).min(g - 1) {
                let edge = (x - c[0]).abs() == r || (y - c[1]).abs() == r;
                let row = ((x * g + y) * g) as usize;
                let mut visit = |z: isize| {
                    for &i in self.cell(row + z as usize) {
                        f(i as usize);
                    }
                };
                if edge {
                    for z in (c[2] - r).max(0)..=(c[2] + r).min(g - 1) {
                        visit(z);
                    }
                } else {
                    if c[2] - r >= 0 {
                        visit(c[2] - r);
                    }
                    if r > 0 && c[2] + r < g {
                        visit(c[2] + r);
                    }
                }
            }
        }
    }
}

/// A candidate for a swap: (h, slot, squared distance to the other site).
type Candidate = (f64, usize, f64);

struct State {
    n: usize,
    c: usize,
    sites: Vec<[f64; 3]>,
    /// Discrete points in slot order: site i owns slots i·c .. (i+1)·c.
    slot: Vec<[f64; 3]>,
    /// d(x, s)² of each slot's point to its own site.
    d2: Vec<f64>,
    /// Each site's largest d2: its cap radius, squared.
    rmax2: Vec<f64>,
    /// ρ₀ = 2/√N.
    rho0: f64,
    /// Swaps below this energy gain are rounding, not gain.
    eps: f64,
    ca: Vec<Candidate>,
    cb: Vec<Candidate>,
    scratch: Vec<f64>,
}

impl State {
    /// Balzer's initialization: the points in random order each go to the
    /// nearest site with room; then every site moves to its centroid.
    fn new(sites: Vec<[f64; 3]>, points: Vec<[f64; 3]>, c: usize, rng: &mut Stream) -> State {
        let n = sites.len();
        let m = points.len();
        let rho0 = 2.0 / (n as f64).sqrt();
        let mut grid = Grid::new((2.0 * rho0).min(2.0), &sites);
        let mut count = vec![0usize; n];
        let mut slot = vec![[0.0; 3]; m];
        // The sites with room, and each one's place in `open`.
        let mut open: Vec<usize> = (0..n).collect();
        let mut place: Vec<usize> = (0..n).collect();
        for &p in permutation(rng, m).iter() {
            let x = &points[p];
            // (nearest site, its squared chord distance), ties to the lower index.
            let mut best = (usize::MAX, f64::INFINITY);
            let consider = |best: &mut (usize, f64), i: usize| {
                let d = 2.0 - 2.0 * dot(x, &sites[i]);
                if d < best.1 || (d == best.1 && i < best.0) {
                    *best = (i, d);
                }
            };
            // Rings of cells around x: after ring r, every other site is at
            // chord distance ≥ r·h. Past a few rings, scan the open sites.
            let cell = grid.cell_of(x);
            let mut found = false;
            for r in 0..=RING_SEARCH {
                grid.for_each_on_ring(cell, r, |i| consider(&mut best, i));
                let reach = r as f64 * grid.h;
                if best.0 != usize::MAX && best.1 <= reach * reach {
                    found = true;
                    break;
                }
            }
            if !found {
                open.iter().for_each(|&i| consider(&mut best, i));
            }
            let best = best.0;
            slot[best * c + count[best]] = *x;
            count[best] += 1;
            if count[best] == c {
                grid.remove(best, &sites[best]);
                let at = place[best];
                open.swap_remove(at);
                if at < open.len() {
                    place[open[at]] = at;
                }
            }
        }
        let mut state = State {
            n,
            c,
            d2: slot
                .iter()
                .enumerate()
                .map(|(k, x)| theta2(x, &sites[k / c]))
                .collect(),
            rmax2: vec![0.0; n],
            sites,
            slot,
            rho0,
            eps: 1e-12 * rho0 * rho0,
            ca: Vec::with_capacity(c),
            cb: Vec::with_capacity(c),
            scratch: vec![0.0; c],
        };
        for i in 0..n {
            state.move_site(i);
        }
        state
    }

    /// Balzer's loop: passes until one (confirmed over every pair) makes no swap.
    fn optimize(&mut self, budget: usize) -> CcvtStats {
        let n = self.n;
        let mut stable_prev = vec![false; n];
        let mut verify = false;
        let mut stats = CcvtStats {
            passes: 0,
            swaps: 0,
            last_swaps: 0,
            stable: false,
        };
        while stats.passes < budget {
            stats.passes += 1;
            // A confirming pass checks every pair whose caps overlap.
            let (skip, clip) = if verify {
                (vec![false; n], f64::INFINITY)
            } else {
                (stable_prev.clone(), CLIP_RADII * self.rho0)
            };
            let pairs = self.pairs(&skip, clip);
            let mut changed = vec![false; n];
            let mut swaps = 0;
            for &(a, b) in &pairs {
                let s = self.swap(a, b);
                if s > 0 {
                    swaps += s;
                    changed[a] = true;
                    changed[b] = true;
                }
            }
            // Algorithm 1: the sites move once the pass is over.
            for i in (0..n).filter(|&i| changed[i]) {
                self.move_site(i);
            }
            stats.swaps += swaps;
            stats.last_swaps = swaps;
            if swaps == 0 && verify {
                stats.stable = true;
                return stats;
            }
            verify = swaps == 0;
            for i in 0..n {
                stable_prev[i] = !changed[i];
            }
        }
        stats
    }

    /// The pairs (a < b), in order, whose caps (radii clipped at `clip`)
    /// overlap and whose sites are not both marked in `skip`.
    fn pairs(&self, skip: &[bool], clip: f64) -> Vec<(usize, usize)> {
        let n = self.n;
        let radius: Vec<f64> = (0..n).map(|i| self.rmax2[i].sqrt().min(clip)).collect();
        let rmax = radius.iter().fold(0.0f64, |a, &b| a.max(b));
        let grid = Grid::new((2.0 * rmax).clamp(1e-9, 2.0), &self.sites);
        let mut pairs = Vec::new();
        for i in (0..n).filter(|&i| !skip[i]) {
            let reach = (radius[i] + rmax).min(PI);
            let chord = 2.0 * (reach / 2.0).sin();
            let k = (chord / grid.h).ceil() as usize;
            let cos_reach = reach.cos();
            let si = &self.sites[i];
            grid.for_each_near(grid.cell_of(si), k, |j| {
                if j == i || (!skip[j] && j < i) {
                    return;
                }
                let sj = &self.sites[j];
                let overlap = radius[i] + radius[j];
                if dot(si, sj) >= cos_reach && theta2(si, sj) <= overlap * overlap {
                    pairs.push((i.min(j), i.max(j)));
                }
            });
        }
        pairs.sort_unstable();
        pairs.dedup();
        pairs
    }

    /// Balzer's swap between sites a and b; returns the number of swaps.
    ///
    /// Only points that can take part are evaluated: h_b ≤ d(y, s_b)² ≤ R_b²
    /// (R_b the radius of b's cap), so a point x of a with h_a(x) ≤ −R_b²
    /// cannot gain; and θ² ≥ chord², so a point whose chord² to s_b is at
    /// least d(x, s_a)² + R_b² is out without evaluating θ².
    fn swap(&mut self, a: usize, b: usize) -> usize {
        let c = self.c;
        let (sa, sb) = (self.sites[a], self.sites[b]);
        let eps = self.eps;
        self.ca.clear();
        self.cb.clear();
        let bound_b = self.rmax2[b];
        let mut hmax_a = f64::NEG_INFINITY;
        for k in a * c..(a + 1) * c {
            let q = chord2(&self.slot[k], &sb);
            let own = self.d2[k];
            if q >= own + bound_b {
                continue;
            }
            let t = theta2_of_chord2(q);
            let h = own - t;
            if h + bound_b > eps {
                hmax_a = hmax_a.max(h);
                self.ca.push((h, k, t));
            }
        }
        if self.ca.is_empty() {
            return 0;
        }
        let mut hmax_b = f64::NEG_INFINITY;
        for k in b * c..(b + 1) * c {
            let q = chord2(&self.slot[k], &sa);
            let own = self.d2[k];
            if q >= own + hmax_a {
                continue;
            }
            let t = theta2_of_chord2(q);
            let h = own - t;
            if h + hmax_a > eps {
                hmax_b = hmax_b.max(h);
                self.cb.push((h, k, t));
            }
        }
        if self.cb.is_empty() {
            return 0;
        }
        self.ca.retain(|&(h, _, _)| h + hmax_b > eps);
        let order = |x: &Candidate, y: &Candidate| y.0.total_cmp(&x.0).then(x.1.cmp(&y.1));
        self.ca.sort_unstable_by(order);
        self.cb.sort_unstable_by(order);
        let mut swaps = 0;
        for (&(ha, ka, ta), &(hb, kb, tb)) in self.ca.iter().zip(&self.cb) {
            if ha + hb <= eps {
                break;
            }
            self.slot.swap(ka, kb);
            self.d2[ka] = tb;
            self.d2[kb] = ta;
            // Still upper bounds on the cap radii until the sites move.
            self.rmax2[a] = self.rmax2[a].max(tb);
            self.rmax2[b] = self.rmax2[b].max(ta);
            swaps += 1;
        }
        swaps
    }

    /// Moves site i to the Karcher mean of its points if that lowers its
    /// energy; updates its cap radius either way.
    fn move_site(&mut self, i: usize) {
        let c = self.c;
        let range = i * c..(i + 1) * c;
        let pts = &self.slot[range.clone()];
        let mut sum = [0.0; 3];
        for p in pts {
            sum[0] += p[0];
            sum[1] += p[1];
            sum[2] += p[2];
        }
        let len = dot(&sum, &sum).sqrt();
        let mut m = if len > 1e-9 * c as f64 {
            [sum[0] / len, sum[1] / len, sum[2] / len]
        } else {
            self.sites[i]
        };
        let mut steps = 0;
        while steps < MAX_KARCHER_STEPS {
            steps += 1;
            // v = mean of log_m(x) = (θ/sin θ)(x − (x·m) m), in the tangent plane at m.
            let mut v = [0.0; 3];
            for p in pts {
                let q = chord2(p, &m);
                let t = 1.0 - 0.5 * q;
                let f = log_factor(q);
                v[0] += f * (p[0] - t * m[0]);
                v[1] += f * (p[1] - t * m[1]);
                v[2] += f * (p[2] - t * m[2]);
            }
            let inv = 1.0 / c as f64;
            v = [v[0] * inv, v[1] * inv, v[2] * inv];
            let a = dot(&v, &v).sqrt();
            // Also stops on NaN.
            if a.is_nan() || a <= 1e-300 {
                break;
            }
            let (sa, ca) = a.sin_cos();
            m = normalize([
                ca * m[0] + sa * v[0] / a,
                ca * m[1] + sa * v[1] / a,
                ca * m[2] + sa * v[2] / a,
            ]);
            // The steps shrink by about ρ²/3 each (ρ the cell's radius):
            // one step this small leaves the mean within ~10^−9·ρ₀ of exact.
            if a < KARCHER_TOLERANCE * self.rho0 {
                break;
            }
        }
        if m.iter().all(|x| x.is_finite()) {
            let mut new_e = 0.0;
            for (k, p) in pts.iter().enumerate() {
                let t = theta2(p, &m);
                self.scratch[k] = t;
                new_e += t;
            }
            let old_e: f64 = self.d2[range.clone()].iter().sum();
            if new_e < old_e {
                self.sites[i] = m;
                self.d2[range.clone()].copy_from_slice(&self.scratch);
            }
        }
        self.rmax2[i] = self.d2[range].iter().fold(0.0, |a: f64, &b| a.max(b));
    }
}

/// The most log/exp-map steps of the Karcher mean after the Euclidean start.
const MAX_KARCHER_STEPS: usize = 32;
/// The Karcher iteration stops after a step shorter than this times ρ₀.
const KARCHER_TOLERANCE: f64 = 1e-7;
/// Rings of grid cells searched for the nearest open site before scanning them all.
const RING_SEARCH: usize = 3;

/// The registry entry: Fig. 5(j), quadratic bounds.
pub const DESCRIPTOR: SphereDescriptor = Descriptor {
    name: "ccvt",
    summary: "capacity-constrained Voronoi tessellation, geodesic (Balzer et al. 2009; paper §8)",
    keys: &[
        Key {
            name: "capacity",
            default: "64",
            allowed: "discrete points per site, an integer from 2 to 4096",
        },
        Key {
            name: "iterations",
            default: "1000",
            allowed: "the pass budget, an integer from 1 to 1000000",
        },
    ],
    valid_n: "any N >= 1 with capacity*N <= 2^24",
    dims: Dims::Only(2),
    cost: Cost::Optimizing,
    family: Family::Paper,
    cache: Some(VERSION),
    paper: Some(|| {
        PaperBounds::new(
            "5(j)",
            SpectralProfile::sphere_quadratic(2.85f64.sqrt(), 0.05),
            SpectralProfile::sphere_quadratic(0.05f64.sqrt(), 2.0),
        )
    }),
    slope: SlopeCheck {
        rule: SlopeRule::UpperBoundOnly,
        reason: "Fig. 5 bounds CCVT's spectrum above by a quadratic ramp, which bounds the \
                 variance's decay from one side; ours falls faster at low l than the paper's \
                 (its discrete points are a rotated Fibonacci lattice, not white noise: no \
                 1/capacity floor), so on Y_4^0 the slope is about −3.4, not −2",
    },
    build: |spec| {
        let int_key = |spec: &mut Spec, key: &str, default: usize, lo: usize, hi: usize| {
            let v = spec.f64(key, default as f64)?;
            if v.fract() == 0.0 && v >= lo as f64 && v <= hi as f64 {
                Ok(v as usize)
            } else {
                Err(Error::param(
                    Param::sampler_key("ccvt", key),
                    crate::params::num(v),
                    format!("an integer from {lo} to {hi}"),
                ))
            }
        };
        let capacity = int_key(spec, "capacity", DEFAULT_CAPACITY, 2, 4096)?;
        let iterations = int_key(spec, "iterations", DEFAULT_ITERATIONS, 1, 1_000_000)?;
        Ok(Box::new(SphereCcvt {
            capacity,
            iterations,
            ..SphereCcvt::default()
        }))
    },
};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::stream;

    /// Balzer's stability over all N² pairs, without the cap test or the grid:
    /// no pair (a, b) has max h_a + max h_b above the rounding threshold (the
    /// best single swap), and every site is the Karcher mean of its points.
    #[test]
    fn stable_over_all_pairs_and_centroidal() {
        for (n, realizations) in [(12usize, 4u64), (192, 2), (768, 1)] {
            for r in 0..realizations {
                let s = SphereCcvt::default();
                let (st, stats) = s.run_state(n, &mut stream(5, "ccvt-unit", n as u64, r));
                assert!(stats.stable, "{stats:?}");
                let c = st.c;
                // Own distances are up to date.
                for k in 0..n * c {
                    assert_eq!(st.d2[k], theta2(&st.slot[k], &st.sites[k / c]));
                }
                let mut worst_gain = f64::NEG_INFINITY;
                for a in 0..n {
                    for b in 0..n {
                        if a == b {
                            continue;
                        }
                        let best = |i: usize, j: usize| {
                            (i * c..(i + 1) * c)
                                .map(|k| st.d2[k] - theta2(&st.slot[k], &st.sites[j]))
                                .fold(f64::NEG_INFINITY, f64::max)
                        };
                        worst_gain = worst_gain.max(best(a, b) + best(b, a));
                    }
                }
                assert!(worst_gain <= st.eps, "N = {n}: a swap gains {worst_gain}");
                let mis = (0..n * c)
                    .filter(|&k| {
                        let own = st.d2[k];
                        (0..n).any(|j| theta2(&st.slot[k], &st.sites[j]) < own)
                    })
                    .count();
                eprintln!(
                    "N = {n}: {:.2}% of points are nearer another site",
                    100.0 * mis as f64 / (n * c) as f64
                );
                // Centroidal: |mean log_s(x)| tiny against ρ₀; and how far the
                // normalized Euclidean mean is from the Karcher mean.
                let (mut grad, mut euclid) = (0.0f64, 0.0f64);
                for i in 0..n {
                    let (mut v, mut sum) = ([0.0; 3], [0.0; 3]);
                    for p in &st.slot[i * c..(i + 1) * c] {
                        let q = chord2(p, &st.sites[i]);
                        let (f, t) = (log_factor(q), 1.0 - 0.5 * q);
                        for d in 0..3 {
                            v[d] += f * (p[d] - t * st.sites[i][d]) / c as f64;
                            sum[d] += p[d];
                        }
                    }
                    grad = grad.max(dot(&v, &v).sqrt());
                    euclid = euclid.max(theta2(&normalize(sum), &st.sites[i]).sqrt());
                }
                eprintln!(
                    "N = {n}: {stats:?}; max |grad| {grad:.2e}, Euclidean mean off by {euclid:.2e} rad (rho0 = {:.3})",
                    st.rho0
                );
                assert!(grad < 1e-6 * st.rho0, "N = {n}: gradient {grad}");
            }
        }
    }

    #[test]
    fn series_matches_acos() {
        assert_eq!(THETA2_SERIES[0], 1.0);
        assert_eq!(THETA2_SERIES[1], 1.0 / 12.0);
        assert_eq!(THETA2_SERIES[2], 2.0 / 180.0);
        // Against acos(1 − q/2)² where acos is well conditioned (q ≥ 10^−4),
        // and against q + q²/12 (the first two terms) below.
        let mut worst = 0.0f64;
        for k in 0..=4000 {
            let q = 4.0 * k as f64 / 4000.0;
            if q < 1e-4 {
                continue;
            }
            let exact = (1.0 - q / 2.0).clamp(-1.0, 1.0).acos().powi(2);
            worst = worst.max((theta2_of_chord2(q) - exact).abs() / exact);
        }
        assert!(worst < 1e-12, "relative error {worst}");
        let q = 1e-8;
        assert!((theta2_of_chord2(q) - (q + q * q / 12.0)).abs() < 1e-30);
        // Continuity at the switch.
        let (a, b) = (
            theta2_of_chord2(SERIES_MAX_Q * (1.0 - 1e-15)),
            theta2_of_chord2(SERIES_MAX_Q),
        );
        assert!((a - b).abs() < 1e-14, "{a} {b}");
    }
}
