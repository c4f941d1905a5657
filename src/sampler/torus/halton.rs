//! The Halton sequence: point i has coordinate j the radical inverse of i in
//! the j-th prime (Halton 1960), i = 0, 1, …, N − 1, unscrambled or
//! randomized by digit permutations or by nested uniform (Owen) scrambling.
//!
//! The radical inverse of i = Σ_k d_k b^k (digits d_k ∈ {0..b−1}) is
//! φ_b(i) = Σ_k d_k b^{−k−1}. Unscrambled, index 0 is the origin and the
//! points are those of `scipy.stats.qmc.Halton(d, scramble=False)`.
//!
//! Both scrambles write each coordinate with K(b) digits, the smallest K with
//! b^K > 2^52 (so the digits resolve the point to below an f64 ulp near 1),
//! permute them, and add a uniform tail U·b^{−K}. Permuting a finite digit
//! count, trailing zeros included, is what makes each scrambled point exactly
//! uniform: a permutation that fixed 0 would leave every point's trailing
//! digits 0 (point 0 the origin in every realization).
//!
//! - `permute`: an independent uniform permutation of {0..b−1} for each
//!   dimension and each digit position (random positional digit scrambling,
//!   Matoušek 1998 "On the L2-discrepancy for anchored boxes", §3), and an
//!   independent uniform tail per point. One permutation per base applied to
//!   every digit position would not make points uniform (point 0, all digits
//!   0, would sit at c/(b−1) for the one random digit c), so the permutation
//!   changes with the position.
//! - `owen`: nested uniform scrambling (Owen 1995, "Randomly permuted
//!   (t,m,s)-nets and (t,s)-sequences"): the permutation applied to digit k
//!   depends on the stream, the dimension, k and the digits d_0..d_{k−1}
//!   before it, through a hash (the approach of Laine & Karras 2011 and
//!   Burley 2020 in base 2); the tail depends on all K digits. The hash is
//!   the SplitMix64 finalizer (Steele, Lea & Flood 2014) of an injective
//!   code of (k, d_0..d_{k−1}), keyed by a 64-bit word drawn from the stream
//!   per dimension; the permutation is a Fisher–Yates shuffle driven by the
//!   SplitMix64 sequence from that hash.
//!
//! Both keep the stratification of each base: at N = b^m, the first m
//! digits of i run over all b^m words and a (nested) permutation maps them
//! one to one, so each interval [k/b^m, (k+1)/b^m) of the coordinate in
//! base b holds exactly one point.

use crate::Param;
use crate::domain::PointSet;
use crate::error::{Error, Result, excerpt};
use crate::rng::{Stream, permutation, uniform};
use crate::sampler::descriptor::{
    Cost, Descriptor, Dims, Family, Key, SlopeCheck, SlopeRule, TorusDescriptor,
};
use crate::sampler::{TorusSampler, check_positive};
use rand::Rng;

/// The first 16 primes, the bases of dimensions 1 to 16.
pub const PRIMES: [u64; 16] = [2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37, 41, 43, 47, 53];

/// The radical inverse φ_b(i) = Σ_k d_k b^{−k−1} of i = Σ_k d_k b^k: the
/// integer with the reversed digits over b^{digits}, one correctly rounded
/// division while b^{digits} ≤ 2^53 (every i < 2^52, hence every N a
/// sampler takes); digits past 64 bits of b^{digits} are added after, a few
/// ulps at most.
pub fn radical_inverse(mut i: u64, b: u64) -> f64 {
    debug_assert!(b >= 2);
    let (mut reversed, mut power) = (0u64, 1u64);
    while i > 0 {
        let Some(next) = power.checked_mul(b) else {
            break;
        };
        // reversed < power, so reversed·b + digit < next: no overflow.
        reversed = reversed * b + i % b;
        power = next;
        i /= b;
    }
    let head = reversed as f64 / power as f64;
    if i == 0 {
        head
    } else {
        head + radical_inverse(i, b) / power as f64
    }
}

/// K(b), the smallest digit count with b^K > 2^52, and b^K (≤ 2^52·b < 2^59).
pub const fn digit_count(b: u64) -> (usize, u64) {
    let (mut k, mut p) = (0, 1u64);
    while p <= 1 << 52 {
        p *= b;
        k += 1;
    }
    (k, p)
}

