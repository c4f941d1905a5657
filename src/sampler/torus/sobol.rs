//! Sobol' points with the Joe–Kuo direction numbers, unscrambled, digitally
//! shifted or Owen-scrambled (issue 15).
//!
//! **The net.** Coordinate j of point i is the 32-bit word
//! x_j(i) = ⊕_k g_k(i) V_{j,k}, g(i) = i ⊕ ⌊i/2⌋ (the Gray code of i, the
//! order of Antonov–Saleev and of `scipy.stats.qmc.Sobol`, so point 0 is the
//! origin), with the direction words V_{j,k} = m_{j,k} 2^(32−k), k = 1..32,
//! i.e. the direction numbers v_{j,k} = m_{j,k}/2^k [Sobol67, JoeKuo08 §2]:
//! dimension 1 has every m_k = 1 (the van der Corput sequence); dimension
//! j ≥ 2 has the degree s, the coefficients a and the first s of m of line j
//! of the table, and for k > s
//! m_k = 2a_1 m_{k−1} ⊕ 4a_2 m_{k−2} ⊕ … ⊕ 2^(s−1) a_(s−1) m_{k−s+1} ⊕ 2^s m_{k−s} ⊕ m_{k−s},
//! with a_1 the highest of the s − 1 bits of a [JoeKuo08 eq. (2)]. The point
//! is x_j(i)/2^32, exactly `scipy.stats.qmc.Sobol(d, scramble=False)`'s. At
//! N = 2^m the first N points are a (t, m, d)-net in base 2; dimensions 1
//! and 2 alone are a (0, m, 2)-net: every elementary interval
//! [a/2^p, (a+1)/2^p) × [b/2^q, (b+1)/2^q) with p + q = m holds one point.
//!
//! **Scrambling** (`scramble=`), randomness from the stream, drawn before
//! any point (so a realization is a function of its stream alone):
//! - `none`: the net itself, deterministic.
//! - `xor`: a random digital shift [Owen03 §3]: coordinate j of every point
//!   is x_j(i) ⊕ c_j, one uniform 32-bit word c_j per dimension. Each point
//!   is uniform on the grid 2^-32 Z ∩ [0, 1).
//! - `owen` (the default): nested uniform scrambling in base 2 [Owen95]:
//!   digit k of a coordinate is flipped by a bit that depends on the
//!   dimension's seed and on all the digits above k, computed as in
//!   [LaineKarras11, Burley20]: reverse the word's bits (digit k becomes bit
//!   k − 1), apply a hash in which bit b of the output is bit b of the input
//!   flipped by a function of the bits below b only (odd multiplications,
//!   additions, and x ⊕ x·c with c even), and reverse back. The hash is
//!   Vegdahl's improved Laine–Karras hash [Vegdahl21] (the one Blender
//!   Cycles uses), seeded by one uniform 32-bit word per dimension from the
//!   stream. Below the 32 scrambled digits the point gets 21 more uniform
//!   bits (the digits Owen's scrambling would flip below 2^-32, all of whose
//!   prefixes are distinct once N ≤ 2^32), a SplitMix64 hash [Steele14] of
//!   the dimension's second stream word and x_j(i), so each point is uniform
//!   on 2^-53 Z ∩ [0, 1) (the resolution of [`crate::rng::uniform`]).
//!
//! Both scramblings are bijections of the 32-bit words that keep every
//! elementary interval's count, so the net property of the points survives
//! (the tests check it for dimensions 1–2 at N = 2^m, m ≤ 10). Neither is a
//! toroidal shift: the scrambled sets are not homogeneous (§3.1), and the
//! unscrambled one is a fixed pattern.
//!
//! **Cost.** O(N d) word operations, the Gray-code update one XOR per
//! coordinate; Owen scrambling adds two bit reversals, five multiply-adds
//! and a SplitMix64 finalizer per coordinate. N may be any count up to 2^32
//! (the registry caps it at [`crate::sampler::MAX_N`]); d up to
//! [`MAX_DIM`] = 64, the dimensions the shipped table holds.
//!
//! **The table** `sobol/new-joe-kuo-6.21201-d64.txt` is the first 64 lines
//! (the header and dimensions 2 to 64) of `new-joe-kuo-6.21201`, S. Joe and
//! F. Y. Kuo's direction numbers for 21201 dimensions (search criterion
//! D(6), [JoeKuo08]), published at web.maths.unsw.edu.au/~fkuo/sobol/; the
//! bytes were taken from the copy Apache Commons Math ships
//! (`commons-math-legacy/src/main/resources/assets/org/apache/commons/math4/legacy/random/new-joe-kuo-6.21201`,
//! 21201 lines, sha256 68eedd2a4e3b659b9695e7aff0f8ac68718bcf620730fc3d3a8c65df2a067441),
//! whose first 64 lines are byte-identical to its older `new-joe-kuo-6.1000`
//! (sha256 of the 64 lines: 6751a7a9cb1817358b9bb6bc3ff40822df7c1961f1b5d2a2f5bd1cdf7591c8fd).
//! Licence (BSD-style, Kuo and Joe 2008): `sobol/LICENCE-joe-kuo.txt`.
//!
//! References: [Sobol67] I. M. Sobol', "On the distribution of points in a
//! cube and the approximate evaluation of integrals", USSR Comput. Math.
//! Math. Phys. 7 (1967). [JoeKuo08] S. Joe, F. Y. Kuo, "Constructing Sobol
//! sequences with better two-dimensional projections", SIAM J. Sci. Comput.
//! 30 (2008). [Owen95] A. B. Owen, "Randomly permuted (t,m,s)-nets and
//! (t,s)-sequences" (1995). [Owen03] A. B. Owen, "Variance with alternative
//! scramblings of digital nets", ACM TOMACS 13 (2003). [LaineKarras11] S.
//! Laine, T. Karras, "Stratified sampling for stochastic transparency", EGSR
//! 2011. [Burley20] B. Burley, "Practical hash-based Owen scrambling", JCGT
//! 9(4) (2020). [Vegdahl21] N. Vegdahl, "Building a better LK hash" (2021,
//! psychopath.io). [Steele14] G. Steele, D. Lea, C. Flood, "Fast splittable
//! pseudorandom number generators", OOPSLA 2014.

