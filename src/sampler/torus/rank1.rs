//! Rank-1 lattices {i·g/N mod 1}, i = 0..N−1 (issue 15): the Fibonacci
//! lattice in 2-D at a Fibonacci N, otherwise the Korobov generator
//! g = (1, a, a², …) mod N whose dual lattice has the longest shortest
//! nonzero vector, or a generator given outright.
//!
//! The dual lattice is L* = {h ∈ Z^d : h·g ≡ 0 (mod N)}. The lattice's
//! exponential sum Σ_i e^{−2πi h·(i g/N)} is a geometric series in
//! e^{−2πi h·g/N}: N when h ∈ L*, 0 otherwise, so the periodogram is
//! P(h) = N·[h ∈ L*] and a toroidal shift changes only its phase
//! ([`Rank1Spectrum`]; the regular grid is the case g ∝ (1, k, k², …) with
//! L* = kZ^d, src/spectrum/regular.rs). The zero region around DC is the
//! ball of radius λ₁(L*), which the spectral choice maximizes (Sloan & Joe
//! 1994, "Lattice Methods for Multiple Integration", §5: the Zaremba /
//! spectral test figure of merit).

use std::collections::HashMap;
use std::sync::Mutex;

use crate::domain::PointSet;
use crate::error::{Error, Param, Result};
use crate::params::Key;
use crate::rng::Stream;
use crate::sampler::descriptor::{
    Cost, Descriptor, Dims, Family, SlopeCheck, SlopeRule, TorusDescriptor,
};
use crate::sampler::{TorusSampler, check_positive};
use crate::spectrum::{DualLattice2d, Form, SpectrumModel};

/// How the generator is chosen.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Generator {
    /// The Fibonacci lattice (1, F_{k−1}) in 2-D at N = F_k, else [`Generator::Spectral`].
    Auto,
    /// The Korobov generator maximizing λ₁ of the dual lattice, ties to the smallest a.
    Spectral,
    /// The given components (reduced mod N).
    Explicit(Vec<u64>),
}

/// The budget of the d > 2 spectral search: lattice points visited by the
/// enumeration over all a (~10⁸ a second: a few seconds).
pub const SPECTRAL_BUDGET: u64 = 300_000_000;

/// A rank-1 lattice sampler.
#[derive(Debug)]
pub struct Rank1 {
    /// The dimension d.
    pub dim: usize,
    /// The generator rule.
    pub generator: Generator,
    /// Generators already found, per N (the spectral search is a pure function of (d, N)).
    found: Mutex<HashMap<usize, Vec<u64>>>,
}

impl Rank1 {
    /// The sampler in dimension `dim` with the generator rule `generator`.
    pub fn new(dim: usize, generator: Generator) -> Self {
        Rank1 {
            dim,
            generator,
            found: Mutex::new(HashMap::new()),
        }
    }

    /// The generator at N, each component in 0..N.
    pub fn generator_at(&self, n: usize) -> Result<Vec<u64>> {
        check_positive(n)?;
        if let Generator::Explicit(g) = &self.generator {
            return Ok(g.iter().map(|&c| c % n as u64).collect());
        }
        if let Some(g) = self.found.lock().ok().and_then(|m| m.get(&n).cloned()) {
            return Ok(g);
        }
        let g = match (&self.generator, self.dim) {
            (Generator::Auto, 2) => match fibonacci_predecessor(n as u64) {
                Some(f) => vec![1 % n as u64, f % n as u64],
                None => korobov(n as u64, spectral_korobov(self.dim, n as u64)?.0, 2),
            },
            _ => korobov(n as u64, spectral_korobov(self.dim, n as u64)?.0, self.dim),
        };
        if let Ok(mut m) = self.found.lock() {
            m.insert(n, g.clone());
        }
        Ok(g)
    }
}

/// F_{k−1} when n = F_k is a Fibonacci number (1, 2, 3, 5, 8, …), else None.
/// At n = 1 = F_2 it is F_1 = 1.
pub fn fibonacci_predecessor(n: u64) -> Option<u64> {
    let (mut prev, mut cur) = (1u64, 1u64); // F_1, F_2
    while cur < n {
        (prev, cur) = (cur, prev + cur);
    }
    (cur == n).then_some(prev)
}

/// The Korobov generator (1, a, a², …, a^{d−1}) mod n.
pub fn korobov(n: u64, a: u64, dim: usize) -> Vec<u64> {
    let mut g = Vec::with_capacity(dim);
    let mut p = 1 % n;
    for _ in 0..dim {
        g.push(p);
        p = (p as u128 * a as u128 % n as u128) as u64;
    }
    g
}