/// (M + tail)/b^K below 1: M the K scrambled digits as an integer, tail in [0, 1).
fn from_digits(m: u64, tail: f64, power: u64) -> f64 {
    let x = (m as f64 + tail) / power as f64;
    // Rounding may reach 1 when every digit is b − 1 and the tail is near 1.
    x.min(1.0 - f64::EPSILON / 2.0)
}

/// The SplitMix64 finalizer (Steele, Lea & Flood 2014; the mixer of
/// java.util.SplittableRandom): a bijection of u64 with full avalanche.
#[inline]
pub(crate) fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The SplitMix64 increment (2^64/φ, odd).
const GAMMA: u64 = 0x9e37_79b9_7f4a_7c15;

/// An integer in [0, bound) from a 64-bit word (Lemire's multiply-shift;
/// the bias, below bound/2^64 ≤ 2^-58, is far under anything measurable).
#[inline]
fn below_from(word: u64, bound: u64) -> u64 {
    ((u128::from(word) * u128::from(bound)) >> 64) as u64
}

/// π(d) for the permutation of {0..b−1} at node `node` of key `key`: a
/// Fisher–Yates shuffle driven by the SplitMix64 sequence from the hash.
#[inline(always)]
fn node_digit(key: u64, node: u64, b: u64, d: u64) -> u64 {
    let mut state = key ^ mix64(node);
    if b == 2 {
        state = state.wrapping_add(GAMMA);
        return d ^ (mix64(state) >> 63);
    }
    let mut perm = [0u8; 64];
    for (v, p) in perm.iter_mut().enumerate().take(b as usize) {
        *p = v as u8;
    }
    for i in (1..b as usize).rev() {
        state = state.wrapping_add(GAMMA);
        let j = below_from(mix64(state), i as u64 + 1) as usize;
        perm.swap(i, j);
    }
    u64::from(perm[d as usize])
}

/// The Owen-scrambled radical inverse of i in base b under `key`. The node
/// of digit k is (k << 52) | (i mod b^k), injective since i mod b^k < b^k ≤
/// 2^52 for k < K(b); the tail's node is 2^63 | (i mod b^K).
pub fn owen_radical_inverse(i: u64, b: u64, key: u64) -> f64 {
    // Bases 2 and 3 (the 2-D sets) with b and K(b) known to the compiler:
    // the digit loop's divisions become shifts and multiplications, and the
    // bits are those of the general case (integer arithmetic only).
    match b {
        2 => owen_in(i, 2, key, const { digit_count(2) }),
        3 => owen_in(i, 3, key, const { digit_count(3) }),
        _ => owen_in(i, b, key, digit_count(b)),
    }
}

#[inline(always)]
fn owen_in(i: u64, b: u64, key: u64, (digits, power): (usize, u64)) -> f64 {
    let (mut rem, mut prefix, mut weight, mut m) = (i, 0u64, 1u64, 0u64);
    for k in 0..digits {
        let d = rem % b;
        rem /= b;
        let node = ((k as u64) << 52) | prefix;
        m = m * b + node_digit(key, node, b, d);
        prefix += d * weight;
        weight *= b;
    }
    let tail_state = (key ^ mix64((1 << 63) | prefix)).wrapping_add(GAMMA);
    let tail = (mix64(tail_state) >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
    from_digits(m, tail, power)
}

/// The radical inverse of i in base b with digit k mapped by `perms[k]`
/// (K(b) permutations), plus `tail`·b^{−K}.
pub fn permuted_radical_inverse(i: u64, b: u64, perms: &[Vec<u8>], tail: f64) -> f64 {
    match b {
        2 => permuted_in(i, 2, perms, tail, const { digit_count(2) }),
        3 => permuted_in(i, 3, perms, tail, const { digit_count(3) }),
        _ => permuted_in(i, b, perms, tail, digit_count(b)),
    }
}

#[inline(always)]
fn permuted_in(i: u64, b: u64, perms: &[Vec<u8>], tail: f64, (digits, power): (usize, u64)) -> f64 {
    debug_assert_eq!(perms.len(), digits);
    let (mut rem, mut m) = (i, 0u64);
    for perm in perms {
        let d = rem % b;
        rem /= b;
        m = m * b + u64::from(perm[d as usize]);
    }
    from_digits(m, tail, power)
}

/// How the Halton sequence is randomized.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scramble {
    /// The plain radical inverses: deterministic.
    None,
    /// Random positional digit permutations per base, plus a uniform tail.
    Permute,
    /// Nested uniform scrambling in base b, plus a uniform tail.
    Owen,
}