use std::sync::OnceLock;

use crate::domain::PointSet;
use crate::error::{Error, Param, Result};
use crate::rng::Stream;
use crate::sampler::descriptor::{
    Cost, Descriptor, Dims, Family, Key, SlopeCheck, SlopeRule, TorusDescriptor,
};
use crate::sampler::{TorusSampler, check_positive};
use rand::Rng;

/// The published table's first 64 lines: the header `d s a m_i` and one
/// line `d s a m_1 … m_s` for each dimension d from 2 to 64.
pub const TABLE_TEXT: &str = include_str!("sobol/new-joe-kuo-6.21201-d64.txt");

/// The highest dimension the shipped table gives.
pub const MAX_DIM: usize = 64;

/// Digits of a point's integer part (words of 32 bits).
pub const BITS: usize = 32;

/// The largest N the construction supports: 2^32 distinct indices.
pub const MAX_POINTS: u64 = 1 << 32;

/// One line of the direction-number table: a dimension's primitive
/// polynomial x^s + a_1 x^(s−1) + … + a_(s−1) x + 1 (a's bits, a_1 highest)
/// and its initial direction numbers m_1..m_s (m_k odd, m_k < 2^k).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Polynomial {
    /// The dimension d of the line (2..=64).
    pub d: usize,
    /// The degree s.
    pub s: u32,
    /// The inner coefficients a_1 … a_(s−1) as an (s−1)-bit integer.
    pub a: u32,
    /// The initial direction numbers m_1 … m_s.
    pub m: Vec<u32>,
}