/// The squared length of the shortest nonzero vector of the 2-D dual
/// lattice {h : h₁g₁ + h₂g₂ ≡ 0 mod n}, g₁ = 1, by Lagrange (Gauss)
/// reduction of its basis (n, 0), (−g₂, 1) (Nguyen & Vallée eds., "The LLL
/// Algorithm", 2010, ch. 2, Alg. 1: the reduced basis' first vector is
/// the shortest).
pub fn shortest_dual_2d(n: u64, g2: u64) -> u64 {
    let dot = |u: [i128; 2], v: [i128; 2]| u[0] * v[0] + u[1] * v[1];
    let mut b1 = [n as i128, 0];
    let mut b2 = [-((g2 % n) as i128), 1];
    if dot(b1, b1) > dot(b2, b2) {
        std::mem::swap(&mut b1, &mut b2);
    }
    loop {
        let nn = dot(b1, b1);
        // μ = round(b1·b2 / b1·b1), exactly.
        let mu = (2 * dot(b1, b2) + nn).div_euclid(2 * nn);
        b2 = [b2[0] - mu * b1[0], b2[1] - mu * b1[1]];
        if dot(b2, b2) >= nn {
            return nn as u64;
        }
        std::mem::swap(&mut b1, &mut b2);
    }
}

/// A Lagrange-reduced basis (|b₁| ≤ |b₂|, |b₁·b₂| ≤ |b₁|²/2, b₁·b₂ ≤ 0)
/// of the 2-D dual lattice {h : h₁g₁ + h₂g₂ ≡ 0 mod n}, from the basis
/// (n, 0), (−g₂g₁⁻¹ mod n, 1) when g₁ is invertible mod n, or (0, n),
/// (1, −g₁g₂⁻¹ mod n) when g₂ is; None when neither is (a generator sharing
/// factors with n in both components). Either basis has determinant n, the
/// index of the lattice in Z² (h ↦ h·g mod n is onto when a component is
/// invertible). The reduction is that of [`shortest_dual_2d`].
pub fn reduced_dual_basis_2d(n: u64, g: [u64; 2]) -> Option<[[i64; 2]; 2]> {
    let nn = n as i128;
    let (mut b1, mut b2) = if let Some(inv) = inverse_mod(g[0] % n, n) {
        let c = (g[1] as i128 % nn * inv as i128).rem_euclid(nn);
        ([nn, 0], [(nn - c) % nn, 1])
    } else {
        let inv = inverse_mod(g[1] % n, n)?;
        let c = (g[0] as i128 % nn * inv as i128).rem_euclid(nn);
        ([0, nn], [1, (nn - c) % nn])
    };
    let dot = |u: [i128; 2], v: [i128; 2]| u[0] * v[0] + u[1] * v[1];
    if dot(b1, b1) > dot(b2, b2) {
        std::mem::swap(&mut b1, &mut b2);
    }
    loop {
        let nb = dot(b1, b1);
        let mu = (2 * dot(b1, b2) + nb).div_euclid(2 * nb);
        b2 = [b2[0] - mu * b1[0], b2[1] - mu * b1[1]];
        if dot(b2, b2) >= nb {
            break;
        }
        std::mem::swap(&mut b1, &mut b2);
    }
    if dot(b1, b2) > 0 {
        b2 = [-b2[0], -b2[1]];
    }
    Some([[b1[0] as i64, b1[1] as i64], [b2[0] as i64, b2[1] as i64]])
}

/// x⁻¹ mod n when gcd(x, n) = 1 (n ≥ 1; at n = 1 every x is 0 and its own inverse).
fn inverse_mod(x: u64, n: u64) -> Option<u64> {
    let (mut r0, mut r1) = (n as i128, x as i128);
    let (mut t0, mut t1) = (0i128, 1i128);
    while r1 != 0 {
        let q = r0 / r1;
        (r0, r1) = (r1, r0 - q * r1);
        (t0, t1) = (t1, t0 - q * t1);
    }
    (r0 == 1 || n == 1).then(|| t0.rem_euclid(n as i128) as u64)
}

/// The representative of r mod n nearest 0, in (−n/2, n/2].
fn centred(r: u64, n: u64) -> i64 {
    let r = r % n;
    if 2 * r > n {
        r as i64 - n as i64
    } else {
        r as i64
    }
}