impl Scramble {
    /// The key's value as written in a spec.
    pub fn as_str(self) -> &'static str {
        match self {
            Scramble::None => "none",
            Scramble::Permute => "permute",
            Scramble::Owen => "owen",
        }
    }
}

/// The Halton sequence in the first d primes, from index 0.
#[derive(Debug, Clone, Copy)]
pub struct Halton {
    /// The dimension d (≤ 16).
    pub dim: usize,
    /// The randomization.
    pub scramble: Scramble,
}

impl TorusSampler for Halton {
    fn name(&self) -> &'static str {
        DESCRIPTOR.name
    }
    fn spec(&self) -> String {
        match self.scramble {
            Scramble::Owen => format!("halton:dim={}", self.dim),
            s => format!("halton:dim={},scramble={}", self.dim, s.as_str()),
        }
    }
    fn dim(&self) -> usize {
        self.dim
    }
    fn check_n(&self, n: usize) -> Result<()> {
        check_positive(n)
    }
    fn sample(&self, n: usize, rng: &mut Stream) -> Result<PointSet> {
        self.check_n(n)?;
        let bases = &PRIMES[..self.dim];
        let mut p = PointSet::with_capacity(self.dim, n);
        match self.scramble {
            Scramble::None => {
                for i in 0..n as u64 {
                    p.coords
                        .extend(bases.iter().map(|&b| radical_inverse(i, b)));
                }
            }
            Scramble::Permute => {
                let perms: Vec<Vec<Vec<u8>>> = bases
                    .iter()
                    .map(|&b| {
                        (0..digit_count(b).0)
                            .map(|_| {
                                permutation(rng, b as usize)
                                    .into_iter()
                                    .map(|v| v as u8)
                                    .collect()
                            })
                            .collect()
                    })
                    .collect();
                for i in 0..n as u64 {
                    for (&b, perms) in bases.iter().zip(&perms) {
                        let tail = uniform(rng);
                        p.coords.push(permuted_radical_inverse(i, b, perms, tail));
                    }
                }
            }
            Scramble::Owen => {
                let keys: Vec<u64> = bases.iter().map(|_| rng.next_u64()).collect();
                for i in 0..n as u64 {
                    p.coords.extend(
                        bases
                            .iter()
                            .zip(&keys)
                            .map(|(&b, &key)| owen_radical_inverse(i, b, key)),
                    );
                }
            }
        }
        Ok(p)
    }
    fn deterministic(&self) -> bool {
        self.scramble == Scramble::None
    }
    fn homogeneous(&self) -> bool {
        false
    }
    fn nested_scramble(&self) -> std::result::Result<crate::sampler::NestedScramble, String> {
        Err(match self.scramble {
            Scramble::Owen => format!(
                "{} scrambles coordinate j in the j-th prime base (2, 3, ...); the Walsh \
                 prediction here takes base 2 for every coordinate",
                self.spec()
            ),
            _ => format!("{} is not a nested uniform scramble", self.spec()),
        })
    }
}

/// The shared slope check of the QMC samplers until issue 15's study.
pub(crate) const QMC_SLOPE: SlopeCheck = SlopeCheck {
    rule: SlopeRule::NotChecked,
    reason: "a QMC sampler: its rates are issue 15's study, not §7's profiles",
};

