//! Gain coefficients of a point set under nested uniform scrambling.
//!
//! Owen (1997, "Monte Carlo variance of scrambled net quadrature", SIAM J.
//! Numer. Anal. 34, eq. (3.3)–(3.5)): for a set x_1..x_N in [0,1)^d scrambled
//! by nested uniform scrambling in base b,
//!
//!   Var(I_N) = (1/N) Σ_{u≠∅} Σ_κ Γ_{u,κ} σ²_{u,κ},
//!
//! with the gain of the unscrambled set at the scale κ ∈ N^{|u|} on the
//! coordinates u
//!
//!   Γ_{u,κ} = 1/(N (b−1)^{|u|}) Σ_{i,i'} Π_{j∈u} [ b·1{x_ij, x_i'j share their
//!             first κ_j+1 base-b digits} − 1{… their first κ_j digits} ].
//!
//! White noise has E Γ = 1 (only the N diagonal terms survive). Expanding the
//! product over c ∈ {0,1}^u,
//!
//!   Γ_{u,κ} = 1/(N (b−1)^{|u|}) Σ_c Π_j (c_j ? b : −1) · S(κ + c),
//!
//! where S(l) = Σ_boxes n_box² over the b-adic boxes with l_j digits on each
//! coordinate j ∈ u (the others free). [`gains`] computes every S(l) exactly
//! in integers by counting points per digit prefix: for u = (j_1..j_k) and
//! each level tuple of the first k−1 coordinates, the points sorted by
//! (their prefixes there, the last coordinate's digits) put every box of
//! every level on j_k in one run, so one sweep counts all of them. Each Γ is
//! an exact rational: an integer numerator over N (b−1)^{|u|}.
//! [`gains_by_pairs`] is the O(N²) pair count straight from the definition,
//! with digits by an independent long division: the test oracle.
//!
//! Digits are those of the exact value of each f64: x = M·2^−e, and the
//! first L base-b digits are floor(b^L M / 2^e), in integers.

use crate::error::{Error, Param, Result};

/// The largest dimension [`gains`] takes.
pub const MAX_DIM: usize = 4;

/// The largest base.
pub const MAX_BASE: u64 = 256;

/// The deepest level `depth` allowed in base `b`: the largest D with
/// b^D ≤ 2^32 (32 for b = 2, 20 for b = 3), so that every prefix fits 32 bits.
pub fn max_depth(b: u64) -> usize {
    let mut d = 0;
    let mut p: u64 = 1;
    while p.saturating_mul(b) <= 1 << 32 {
        p *= b;
        d += 1;
    }
    d
}

/// The gain coefficients Γ_{u,κ} of one point set: every non-empty
/// u ⊆ {1..d}, every κ with each κ_j < depth.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Gains {
    /// The base b.
    pub base: u64,
    /// The dimension d.
    pub dim: usize,
    /// The number of levels per coordinate: κ_j ∈ 0..depth.
    pub depth: usize,
    /// The number of points N.
    pub n: usize,
    /// The subsets u, 0-based coordinates in increasing order, ordered by
    /// size and then lexicographically ({1}, {2}, …, {1,2}, {1,3}, …).
    pub subsets: Vec<Vec<usize>>,
    /// Per subset, the numerators of Γ_{u,κ} over [`Gains::denominator`],
    /// κ in row-major order (κ of u's first coordinate slowest):
    /// depth^{|u|} values.
    pub numerators: Vec<Vec<i128>>,
}

impl Gains {
    /// The common denominator N (b−1)^{|u|} of the gains on `subset`.
    pub fn denominator(&self, subset: usize) -> i128 {
        self.n as i128 * (self.base as i128 - 1).pow(self.subsets[subset].len() as u32)
    }

    /// The index of κ in the numerators of a subset of size `kappa.len()`.
    fn index(&self, kappa: &[usize]) -> usize {
        kappa.iter().fold(0, |acc, &k| {
            assert!(k < self.depth, "κ_j = {k} beyond depth {}", self.depth);
            acc * self.depth + k
        })
    }

    /// The position of the subset `u` (0-based coordinates, increasing).
    pub fn subset_index(&self, u: &[usize]) -> Option<usize> {
        self.subsets.iter().position(|s| s == u)
    }

    /// The numerator of Γ_{u,κ} (subset by its index; κ one entry per
    /// coordinate of u, each below depth).
    pub fn numerator(&self, subset: usize, kappa: &[usize]) -> i128 {
        assert_eq!(kappa.len(), self.subsets[subset].len());
        self.numerators[subset][self.index(kappa)]
    }