/// The squared length λ₁² of the shortest nonzero vector of the dual lattice
/// of `g` (g₁ = 1) mod n when it exceeds `stop_at`; None as soon as a
/// vector of squared length ≤ `stop_at` is found. Enumerates h₂…h_d in the
/// ball Σh_j² < best (best shrinking from n², the vector (n, 0, …)), h₁
/// being the residue of −Σ_{j≥2} h_j g_j nearest 0. `visits` counts the
/// points of the enumeration.
fn shortest_dual_enum(
    g: &[u64],
    n: u64,
    stop_at: u64,
    visits: &mut u64,
    budget: u64,
) -> Option<u64> {
    struct Search<'a> {
        g: &'a [u64],
        n: u64,
        best: u64,
        stop_at: u64,
        visits: &'a mut u64,
        budget: u64,
    }
    impl Search<'_> {
        /// Coordinates j.. remain; `sq` is Σ_{2≤i<j} h_i², `res` Σ h_i g_i mod n,
        /// `any` whether some h_i, i ≥ 2, is nonzero. True: stop.
        fn go(&mut self, j: usize, sq: u64, res: u64, any: bool) -> bool {
            if j == self.g.len() {
                *self.visits += 1;
                if *self.visits > self.budget {
                    return true;
                }
                let h1 = centred(self.n - res % self.n, self.n);
                let len = sq + (h1 * h1) as u64;
                if (any || h1 != 0) && len < self.best {
                    self.best = len;
                    return len <= self.stop_at;
                }
                return false;
            }
            let gj = self.g[j] % self.n;
            for step in 0u64.. {
                let m = step.div_ceil(2) as i64 * if step % 2 == 1 { 1 } else { -1 };
                let s = sq + (m * m) as u64;
                if s >= self.best {
                    break;
                }
                let term = (m.rem_euclid(self.n as i64) as u64 as u128 * gj as u128
                    % self.n as u128) as u64;
                if self.go(j + 1, s, (res + term) % self.n, any || m != 0) {
                    return true;
                }
            }
            false
        }
    }
    let mut s = Search {
        g,
        n,
        best: n * n,
        stop_at,
        visits,
        budget,
    };
    if s.best <= stop_at {
        return None;
    }
    if s.go(1, 0, 0, false) {
        None
    } else {
        Some(s.best)
    }
}

/// The Korobov a in 1..n−1 maximizing λ₁ of the dual lattice of
/// (1, a, …, a^{d−1}) mod n, ties to the smallest a, with its λ₁². In 2-D by
/// Lagrange reduction (O(n log n)); in d > 2 by enumeration, refused
/// beyond [`SPECTRAL_BUDGET`] visited points. At n ≤ 2, a = 1.
pub fn spectral_korobov(dim: usize, n: u64) -> Result<(u64, u64)> {
    spectral_korobov_within(dim, n, SPECTRAL_BUDGET)
}

/// [`spectral_korobov`] with the enumeration's budget given.
fn spectral_korobov_within(dim: usize, n: u64, budget: u64) -> Result<(u64, u64)> {
    if n <= 2 || dim == 1 {
        let g = korobov(n, 1, dim);
        let mut visits = 0;
        let l = shortest_dual_enum(&g, n, 0, &mut visits, budget).unwrap_or(0);
        return Ok((1, l));
    }
    let mut best = (1u64, 0u64);
    let mut visits = 0u64;
    for a in 1..n {
        let l = if dim == 2 {
            Some(shortest_dual_2d(n, a)).filter(|&l| l > best.1)
        } else {
            shortest_dual_enum(&korobov(n, a, dim), n, best.1, &mut visits, budget)
        };
        if let Some(l) = l {
            best = (a, l);
        }
        if visits > budget {
            return Err(Error::param(
                Param::N,
                n,
                format!(
                    "rank1 gen=spectral in d = {dim}: the search exceeds its budget of \
                     {budget} lattice points at this N; give the generator as gen=1:a:..."
                ),
            ));
        }
    }
    Ok(best)
}