/// Parses the table's text: the header line, then `d s a m_1 … m_s` per
/// line, checking what the construction needs (consecutive d from 2, s ≥ 1,
/// a < 2^(s−1), s values of m, each odd and below 2^k).
pub fn parse_table(text: &str) -> std::result::Result<Vec<Polynomial>, String> {
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or("").split_whitespace().collect();
    if header != ["d", "s", "a", "m_i"] {
        return Err(format!("header {header:?} is not `d s a m_i`"));
    }
    let mut out = Vec::new();
    for (row, line) in lines.enumerate() {
        let fields = line
            .split_whitespace()
            .map(str::parse::<u32>)
            .collect::<std::result::Result<Vec<u32>, _>>()
            .map_err(|e| format!("line {}: {e}", row + 2))?;
        let [d, s, a, m @ ..] = fields.as_slice() else {
            return Err(format!("line {}: fewer than 4 fields", row + 2));
        };
        let ok = *d as usize == row + 2
            && (1..=31).contains(s)
            && *a < 1 << (s - 1)
            && m.len() == *s as usize
            && m.iter()
                .enumerate()
                .all(|(k, &mk)| mk % 2 == 1 && mk < 1 << (k + 1));
        if !ok {
            return Err(format!("line {}: `{line}` is not a valid entry", row + 2));
        }
        out.push(Polynomial {
            d: *d as usize,
            s: *s,
            a: *a,
            m: m.to_vec(),
        });
    }
    Ok(out)
}

/// The parsed table, dimensions 2 to [`MAX_DIM`] (index d − 2). The text
/// is compiled in and its parse is checked by the tests, so a failure here
/// is a corrupted build, not bad input.
pub fn table() -> &'static [Polynomial] {
    static TABLE: OnceLock<Vec<Polynomial>> = OnceLock::new();
    TABLE.get_or_init(|| parse_table(TABLE_TEXT).expect("the shipped Joe–Kuo table parses"))
}

/// The 32 direction words V_k = m_k 2^(32−k), k = 1..32 (index k − 1), of
/// dimension `d` (1-based, 1..=[`MAX_DIM`]), by the recurrence in the word
/// form of [JoeKuo08]: V_k = V_(k−s) ⊕ (V_(k−s) ≫ s) ⊕ ⊕_(i<s) a_i V_(k−i).
pub fn direction_words(d: usize) -> [u32; BITS] {
    let mut v = [0u32; BITS];
    if d == 1 {
        for (k, w) in v.iter_mut().enumerate() {
            *w = 1 << (31 - k);
        }
        return v;
    }
    let p = &table()[d - 2];
    let s = p.s as usize;
    for (k, (w, &m)) in v.iter_mut().zip(&p.m).enumerate() {
        *w = m << (31 - k);
    }
    for k in s..BITS {
        let mut w = v[k - s] ^ (v[k - s] >> s);
        for i in 1..s {
            if (p.a >> (s - 1 - i)) & 1 == 1 {
                w ^= v[k - i];
            }
        }
        v[k] = w;
    }
    v
}

/// How the net is randomized (`scramble=`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scramble {
    /// The net itself.
    None,
    /// A random digital shift: one uniform 32-bit word per dimension.
    Xor,
    /// Hash-based nested uniform (Owen) scrambling, with a uniform tail.
    Owen,
}

impl Scramble {
    /// The key's value.
    pub fn name(self) -> &'static str {
        match self {
            Scramble::None => "none",
            Scramble::Xor => "xor",
            Scramble::Owen => "owen",
        }
    }

    /// Parses the key's value.
    pub fn parse(text: &str) -> Result<Scramble> {
        match text {
            "none" => Ok(Scramble::None),
            "xor" => Ok(Scramble::Xor),
            "owen" => Ok(Scramble::Owen),
            _ => Err(Error::param(
                Param::sampler_key("sobol", "scramble"),
                crate::error::excerpt(text),
                "none, xor or owen",
            )),
        }
    }
}

/// Vegdahl's improved Laine–Karras hash [Vegdahl21] of a bit-reversed word:
/// bit b of the result is bit b of `x` flipped by a function of `seed` and
/// of the bits of `x` below b (each step is triangular with unit diagonal:
/// x ⊕ x·c with c even, + seed, × an odd number), so it is a bijection of
/// the words and, read with reversed bits, a nested scramble.
#[inline]
pub fn lk_hash(mut x: u32, seed: u32) -> u32 {
    x ^= x.wrapping_mul(0x3d20_adea);
    x = x.wrapping_add(seed);
    x = x.wrapping_mul((seed >> 16) | 1);
    x ^= x.wrapping_mul(0x0552_6c56);
    x ^= x.wrapping_mul(0x53a2_2864);
    x
}

/// Nested uniform scrambling of a 32-bit word [Burley20 §4]: digit k
/// (weight 2^-k) flipped by a bit that depends on `seed` and digits 1..k−1.
#[inline]
pub fn owen_scramble(x: u32, seed: u32) -> u32 {
    lk_hash(x.reverse_bits(), seed).reverse_bits()
}