    /// Γ_{u,κ} as an f64.
    pub fn gain(&self, subset: usize, kappa: &[usize]) -> f64 {
        self.numerator(subset, kappa) as f64 / self.denominator(subset) as f64
    }

    /// Every κ of a subset of size `k`, in the numerators' order.
    pub fn kappas(&self, k: usize) -> Vec<Vec<usize>> {
        let total = self.depth.pow(k as u32);
        (0..total)
            .map(|mut i| {
                let mut kappa = vec![0; k];
                for slot in kappa.iter_mut().rev() {
                    *slot = i % self.depth;
                    i /= self.depth;
                }
                kappa
            })
            .collect()
    }
}

/// The non-empty subsets of {0..d−1}, by size then lexicographically.
pub fn subsets(dim: usize) -> Vec<Vec<usize>> {
    let mut all: Vec<Vec<usize>> = (1u32..1 << dim)
        .map(|mask| (0..dim).filter(|&j| mask >> j & 1 == 1).collect())
        .collect();
    all.sort_by(|a, b| a.len().cmp(&b.len()).then_with(|| a.cmp(b)));
    all
}

/// x ∈ [0,1) as M·2^−e exactly (M < 2^53).
fn mantissa(x: f64) -> (u64, u32) {
    if x == 0.0 {
        return (0, 0);
    }
    let bits = x.to_bits();
    let exp = ((bits >> 52) & 0x7ff) as u32;
    let frac = bits & ((1 << 52) - 1);
    if exp == 0 {
        (frac, 1074)
    } else {
        (frac | 1 << 52, 1075 - exp)
    }
}

/// floor(p·x) for x ∈ [0,1) and an integer p ≤ 2^32, exactly.
fn floor_times(x: f64, p: u64) -> u64 {
    let (m, e) = mantissa(x);
    if e >= 128 {
        // x < 2^−75: p·x < 2^−43.
        return 0;
    }
    ((m as u128 * p as u128) >> e) as u64
}

/// Checks the arguments shared by [`gains`] and [`gains_by_pairs`].
fn check(points: &[f64], dim: usize, b: u64, depth: usize) -> Result<usize> {
    if dim == 0 || dim > MAX_DIM {
        return Err(Error::param(
            Param::Dim,
            dim,
            format!("from 1 to {MAX_DIM} for gain coefficients"),
        ));
    }
    if !(2..=MAX_BASE).contains(&b) {
        return Err(Error::param(
            Param::Other("base".into()),
            b,
            format!("a whole number from 2 to {MAX_BASE}"),
        ));
    }
    let cap = max_depth(b);
    if depth == 0 || depth > cap {
        return Err(Error::param(
            Param::Other("depth".into()),
            depth,
            format!("from 1 to {cap} in base {b} (b^depth ≤ 2^32)"),
        ));
    }
    if !points.len().is_multiple_of(dim) {
        return Err(Error::param(
            Param::Input,
            points.len(),
            format!("a whole number of points of {dim} coordinates"),
        ));
    }
    let n = points.len() / dim;
    if n == 0 {
        return Err(Error::param(Param::N, 0, "at least one point"));
    }
    if let Some(i) = points.iter().position(|x| !(*x >= 0.0 && *x < 1.0)) {
        return Err(Error::param(
            Param::Input,
            format!(
                "point {} coordinate {} = {}",
                i / dim,
                i % dim + 1,
                points[i]
            ),
            "coordinates in [0, 1)",
        ));
    }
    Ok(n)
}

/// Γ from S over the 2^k corners: S is indexed by level tuples in
/// 0..=depth per coordinate, row-major.
fn from_sums(s: &[u64], k: usize, depth: usize, b: u64) -> Vec<i128> {
    let side = depth + 1;
    let total = depth.pow(k as u32);
    let mut out = Vec::with_capacity(total);
    let mut kappa = vec![0usize; k];
    for mut i in 0..total {
        for slot in kappa.iter_mut().rev() {
            *slot = i % depth;
            i /= depth;
        }
        let mut sum: i128 = 0;
        for c in 0u32..1 << k {
            let mut idx = 0;
            let mut w: i128 = 1;
            for (j, &kj) in kappa.iter().enumerate() {
                let cj = (c >> (k - 1 - j)) & 1;
                idx = idx * side + kj + cj as usize;
                w *= if cj == 1 { b as i128 } else { -1 };
            }
            sum += w * s[idx] as i128;
        }
        out.push(sum);
    }
    out
}