impl TorusSampler for Rank1 {
    fn name(&self) -> &'static str {
        DESCRIPTOR.name
    }
    fn spec(&self) -> String {
        let rule = match &self.generator {
            Generator::Auto => "auto".to_string(),
            Generator::Spectral => "spectral".to_string(),
            Generator::Explicit(g) => g.iter().map(u64::to_string).collect::<Vec<_>>().join(":"),
        };
        format!("rank1:dim={},gen={rule}", self.dim)
    }
    fn dim(&self) -> usize {
        self.dim
    }
    fn check_n(&self, n: usize) -> Result<()> {
        self.generator_at(n).map(|_| ())
    }
    fn sample(&self, n: usize, _rng: &mut Stream) -> Result<PointSet> {
        let g = self.generator_at(n)?;
        let mut p = PointSet::with_capacity(self.dim, n);
        let nn = n as u64;
        for i in 0..nn {
            // i·g_j < 2^52: exact in u64, and (i·g_j mod N)/N is the nearest double.
            p.coords
                .extend(g.iter().map(|&c| ((i * c) % nn) as f64 / n as f64));
        }
        Ok(p)
    }
    fn spectrum_model(&self, n: usize) -> Option<Box<dyn SpectrumModel>> {
        let g = self.generator_at(n).ok()?;
        Some(Box::new(Rank1Spectrum { n: n as u64, g }))
    }
    fn deterministic(&self) -> bool {
        true
    }
    fn homogeneous(&self) -> bool {
        false
    }
}

/// The spectrum of a rank-1 lattice (shifted): N on its dual lattice
/// {ω : ω·g ≡ 0 mod N} \ {0}, 0 elsewhere (the geometric sum in the module doc).
#[derive(Debug, Clone)]
pub struct Rank1Spectrum {
    /// The number of points N.
    pub n: u64,
    /// The generator, components in 0..N.
    pub g: Vec<u64>,
}

impl Rank1Spectrum {
    /// True when ω·g ≡ 0 (mod N).
    pub fn on_dual(&self, omega: &[i64]) -> bool {
        let n = self.n as i128;
        let s: i128 = omega
            .iter()
            .zip(&self.g)
            .map(|(&w, &c)| (w as i128 * c as i128).rem_euclid(n))
            .sum();
        s % n == 0
    }
}

impl SpectrumModel for Rank1Spectrum {
    fn describe(&self) -> String {
        let g: Vec<String> = self.g.iter().map(u64::to_string).collect();
        format!(
            "rank-1 lattice, N = {} on the dual lattice of g = ({})",
            self.n,
            g.join(", ")
        )
    }
    fn dim(&self) -> usize {
        self.g.len()
    }
    fn form(&self) -> Form {
        Form::Direct
    }
    fn term(&self, omega: &[i64]) -> f64 {
        if self.on_dual(omega) {
            self.n as f64
        } else {
            0.0
        }
    }
    fn term_bound_beyond(&self, _k: u64) -> f64 {
        self.n as f64
    }
    /// In 2-D: N on the dual lattice, by its reduced basis
    /// ([`reduced_dual_basis_2d`]); E–10 then sums over it alone, with a
    /// counting bound on the rest.
    fn dual_lattice_2d(&self) -> Option<DualLattice2d> {
        if self.g.len() != 2 {
            return None;
        }
        reduced_dual_basis_2d(self.n, [self.g[0], self.g[1]]).map(|basis| DualLattice2d {
            value: self.n,
            basis,
        })
    }
}

/// The key `gen`.
pub const GEN_KEY: Key = Key {
    name: "gen",
    default: "auto",
    allowed: "auto (Fibonacci in 2-D at a Fibonacci N, else spectral), spectral \
              (the Korobov (1, a, a^2, ...) maximizing the shortest dual vector), \
              or the generator g1:g2:...:gd",
};

/// Parses the value of `gen` in dimension `dim`.
fn parse_gen(text: &str, dim: usize) -> Result<Generator> {
    match text {
        "auto" => return Ok(Generator::Auto),
        "spectral" => return Ok(Generator::Spectral),
        _ => {}
    }
    let bad = || {
        Error::param(
            Param::sampler_key("rank1", "gen"),
            text,
            format!("auto, spectral, or {dim} nonnegative integers below 2^32 joined by ':'"),
        )
    };
    let g: Vec<u64> = text
        .split(':')
        .map(|c| c.trim().parse::<u64>().ok().filter(|&v| v < 1 << 32))
        .collect::<Option<_>>()
        .ok_or_else(bad)?;
    if g.len() != dim {
        return Err(bad());
    }
    Ok(Generator::Explicit(g))
}