/// SplitMix64's output function [Steele14] of the Weyl state `key + x γ`.
#[inline]
fn splitmix64(key: u64, x: u64) -> u64 {
    let mut z = key.wrapping_add(x.wrapping_mul(0x9e37_79b9_7f4a_7c15));
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The Owen-scrambled word `scrambled` (of the unscrambled word `x`) with
/// 21 hashed uniform bits below it, as a point of 2^-53 Z ∩ [0, 1).
#[inline]
fn with_tail(scrambled: u32, x: u32, tail_key: u64) -> f64 {
    let tail = splitmix64(tail_key, u64::from(x)) >> 43;
    ((u64::from(scrambled) << 21) | tail) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// Sobol' points in dimension `dim`, randomized by `scramble`.
#[derive(Debug, Clone)]
pub struct Sobol {
    dim: usize,
    scramble: Scramble,
    /// The direction words of dimensions 1..=dim.
    v: Vec<[u32; BITS]>,
}

impl Sobol {
    /// The sampler in dimension `dim` (1..=[`MAX_DIM`]).
    pub fn new(dim: usize, scramble: Scramble) -> Result<Sobol> {
        if dim == 0 || dim > MAX_DIM {
            return Err(Error::param(
                Param::Dim,
                dim,
                format!("sobol is implemented in d = 1 to {MAX_DIM} (the Joe–Kuo table shipped)"),
            ));
        }
        Ok(Sobol {
            dim,
            scramble,
            v: (1..=dim).map(direction_words).collect(),
        })
    }

    /// Its randomization.
    pub fn scramble(&self) -> Scramble {
        self.scramble
    }

    /// The unscrambled words x_j(i) of the first `n` points, point-major
    /// (n·d words): the Gray-code recurrence x(i) = x(i−1) ⊕ V_(ctz i + 1).
    pub fn words(&self, n: usize) -> Result<Vec<u32>> {
        self.check(n)?;
        let mut out = Vec::with_capacity(n * self.dim);
        let mut x = vec![0u32; self.dim];
        for i in 0..n {
            if i > 0 {
                let k = i.trailing_zeros() as usize;
                for (xj, vj) in x.iter_mut().zip(&self.v) {
                    *xj ^= vj[k];
                }
            }
            out.extend_from_slice(&x);
        }
        Ok(out)
    }

    fn check(&self, n: usize) -> Result<()> {
        if n as u64 > MAX_POINTS {
            return Err(Error::param(
                Param::N,
                n,
                "sobol makes at most 2^32 points (32-bit indices)",
            ));
        }
        check_positive(n)
    }
}

impl TorusSampler for Sobol {
    fn name(&self) -> &'static str {
        DESCRIPTOR.name
    }
    fn spec(&self) -> String {
        format!("sobol:dim={},scramble={}", self.dim, self.scramble.name())
    }
    fn dim(&self) -> usize {
        self.dim
    }
    fn check_n(&self, n: usize) -> Result<()> {
        self.check(n)
    }
    fn sample(&self, n: usize, rng: &mut Stream) -> Result<PointSet> {
        self.check(n)?;
        // The randomization first, dimension by dimension: a (32-bit seed,
        // 64-bit tail key) pair per dimension for owen, a 32-bit shift for
        // xor (the low half of one word each).
        let keys: Vec<(u32, u64)> = match self.scramble {
            Scramble::None => Vec::new(),
            Scramble::Xor => (0..self.dim).map(|_| (rng.next_u64() as u32, 0)).collect(),
            Scramble::Owen => (0..self.dim)
                .map(|_| (rng.next_u64() as u32, rng.next_u64()))
                .collect(),
        };
        let words = self.words(n)?;
        let scale = 1.0 / (1u64 << 32) as f64;
        let mut p = PointSet::with_capacity(self.dim, n);
        match self.scramble {
            Scramble::None => p.coords.extend(words.iter().map(|&x| f64::from(x) * scale)),
            Scramble::Xor => p.coords.extend(
                words
                    .chunks_exact(self.dim)
                    .flat_map(|pt| pt.iter().zip(&keys).map(|(&x, &(c, _))| x ^ c))
                    .map(|x| f64::from(x) * scale),
            ),
            Scramble::Owen => p.coords.extend(words.chunks_exact(self.dim).flat_map(|pt| {
                pt.iter()
                    .zip(&keys)
                    .map(|(&x, &(seed, tail))| with_tail(owen_scramble(x, seed), x, tail))
            })),
        }
        Ok(p)
    }
    fn deterministic(&self) -> bool {
        self.scramble == Scramble::None
    }
    fn homogeneous(&self) -> bool {
        // Neither a digital shift nor a nested scramble is a toroidal
        // translation: the scrambled sets keep the net's strata.
        false
    }
    fn nested_scramble(&self) -> std::result::Result<crate::sampler::NestedScramble, String> {
        match self.scramble {
            // The 32 scrambled digits and the hashed tail below them are a
            // nested scramble of the net's words (whose digits below 2^-32
            // are 0) to 53 digits.
            Scramble::Owen => Ok(crate::sampler::NestedScramble {
                base: 2,
                unscrambled: std::sync::Arc::new(
                    Sobol::new(self.dim, Scramble::None).map_err(|e| e.to_string())?,
                ),
            }),
            Scramble::Xor => Err(format!(
                "{} is a random digital shift, not a nested uniform scramble (use scramble=owen)",
                self.spec()
            )),
            Scramble::None => Err(format!(
                "{} is not scrambled (use scramble=owen, or --scramble owen to scramble it)",
                self.spec()
            )),
        }
    }
}

/// The registry entry.
pub const DESCRIPTOR: TorusDescriptor = Descriptor {
    name: "sobol",
    summary: "Sobol' points (Joe & Kuo 2008 direction numbers, Gray-code order from the origin), scrambled by hash-based Owen scrambling (Burley 2020)",
    keys: &[Key {
        name: "scramble",
        default: "owen",
        allowed: "none (the net, = scipy's scramble=False), xor (random digital shift) or owen (nested uniform scrambling)",
    }],
    valid_n: "any N >= 1 (a (t,m,d)-net at N = 2^m)",
    dims: Dims::UpTo(MAX_DIM),
    cost: Cost::Fast,
    family: Family::Qmc,
    cache: None,
    paper: None,
    slope: SlopeCheck {
        rule: SlopeRule::NotChecked,
        reason: "no §7 profile: Sobol's spectrum is Walsh-structured and anisotropic; its rates are issue 15's study",
    },
    build: |spec, dim| {
        let scramble = Scramble::parse(&spec.string("scramble", "owen")?)?;
        Ok(Box::new(Sobol::new(dim, scramble)?))
    },
};

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    /// Lines of `new-joe-kuo-6.21201` as published (with the file's
    /// trailing space): its header, its first nine entries and its line 64.
    const PUBLISHED: &[&str] = &[
        "d       s       a       m_i     ",
        "2       1       0       1 ",
        "3       2       1       1 3 ",
        "4       3       1       1 3 1 ",
        "5       3       2       1 1 1 ",
        "6       4       1       1 1 3 3 ",
        "7       4       4       1 3 5 13 ",
        "8       5       2       1 1 5 5 17 ",
        "9       5       4       1 1 5 5 5 ",
        "10      5       7       1 1 7 11 19 ",
    ];
    const PUBLISHED_LINE_64: &str = "64      9       62      1 1 3 13 25 47 39 87 257 ";

    #[test]
    fn the_table_is_the_published_file() {
        let lines: Vec<&str> = TABLE_TEXT.lines().collect();
        assert_eq!(lines.len(), MAX_DIM, "the header and d = 2..64");
        assert_eq!(&lines[..PUBLISHED.len()], PUBLISHED);
        assert_eq!(lines[63], PUBLISHED_LINE_64);
        let t = table();
        assert_eq!(t.len(), MAX_DIM - 1);
        // The same entries, read by hand from the quoted lines.
        let by_hand = [
            (2, 1, 0, vec![1]),
            (3, 2, 1, vec![1, 3]),
            (4, 3, 1, vec![1, 3, 1]),
            (5, 3, 2, vec![1, 1, 1]),
            (6, 4, 1, vec![1, 1, 3, 3]),
            (7, 4, 4, vec![1, 3, 5, 13]),
            (8, 5, 2, vec![1, 1, 5, 5, 17]),
            (9, 5, 4, vec![1, 1, 5, 5, 5]),
            (10, 5, 7, vec![1, 1, 7, 11, 19]),
        ];
        for (d, s, a, m) in by_hand {
            assert_eq!(t[d - 2], Polynomial { d, s, a, m }, "d = {d}");
        }
        assert_eq!(
            t[62],
            Polynomial {
                d: 64,
                s: 9,
                a: 62,
                m: vec![1, 1, 3, 13, 25, 47, 39, 87, 257]
            }
        );
    }

    #[test]
    fn the_parser_refuses_what_the_construction_cannot_use() {
        let head = "d       s       a       m_i\n";
        assert!(parse_table(&format!("{head}2 1 0 1\n3 2 1 1 3\n")).is_ok());
        for bad in [
            "2 1 0 2\n",   // m_1 even
            "2 2 1 1 5\n", // m_2 = 5 ≥ 2^2
            "2 2 2 1 3\n", // a = 2 needs s − 1 = 1 bit
            "2 3 1 1 3\n", // s = 3, two m
            "3 1 0 1\n",   // d does not start at 2
            "2 1 0 x\n",   // not a number
            "2 1 0\n",     // no m
        ] {
            assert!(parse_table(&format!("{head}{bad}")).is_err(), "{bad}");
        }
        assert!(parse_table("d s a\n2 1 0 1\n").is_err());
    }

    /// m_k by the recurrence in integer form [JoeKuo08 eq. (2)], written
    /// out term by term (not the word form [`direction_words`] uses).
    fn m_by_recurrence(d: usize, count: usize) -> Vec<u64> {
        if d == 1 {
            return vec![1; count];
        }
        let p = &table()[d - 2];
        let s = p.s as usize;
        let coeff: Vec<u64> = (1..s)
            .map(|i| u64::from((p.a >> (s - 1 - i)) & 1))
            .collect();
        let mut m: Vec<u64> = p.m.iter().map(|&x| u64::from(x)).collect();
        for k in s..count {
            let mut mk = (m[k - s] << s) ^ m[k - s];
            for i in 1..s {
                mk ^= (coeff[i - 1] << i) * m[k - i];
            }
            m.push(mk);
        }
        m.truncate(count);
        m
    }

    #[test]
    fn direction_words_are_the_direction_numbers() {
        // v_k = m_k / 2^k: V_k = m_k 2^(32−k) exactly.
        for d in 1..=MAX_DIM {
            let m = m_by_recurrence(d, BITS);
            let v = direction_words(d);
            for k in 1..=BITS {
                assert_eq!(
                    u64::from(v[k - 1]),
                    m[k - 1] << (32 - k),
                    "d = {d}, k = {k}"
                );
            }
        }
        // Dimension 2 by hand: s = 1, a = 0, m_k = 3 m_(k−1): 1, 3, 5, 15, 17, 51.
        assert_eq!(m_by_recurrence(2, 6), [1, 3, 5, 15, 17, 51]);
    }

    /// Point i in dimension d from the definition: binary digit t of x(i)
    /// is Σ_k g_k(i) c_(t,k) mod 2, where c_(t,k) is digit t of m_k/2^k
    /// (bit k − t of m_k) and g(i) the Gray code of i; summed as an exact
    /// dyadic fraction.
    fn point_by_definition(i: u64, d: usize) -> f64 {
        let m = m_by_recurrence(d, BITS);
        let g = i ^ (i >> 1);
        let mut x = 0.0;
        for t in 1..=BITS {
            let mut digit = 0;
            for k in t..=BITS {
                digit ^= ((g >> (k - 1)) & 1) & ((m[k - 1] >> (k - t)) & 1);
            }
            x += digit as f64 * (-(t as f64)).exp2();
        }
        x
    }

    fn net_points(dim: usize, n: usize) -> Vec<f64> {
        let s = Sobol::new(dim, Scramble::None).unwrap();
        let mut rng = crate::rng::stream(0, "unused", n as u64, 0);
        s.sample(n, &mut rng).unwrap().coords
    }

    #[test]
    fn the_first_points_in_2d_are_the_hand_computed_ones() {
        // Gray codes of 0..7: 0, 1, 3, 2, 6, 7, 5, 4. Dimension 1: v_k = 2^-k,
        // so x is the bit reversal of g. Dimension 2: v = 1/2, 3/4, 5/8
        // (m = 1, 3, 5), e.g. i = 4: g = 6 → 3/4 ⊕ 5/8 = 0.110 ⊕ 0.101 = 0.011.
        let expected = [
            [0.0, 0.0],
            [0.5, 0.5],
            [0.75, 0.25],
            [0.25, 0.75],
            [0.375, 0.375],
            [0.875, 0.875],
            [0.625, 0.125],
            [0.125, 0.625],
        ];
        assert_eq!(net_points(2, 8), expected.concat());
        let p = net_points(2, 1024);
        for i in 0..1024 {
            for d in 1..=2 {
                assert_eq!(
                    p[2 * i + d - 1],
                    point_by_definition(i as u64, d),
                    "i = {i}"
                );
            }
        }
    }

    #[test]
    fn the_first_points_in_8d_are_the_hand_computed_ones() {
        // m_2 per dimension (lines 2–8 of the table, d1 all ones, d2 3m):
        // 1, 3, 3, 3, 1, 1, 3, 1; m_3: 1, 5, 3, 1, 1, 3, 5, 5 (d3:
        // 2·1·3 ⊕ 4·1 ⊕ 1 = 3). Point 1 = V_1 = 1/2 everywhere; point 2 =
        // V_1 ⊕ V_2; point 3 = V_2; point 4 = V_2 ⊕ V_3 (g = 6), in eighths
        // 2⊕1, 6⊕5, 6⊕3, 6⊕1, 2⊕1, 2⊕3, 6⊕5, 2⊕5.
        let expected = [
            [0.0; 8],
            [0.5; 8],
            [0.75, 0.25, 0.25, 0.25, 0.75, 0.75, 0.25, 0.75],
            [0.25, 0.75, 0.75, 0.75, 0.25, 0.25, 0.75, 0.25],
            [0.375, 0.375, 0.625, 0.875, 0.375, 0.125, 0.375, 0.875],
        ];
        assert_eq!(net_points(8, 5), expected.concat());
        let p = net_points(8, 1024);
        for i in (0..1024).step_by(7) {
            for d in 1..=8 {
                assert_eq!(
                    p[8 * i + d - 1],
                    point_by_definition(i as u64, d),
                    "i = {i}, d = {d}"
                );
            }
        }
    }

    #[test]
    fn the_hash_is_triangular_and_a_bijection() {
        // Bit b of lk_hash depends on the bits of x below b only: flipping
        // any higher bit leaves it (100 000 random cases).
        let mut rng = crate::rng::stream(15, "sobol-unit/hash", 0, 0);
        for _ in 0..100_000 {
            let (x, seed) = (rng.next_u32(), rng.next_u32());
            let b = (rng.next_u32() % 31) as usize;
            let c = b + 1 + (rng.next_u32() as usize % (31 - b));
            let y = lk_hash(x, seed) ^ lk_hash(x ^ (1 << c), seed);
            assert_eq!(
                (y >> b) & 1,
                0,
                "x = {x:#x}, seed = {seed:#x}, b = {b}, c = {c}"
            );
        }
        // So its low 16 bits are a map of the low 16 bits, and a bijection.
        for seed in [0, 1, 0xdead_beef, rng.next_u32()] {
            let mut hit = vec![false; 1 << 16];
            for x in 0..1u32 << 16 {
                hit[(lk_hash(x, seed) & 0xffff) as usize] = true;
            }
            assert!(hit.iter().all(|&h| h), "seed {seed:#x}");
        }
    }

    /// The flip of digit k (1-based, weight 2^-k) under `hash` for the digits
    /// above it `prefix` (digit 1 in bit 0 of prefix, … digit k − 1 in bit
    /// k − 2) and the digits below it `below`: bit k − 1 of the reversed
    /// word, digit k itself 0.
    fn flip(hash: fn(u32, u32) -> u32, k: usize, prefix: u32, seed: u32, below: u32) -> u32 {
        let low = if k == 1 {
            0
        } else {
            prefix & (u32::MAX >> (33 - k))
        };
        let high = if k == 32 { 0 } else { below << k };
        (hash(low | high, seed) >> (k - 1)) & 1
    }

    /// The largest |z| of the flip statistics of `hash` over 20 000 uniform
    /// seeds, for digits k = 1..32: the count of flips of digit k that are 1,
    /// and the count of agreements of the flips of digit k for two different
    /// prefixes (differing in the digit just above k, in digit 1, or at
    /// random), each with the digits below drawn anew. For independent fair
    /// coins each count is Binomial(20000, 1/2), z = (count − 10000)/√5000.
    fn worst_flip_z(hash: fn(u32, u32) -> u32) -> (f64, String) {
        const SEEDS: usize = 20_000;
        let sigma = (SEEDS as f64 * 0.25).sqrt();
        let z = |c: usize| (c as f64 - SEEDS as f64 / 2.0) / sigma;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2020);
        let seeds: Vec<u32> = (0..SEEDS).map(|_| rng.next_u32()).collect();
        let mut worst = (0.0f64, String::new());
        let mut note = |zz: f64, what: String| {
            if zz.abs() > worst.0.abs() {
                worst = (zz, what);
            }
        };
        for k in 1..=32usize {
            let p = rng.next_u32();
            let just_above = if k >= 2 { 1 << (k - 2) } else { 0 };
            let pairs = [(p, p ^ just_above), (p, p ^ 1), (p, rng.next_u32())];
            let mut ones = 0;
            let mut agree = [0usize; 3];
            for &seed in &seeds {
                let below = rng.next_u32();
                ones += flip(hash, k, p, seed, below) as usize;
                for (j, &(a, b)) in pairs.iter().enumerate() {
                    let below2 = rng.next_u32();
                    agree[j] +=
                        (flip(hash, k, a, seed, below) == flip(hash, k, b, seed, below2)) as usize;
                }
            }
            note(z(ones), format!("digit {k}: P(flip = 1)"));
            for (j, &c) in agree.iter().enumerate() {
                // Digit 1 has no digits above; a random pair may agree above k.
                if k > 1 && (pairs[j].0 ^ pairs[j].1) & (u32::MAX >> (33 - k)) != 0 {
                    note(z(c), format!("digit {k}, prefix pair {j}: agreement"));
                }
            }
        }
        worst
    }

    /// The hash's flips behave as Owen's independent fair coins: every
    /// statistic of [`worst_flip_z`] within 4.5σ. False alarm 6.8e-6 per
    /// count (two-sided 4.5σ), under 1e-3 over the 125 counts (32 balances,
    /// 31 × 3 agreements). The check can fail: the hashes x ⊕ seed (flips
    /// blind to the prefix) and x + seed (Laine–Karras's weakest, flips
    /// that see the prefix only through carries) are caught.
    #[test]
    fn the_hashs_flips_behave_as_independent_fair_coins() {
        let (z, what) = worst_flip_z(lk_hash);
        assert!(z.abs() < 4.5, "Vegdahl's hash: {what}: z = {z}");
        let (z, what) = worst_flip_z(|x, seed| x ^ seed);
        assert!(z.abs() > 50.0, "x ^ seed passed: {what}: z = {z}");
        let (z, what) = worst_flip_z(|x, seed| x.wrapping_add(seed));
        assert!(z.abs() > 50.0, "x + seed passed: {what}: z = {z}");
    }

    #[test]
    fn scrambling_keeps_the_words_distinct_and_the_tail_below_them() {
        // Owen: the scrambled word is the point's top 32 bits, the tail below.
        let s = Sobol::new(3, Scramble::Owen).unwrap();
        let mut rng = crate::rng::stream(1, "sobol-unit", 256, 0);
        let p = s.sample(256, &mut rng).unwrap();
        let words = s.words(256).unwrap();
        let mut rng = crate::rng::stream(1, "sobol-unit", 256, 0);
        let keys: Vec<(u32, u64)> = (0..3)
            .map(|_| (rng.next_u64() as u32, rng.next_u64()))
            .collect();
        for (i, (&x, &w)) in p.coords.iter().zip(&words).enumerate() {
            let (seed, _) = keys[i % 3];
            let top = (x * 2f64.powi(32)).floor() as u32;
            assert_eq!(top, owen_scramble(w, seed));
            assert!((0.0..1.0).contains(&x));
        }
        // The largest word with the largest tail stays below 1.
        assert!(with_tail(u32::MAX, 7, u64::MAX) < 1.0);
    }
}