/// The registry entry.
pub const DESCRIPTOR: TorusDescriptor = Descriptor {
    name: "halton",
    summary: "Halton sequence (radical inverses in the first d primes, from index 0), d <= 16",
    keys: &[Key {
        name: "scramble",
        default: "owen",
        allowed: "none, permute (random digit permutations per base and digit position), \
                  owen (nested uniform scrambling in base b)",
    }],
    valid_n: "any N >= 1",
    dims: Dims::UpTo(PRIMES.len()),
    cost: Cost::Fast,
    family: Family::Qmc,
    cache: None,
    paper: None,
    slope: QMC_SLOPE,
    build: |spec, dim| {
        let text = spec.string("scramble", "owen")?;
        let scramble = match text.as_str() {
            "none" => Scramble::None,
            "permute" => Scramble::Permute,
            "owen" => Scramble::Owen,
            _ => {
                return Err(Error::param(
                    Param::sampler_key("halton", "scramble"),
                    excerpt(&text),
                    "one of none, permute, owen",
                ));
            }
        };
        Ok(Box::new(Halton { dim, scramble }))
    },
};

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn radical_inverses_are_the_reversed_digits() {
        // By hand: 11 = 1011₂ → 0.1101₂ = 13/16; 11 = 102₃ → 0.201₃ = 19/27;
        // 2^40 → 2^-41.
        assert_eq!(radical_inverse(11, 2), 13.0 / 16.0);
        assert_eq!(radical_inverse(11, 3), 19.0 / 27.0);
        assert_eq!(radical_inverse(0, 7), 0.0);
        assert_eq!(radical_inverse(1 << 40, 2), 2f64.powi(-41));
        // Past 64 bits of b^digits (53^12 > 2^64): still below 1, close to
        // the f64 sum of the digits' terms.
        let i = u64::MAX;
        let mut expect = 0.0;
        let (mut rem, mut w) = (i, 1.0 / 53.0);
        while rem > 0 {
            expect += (rem % 53) as f64 * w;
            rem /= 53;
            w /= 53.0;
        }
        let got = radical_inverse(i, 53);
        assert!((got - expect).abs() < 1e-15 && got < 1.0, "{got} {expect}");
    }

    #[test]
    fn digit_counts_resolve_below_an_ulp() {
        assert_eq!(digit_count(2), (53, 1 << 53));
        for b in PRIMES {
            let (k, p) = digit_count(b);
            assert!(p > 1 << 52 && p / b <= 1 << 52, "base {b}");
            assert_eq!(u64::pow(b, k as u32), p);
        }
    }

    #[test]
    fn bases_2_and_3_take_the_bits_of_the_general_digit_loop() {
        // Oracle: the same digit loops with b hidden from the compiler
        // (black_box), so that the divisions stay divisions: the
        // specialized paths must agree bit for bit, small and large i.
        use std::hint::black_box;
        let perms: Vec<Vec<u8>> = (0..digit_count(3).0)
            .map(|k| {
                if k % 2 == 0 {
                    vec![2, 0, 1]
                } else {
                    vec![1, 2, 0]
                }
            })
            .collect();
        let perms2: Vec<Vec<u8>> = (0..digit_count(2).0)
            .map(|k| vec![(k % 2) as u8, 1 - (k % 2) as u8])
            .collect();
        for key in [0u64, 0x1234_5678_9abc_def0, u64::MAX] {
            for i in (0..3000u64).chain([1 << 40, (1 << 52) - 1, 3u64.pow(32) + 7]) {
                for b in [2u64, 3] {
                    let hidden = black_box(b);
                    let general = owen_in(i, hidden, key, digit_count(hidden));
                    assert_eq!(
                        owen_radical_inverse(i, b, key).to_bits(),
                        general.to_bits(),
                        "b = {b}, i = {i}"
                    );
                    let p = if b == 2 { &perms2 } else { &perms };
                    let general = permuted_in(i, hidden, p, 0.25, digit_count(hidden));
                    assert_eq!(
                        permuted_radical_inverse(i, b, p, 0.25).to_bits(),
                        general.to_bits(),
                        "b = {b}, i = {i}"
                    );
                }
            }
        }
    }

    #[test]
    fn owen_scrambling_keeps_the_strata_of_its_base() {
        // At N = b^m the first m scrambled digits of i = 0..b^m − 1 are a
        // permutation of all words: the floors of x·b^m are 0..b^m − 1.
        for (b, m) in [(2u64, 10u32), (3, 6), (5, 4), (53, 2)] {
            let n = b.pow(m);
            let mut seen = vec![false; n as usize];
            for i in 0..n {
                let x = owen_radical_inverse(i, b, 0x1234_5678_9abc_def0);
                let cell = ((x * n as f64) as usize).min(n as usize - 1);
                assert!(!seen[cell], "base {b}: cell {cell} twice");
                seen[cell] = true;
            }
        }
    }
}