/// The registry entry.
pub const DESCRIPTOR: TorusDescriptor = Descriptor {
    name: "rank1",
    summary: "rank-1 lattice {i g / N mod 1}: Fibonacci or the spectral Korobov generator",
    keys: &[GEN_KEY],
    valid_n: "any N >= 1",
    dims: Dims::Any,
    cost: Cost::Fast,
    family: Family::Qmc,
    cache: None,
    paper: None,
    slope: SlopeCheck {
        rule: SlopeRule::NotChecked,
        reason: "a lattice's spectrum is not radial: issue 15's study measures it",
    },
    build: |spec, dim| {
        let text = spec.string("gen", GEN_KEY.default)?;
        Ok(Box::new(Rank1::new(dim, parse_gen(&text, dim)?)))
    },
};

#[cfg(test)]
mod tests {
    use super::*;

    /// λ₁² of the dual lattice of g mod n by brute force: every h ≠ 0 in the
    /// box |h_j| ≤ r with h·g ≡ 0. r = ⌈√d·n^{1/d}⌉ suffices: by Minkowski's
    /// theorem (the cube of side 2n^{1/d} has volume 2^d·det L*) some h ≠ 0 has
    /// ‖h‖∞ ≤ n^{1/d}, so λ₁ ≤ √d·n^{1/d}, and a shortest vector lies in the box.
    fn brute_force(g: &[u64], n: u64) -> u64 {
        let d = g.len();
        let r = ((d as f64).sqrt() * (n as f64).powf(1.0 / d as f64)).ceil() as i64 + 1;
        let side = (2 * r + 1) as usize;
        let mut best = u64::MAX;
        let mut h = vec![0i64; d];
        for idx in 0..side.pow(d as u32) {
            let mut k = idx;
            for x in h.iter_mut() {
                *x = (k % side) as i64 - r;
                k /= side;
            }
            if h.iter().all(|&x| x == 0) {
                continue;
            }
            let dotg: i128 = h.iter().zip(g).map(|(&x, &c)| x as i128 * c as i128).sum();
            if dotg.rem_euclid(n as i128) == 0 {
                best = best.min(h.iter().map(|&x| (x * x) as u64).sum());
            }
        }
        best
    }

    #[test]
    fn spectral_korobov_is_the_brute_force_maximum_in_2d() {
        for n in 3..=200u64 {
            let (a, l) = spectral_korobov(2, n).unwrap();
            let per_a: Vec<u64> = (1..n).map(|a| brute_force(&[1, a], n)).collect();
            let max = *per_a.iter().max().unwrap();
            let first = per_a.iter().position(|&v| v == max).unwrap() as u64 + 1;
            assert_eq!((a, l), (first, max), "N = {n}");
        }
    }

    #[test]
    fn lagrange_reduction_matches_brute_force() {
        for (n, a) in [(987, 610), (1000, 3), (97, 96), (64, 0), (256, 101)] {
            assert_eq!(shortest_dual_2d(n, a), brute_force(&[1, a], n), "{n} {a}");
        }
    }

    #[test]
    fn spectral_korobov_is_the_brute_force_maximum_in_3d() {
        for n in [64u64, 101] {
            let (a, l) = spectral_korobov(3, n).unwrap();
            let per_a: Vec<u64> = (1..n).map(|a| brute_force(&korobov(n, a, 3), n)).collect();
            let max = *per_a.iter().max().unwrap();
            let first = per_a.iter().position(|&v| v == max).unwrap() as u64 + 1;
            assert_eq!((a, l), (first, max), "N = {n}");
        }
    }

    /// Issue 15's numbers: at N = 987 the Fibonacci lattice (1, 610) has a
    /// shortest dual vector of length 29.70 ((21, 21): 21·611 = 13·987), the
    /// best Korobov generator 33.14.
    #[test]
    fn n_987_fibonacci_and_spectral() {
        assert_eq!(fibonacci_predecessor(987), Some(610));
        assert_eq!(fibonacci_predecessor(988), None);
        let fib = (shortest_dual_2d(987, 610) as f64).sqrt();
        assert!((fib - 29.70).abs() < 0.005, "{fib}");
        let (_, l) = spectral_korobov(2, 987).unwrap();
        let best = (l as f64).sqrt();
        assert!((best - 33.14).abs() < 0.005, "{best}");
        let auto = Rank1::new(2, Generator::Auto);
        assert_eq!(auto.generator_at(987).unwrap(), vec![1, 610]);
        assert_ne!(auto.generator_at(988).unwrap()[1], 610);
    }