/// Every gain coefficient Γ_{u,κ} of the set `points` (N points of `dim`
/// coordinates each, in [0,1)) in base `b`, for every u ⊆ {1..d} and κ with
/// each κ_j < `depth`, by prefix counts (see the module doc):
/// O(N·d·depth^{|u|}·log N) for the largest u.
pub fn gains(points: &[f64], dim: usize, b: u64, depth: usize) -> Result<Gains> {
    let n = check(points, dim, b, depth)?;
    let subs = subsets(dim);
    let side = depth + 1;
    // Memory: the D-digit prefixes (N·d u64), one sort key per point (u128),
    // the sums S and the numerators of the largest subset.
    let levels = (side as f64).powi(dim as i32);
    crate::budget::check_memory(
        Param::N,
        n,
        n as f64 * (8.0 * dim as f64 + 16.0) + levels * 24.0,
        &format!("the gain coefficients of N points in d = {dim} to depth {depth}"),
    )?;
    let log_n = (n as f64).log2().max(1.0);
    crate::budget::check_work(
        Param::N,
        n,
        subs.iter()
            .map(|u| (side as f64).powi(u.len() as i32 - 1) * n as f64 * (log_n + side as f64))
            .sum(),
        "the gain coefficients' prefix counts",
    )?;
    // The full-depth prefixes P = floor(b^D x): the prefix of length l is
    // floor(P / b^{D−l}) (floor(floor(y)/q) = floor(y/q) for integer q).
    let pow: Vec<u64> = (0..=depth).map(|l| b.pow(l as u32)).collect();
    let full: Vec<u64> = points.iter().map(|&x| floor_times(x, pow[depth])).collect();
    let mut keys: Vec<(u128, u64)> = Vec::with_capacity(n);
    let mut numerators = Vec::with_capacity(subs.len());
    for u in &subs {
        let k = u.len();
        let last = u[k - 1];
        let heads = &u[..k - 1];
        let mut s = vec![0u64; side.pow(k as u32)];
        let outer = side.pow(heads.len() as u32);
        let mut run = vec![0u64; side];
        let mut head_levels = vec![0usize; heads.len()];
        for h in 0..outer {
            let mut r = h;
            for slot in head_levels.iter_mut().rev() {
                *slot = r % side;
                r /= side;
            }
            keys.clear();
            for i in 0..n {
                let mut key: u128 = 0;
                for (&j, &l) in heads.iter().zip(&head_levels) {
                    key = key << 32 | (full[i * dim + j] / pow[depth - l]) as u128;
                }
                keys.push((key, full[i * dim + last]));
            }
            keys.sort_unstable();
            // Sweep: run[l] counts the current box at level l on `last`;
            // consecutive keys stay in one box at level l iff the heads
            // agree and the last prefixes of length l agree.
            let base = h * side;
            run.iter_mut().for_each(|r| *r = 1);
            for w in keys.windows(2) {
                let (a, c) = (w[0], w[1]);
                let shared = if a.0 != c.0 {
                    None
                } else {
                    // Longest l with a.1 / b^{D−l} == c.1 / b^{D−l}.
                    let mut l = depth;
                    while a.1 / pow[depth - l] != c.1 / pow[depth - l] {
                        l -= 1;
                    }
                    Some(l)
                };
                for (l, r) in run.iter_mut().enumerate() {
                    if shared.is_some_and(|sh| l <= sh) {
                        *r += 1;
                    } else {
                        s[base + l] += *r * *r;
                        *r = 1;
                    }
                }
            }
            for (l, r) in run.iter().enumerate() {
                s[base + l] += r * r;
            }
        }
        numerators.push(from_sums(&s, k, depth, b));
    }
    Ok(Gains {
        base: b,
        dim,
        depth,
        n,
        subsets: subs,
        numerators,
    })
}

/// The first `depth` base-b digits of x ∈ [0,1) by long division of its
/// exact value M/2^e, one digit at a time: d_1 = floor(b·r/2^e), r ← b·r mod
/// 2^e, starting from r = M. Independent of [`floor_times`].
fn digits(x: f64, b: u64, depth: usize) -> Vec<u64> {
    let (m, e) = mantissa(x);
    if m == 0 || e >= 100 {
        // x < 2^−47 ≤ b^−depth (b^depth ≤ 2^32): every digit kept is 0.
        return vec![0; depth];
    }
    let mut r = m as u128;
    let mask = (1u128 << e) - 1;
    (0..depth)
        .map(|_| {
            let t = r * b as u128;
            r = t & mask;
            (t >> e) as u64
        })
        .collect()
}