    /// The reduced basis spans the dual lattice: both vectors on it, the
    /// determinant ±N (so no sublattice), the first vector as short as the
    /// brute-force minimum, and reduced; for generators with g₁ or g₂ invertible.
    #[test]
    fn reduced_dual_basis_spans_the_dual_lattice() {
        for (n, g) in [
            (987u64, [1u64, 610]),
            (1000, [1, 3]),
            (256, [1, 101]),
            (64, [1, 0]),
            (100, [5, 3]),
            (1, [1, 1]),
            (97, [96, 5]),
        ] {
            let b = reduced_dual_basis_2d(n, g).unwrap();
            for v in b {
                let s = v[0] as i128 * g[0] as i128 + v[1] as i128 * g[1] as i128;
                assert_eq!(s.rem_euclid(n as i128), 0, "{n} {g:?} {b:?}");
            }
            let det = b[0][0] as i128 * b[1][1] as i128 - b[0][1] as i128 * b[1][0] as i128;
            assert_eq!(det.unsigned_abs(), n as u128, "{n} {g:?} {b:?}");
            let n1 = (b[0][0] * b[0][0] + b[0][1] * b[0][1]) as u64;
            let n2 = (b[1][0] * b[1][0] + b[1][1] * b[1][1]) as u64;
            let dot = b[0][0] * b[1][0] + b[0][1] * b[1][1];
            assert!(
                n1 <= n2 && 2 * dot.unsigned_abs() <= n1 && dot <= 0,
                "{b:?}"
            );
            if n > 1 {
                assert_eq!(n1, brute_force(&g, n), "{n} {g:?}");
            }
        }
        assert!(reduced_dual_basis_2d(100, [10, 4]).is_none());
    }

    #[test]
    fn gen_parses_or_names_the_key() {
        assert_eq!(
            parse_gen("1:610", 2).unwrap(),
            Generator::Explicit(vec![1, 610])
        );
        for bad in ["1:610:3", "1,x", "1:-2", "", "fib"] {
            let e = parse_gen(bad, 2).unwrap_err().to_string();
            assert!(e.contains("gen"), "{e}");
        }
    }

    #[test]
    fn search_over_budget_is_an_error() {
        // d = 8 at N = 4096 visits more than 10^4 points; the 3-D N = 64 search fewer.
        let e = spectral_korobov_within(8, 4096, 10_000)
            .unwrap_err()
            .to_string();
        assert!(e.contains("budget") && e.contains("gen="), "{e}");
        assert!(spectral_korobov_within(3, 64, 100_000).is_ok());
    }

    /// The shifted lattice's periodogram (the exact kernel of
    /// src/spectrum/periodogram.rs) is N on the dual lattice and 0 elsewhere,
    /// as [`Rank1Spectrum`] says, at every ω with ‖ω‖∞ ≤ 40 in 2-D (987 points,
    /// Fibonacci and spectral) and ‖ω‖∞ ≤ 8 in 3-D.
    #[test]
    fn periodogram_is_n_on_the_dual_lattice_and_zero_elsewhere() {
        use crate::rng::stream;
        use crate::spectrum::periodogram::periodogram;
        for (dim, n, rule, k) in [
            (2, 987, Generator::Auto, 40),
            (2, 987, Generator::Spectral, 40),
            (2, 1000, Generator::Auto, 40),
            (3, 125, Generator::Spectral, 8),
        ] {
            let s = Rank1::new(dim, rule);
            let mut p = s.sample(n, &mut stream(0, "x", 0, 0)).unwrap();
            // A toroidal shift changes only the phase.
            for (c, x) in p.coords.iter_mut().enumerate() {
                *x = (*x + [0.137, 0.71, 0.402][c % dim]).fract();
            }
            let grid = periodogram(&p, k);
            let model = s.spectrum_model(n).unwrap();
            let mut omega = vec![0i64; dim];
            let mut on = 0;
            for idx in 0..grid.power.len() {
                grid.omega(idx, &mut omega);
                let want = if omega.iter().all(|&w| w == 0) {
                    n as f64
                } else {
                    model.mean_power(&omega)
                };
                on += usize::from(want > 0.0);
                assert!(
                    (grid.power[idx] - want).abs() < 1e-8 * n as f64,
                    "{}: {omega:?} {} vs {want}",
                    s.spec(),
                    grid.power[idx]
                );
            }
            // Beyond DC the window holds some dual vectors (λ₁ < k√d).
            assert!(on > 1, "{}", s.spec());
        }
    }
}