/// The gain coefficients straight from the definition: for every ordered
/// pair (i, i'), the product over j ∈ u of b·1{share κ_j+1 digits} −
/// 1{share κ_j digits}, summed: O(N²·(depth+1)^d). The oracle of [`gains`].
pub fn gains_by_pairs(points: &[f64], dim: usize, b: u64, depth: usize) -> Result<Gains> {
    let n = check(points, dim, b, depth)?;
    crate::budget::check_work(
        Param::N,
        n,
        (n as f64).powi(2) * ((depth + 1) as f64).powi(dim as i32),
        "the gain coefficients' pair count",
    )?;
    let subs = subsets(dim);
    let digs: Vec<Vec<u64>> = points.iter().map(|&x| digits(x, b, depth)).collect();
    let mut numerators: Vec<Vec<i128>> = subs
        .iter()
        .map(|u| vec![0; depth.pow(u.len() as u32)])
        .collect();
    let bi = b as i128;
    let mut shared = vec![0usize; dim];
    for i in 0..n {
        for i2 in 0..n {
            for (j, s) in shared.iter_mut().enumerate() {
                let (p, q) = (&digs[i * dim + j], &digs[i2 * dim + j]);
                *s = p.iter().zip(q).take_while(|(x, y)| x == y).count();
            }
            for (u, num) in subs.iter().zip(numerators.iter_mut()) {
                for (idx, slot) in num.iter_mut().enumerate() {
                    let mut r = idx;
                    let mut prod: i128 = 1;
                    for &j in u.iter().rev() {
                        let kj = r % depth;
                        r /= depth;
                        let one = |l: usize| i128::from(shared[j] >= l);
                        prod *= bi * one(kj + 1) - one(kj);
                        if prod == 0 {
                            break;
                        }
                    }
                    *slot += prod;
                }
            }
        }
    }
    Ok(Gains {
        base: b,
        dim,
        depth,
        n,
        subsets: subs,
        numerators,
    })
}

/// Per coordinate j, Σ n² over the b-adic intervals of `depth` digits on
/// coordinate j, n the points in each: the ordered pairs (i, i′), i = i′
/// included, whose j-th coordinates share their first `depth` digits. It
/// is N exactly when those prefixes are distinct. The Walsh prediction
/// bounds the gains beyond the depth computed by it
/// ([`crate::variance::walsh`]): a pair contributes to Γ_{u,κ} only if it
/// shares κ_j digits on every j ∈ u, so |Γ_{u,κ}| ≤ S_j/N when κ_j ≥ depth.
pub fn coincidences(points: &[f64], dim: usize, b: u64, depth: usize) -> Result<Vec<u64>> {
    let n = check(points, dim, b, depth)?;
    let p = b.pow(depth as u32);
    let mut prefixes = vec![0u64; n];
    Ok((0..dim)
        .map(|j| {
            for (i, slot) in prefixes.iter_mut().enumerate() {
                *slot = floor_times(points[i * dim + j], p);
            }
            prefixes.sort_unstable();
            prefixes
                .chunk_by(|a, c| a == c)
                .map(|run| (run.len() as u64).pow(2))
                .sum()
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// floor(b^L x) against digits by hand: 0.75 = 0.11₂ = 0.2012…₃
    /// (0.75·3 = 2.25, 0.25·3 = 0.75, 0.75·3 = 2.25, …: 0.202020…₃).
    #[test]
    fn digits_by_hand() {
        assert_eq!(floor_times(0.75, 4), 3);
        assert_eq!(floor_times(0.75, 8), 6);
        assert_eq!(digits(0.75, 3, 4), vec![2, 0, 2, 0]);
        assert_eq!(floor_times(0.75, 81), 2 * 27 + 2 * 3);
        // 1/3 in f64 is just below 1/3: 0.0222…₃ at every depth kept.
        assert_eq!(digits(1.0 / 3.0, 3, 3), vec![0, 2, 2]);
        assert_eq!(floor_times(1.0 / 3.0, 27), 8);
        assert_eq!(digits(f64::MIN_POSITIVE, 2, 3), vec![0, 0, 0]);
        assert_eq!(max_depth(2), 32);
        assert_eq!(max_depth(3), 20);
    }
}
