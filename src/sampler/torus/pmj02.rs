//! Progressive (0,2) sequences in base 2 with random choices, after
//! Christensen, Kensler & Kilpatrick 2018 ("Progressive Multi-Jittered
//! Sample Sequences", EGSR, §5: pmj02), by the stochastic construction of
//! Helmer, Christensen & Kensler 2021 ("Stochastic Generation of (t, s)
//! Sample Sequences", EGSR) in its plainest form, 2-D.
//!
//! Coordinates are 52-digit binary fractions X/2^52. Point 0 is uniform.
//! The points i ∈ [2^m, 2^{m+1}) of block m, at resolution R = m + 1 digits:
//! - x: the first m digits of the parent j = i − 2^m, digit R flipped,
//!   the rest uniform. The parents' x cells at 2^−m are distinct, so the
//!   2^R points fill the 2^R x cells of width 2^−R (the b = 0 intervals).
//! - y: its first R digits by a depth-first search in random digit order
//!   for a value whose elementary intervals 2^−(R−b) × 2^−b, b = 0..R, are
//!   all still empty; the rest uniform.
//!
//! Each point fills one empty interval of each of the R + 1 shapes, and
//! there are 2^R of each, so every prefix of 2^R points is a (0,R,2)-net
//! (the (0,2) property at every power of 2). This is the (0,2) property of
//! pmj02; the paper's choice of sub-quadrants and its best-candidate
//! variant are not implemented. `scramble=owen` (default) then applies a
//! nested uniform scramble in base 2 to each coordinate (Owen 1995): digit
//! k flips by a bit of a hash of (the coordinate's key from the stream, k,
//! the k − 1 digits above it), the splitmix64 finalizer (Steele, Lea &
//! Flood 2014), as Burley 2020 does with its hash; it maps each dyadic
//! interval onto one of the same size, so the net property survives.

use crate::budget::check_memory;
use crate::domain::PointSet;
use crate::error::{Error, Param, Result};
use crate::params::Key;
use crate::rng::Stream;
use crate::sampler::descriptor::{
    Cost, Descriptor, Dims, Family, SlopeCheck, SlopeRule, TorusDescriptor,
};
use crate::sampler::{TorusSampler, check_positive};
use rand::Rng;

/// Digits per coordinate: X/2^52 is exact in an f64 and below 1.
const BITS: u32 = 52;

/// The pmj02 sampler.
#[derive(Debug, Clone, Copy)]
pub struct Pmj02 {
    /// Owen-scramble the finished sequence.
    pub owen: bool,
}

/// The splitmix64 finalizer (Steele, Lea & Flood 2014), a bijective mixer.
fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// Nested uniform scrambling of the 52-digit fraction `x` under `key`:
/// digit k (k = 0 the first) flips by the top bit of a hash of the node
/// (1 << k) | (the k digits above), unique per (k, prefix).
pub fn owen_scramble(x: u64, key: u64) -> u64 {
    scramble_with(x, key, node_flip)
}

/// The flip bit of a node under `key`: the top bit of mix(key ⊕ mix(node)).
#[inline]
fn node_flip(key: u64, node: u64) -> u64 {
    mix(key ^ mix(node)) >> 63
}

/// [`owen_scramble`] with the flip of each node given by `flip(key, node)`
/// (the tests hold weaker flips against the same statistics).
#[inline]
fn scramble_with(x: u64, key: u64, flip: impl Fn(u64, u64) -> u64) -> u64 {
    let mut out = x;
    for k in 0..BITS {
        let node = (1u64 << k) | (x >> (BITS - k));
        out ^= (flip(key, node) & 1) << (BITS - 1 - k);
    }
    out
}

/// The first `n` points of a progressive (0,2) sequence as 52-digit
/// fractions (x, y), by the construction in the module doc.
pub fn construct(n: usize, rng: &mut Stream) -> Result<Vec<(u64, u64)>> {
    check_positive(n)?;
    let levels = usize::BITS - (n - 1).leading_zeros(); // R at the last block
    let cells = 1usize << levels;
    check_memory(
        Param::N,
        n,
        (levels as f64 + 1.0) * cells as f64 + 16.0 * n as f64,
        "pmj02 occupancy of elementary intervals",
    )?;
    let low = |rng: &mut Stream, r: u32| rng.next_u64() >> (64 - BITS + r);
    let mut pts = Vec::with_capacity(n);
    pts.push((low(rng, 0), low(rng, 0)));
    let mut m = 0u32;
    while pts.len() < n {
        let r = m + 1;
        let size = 1usize << r;
        // occupied[b][(x >> b) << b | y]: interval of R − b x digits, b y digits.
        let mut occupied: Vec<Vec<bool>> = (0..=r).map(|_| vec![false; size]).collect();
        let cell = |x: u64, y: u64, b: u32| {
            let xt = (x >> (BITS - r)) >> b;
            let yt = if b == 0 { 0 } else { y >> (BITS - b) };
            ((xt << b) | yt) as usize
        };
        for &(x, y) in &pts {
            for (b, occ) in occupied.iter_mut().enumerate() {
                occ[cell(x, y, b as u32)] = true;
            }
        }
        let start = 1usize << m;
        for i in start..(2 * start).min(n) {
            let (xj, _) = pts[i - start];
            let xr = (xj >> (BITS - r)) ^ 1; // the parent's sibling cell
            let x = (xr << (BITS - r)) | low(rng, r);
            let order = rng.next_u64();
            let y_top = search(&occupied, xr, r, order).ok_or_else(|| {
                Error::param(Param::N, n, "pmj02: no free elementary interval (a bug)")
            })?;
            let y = (y_top << (BITS - r)) | low(rng, r);
            for (b, occ) in occupied.iter_mut().enumerate() {
                occ[cell(x, y, b as u32)] = true;
            }
            pts.push((x, y));
        }
        m += 1;
    }
    Ok(pts)
}

/// The first r digits of a y such that, with x's r-digit cell `xr`, every
/// interval (x's first r − b digits, y's first b digits), b = 0..r, is free;
/// digit b tries first the value of bit b of `order`.
fn search(occupied: &[Vec<bool>], xr: u64, r: u32, order: u64) -> Option<u64> {
    fn go(occupied: &[Vec<bool>], xr: u64, r: u32, order: u64, b: u32, yt: u64) -> Option<u64> {
        let idx = (((xr >> b) << b) | yt) as usize;
        if occupied[b as usize][idx] {
            return None;
        }
        if b == r {
            return Some(yt);
        }
        let first = (order >> b) & 1;
        for d in [first, first ^ 1] {
            if let Some(y) = go(occupied, xr, r, order, b + 1, (yt << 1) | d) {
                return Some(y);
            }
        }
        None
    }
    go(occupied, xr, r, order, 0, 0)
}

impl TorusSampler for Pmj02 {
    fn name(&self) -> &'static str {
        DESCRIPTOR.name
    }
    fn spec(&self) -> String {
        let s = if self.owen { "owen" } else { "none" };
        format!("pmj02:dim=2,scramble={s}")
    }
    fn dim(&self) -> usize {
        2
    }
    fn check_n(&self, n: usize) -> Result<()> {
        check_positive(n)
    }
    fn sample(&self, n: usize, rng: &mut Stream) -> Result<PointSet> {
        let mut pts = construct(n, rng)?;
        if self.owen {
            let (kx, ky) = (rng.next_u64(), rng.next_u64());
            for p in pts.iter_mut() {
                *p = (owen_scramble(p.0, kx), owen_scramble(p.1, ky));
            }
        }
        let scale = 1.0 / (1u64 << BITS) as f64;
        let mut out = PointSet::with_capacity(2, n);
        for (x, y) in pts {
            out.coords.push(x as f64 * scale);
            out.coords.push(y as f64 * scale);
        }
        Ok(out)
    }
    fn homogeneous(&self) -> bool {
        false
    }
    fn nested_scramble(&self) -> std::result::Result<crate::sampler::NestedScramble, String> {
        if !self.owen {
            return Err(format!(
                "{} is not scrambled (use scramble=owen, or --scramble owen to scramble it)",
                self.spec()
            ));
        }
        // The construction draws first from the stream, the scramble's keys
        // after it: under the owen spec's tag, realization r of the
        // unscrambled sampler is the set realization r scrambles.
        Ok(crate::sampler::NestedScramble {
            base: 2,
            unscrambled: std::sync::Arc::new(crate::sampler::scramble::Tagged {
                inner: Pmj02 { owen: false },
                tag: self.stream_tag(),
            }),
        })
    }
}

/// The key `scramble`.
pub const SCRAMBLE_KEY: Key = Key {
    name: "scramble",
    default: "owen",
    allowed: "none or owen (nested uniform scrambling in base 2)",
};

/// The registry entry.
pub const DESCRIPTOR: TorusDescriptor = Descriptor {
    name: "pmj02",
    summary: "progressive (0,2) sequence (pmj02, Christensen, Kensler & Kilpatrick 2018), d = 2",
    keys: &[SCRAMBLE_KEY],
    valid_n: "any N >= 1 (a (0,m,2)-net at N = 2^m)",
    dims: Dims::Only(2),
    cost: Cost::Fast,
    family: Family::Qmc,
    cache: None,
    paper: None,
    slope: SlopeCheck {
        rule: SlopeRule::NotChecked,
        reason: "a net's spectrum is not radial: issue 15's study measures it",
    },
    build: |spec, _| {
        let owen = match spec.string("scramble", SCRAMBLE_KEY.default)?.as_str() {
            "owen" => true,
            "none" => false,
            other => {
                return Err(Error::param(
                    Param::sampler_key("pmj02", "scramble"),
                    other,
                    SCRAMBLE_KEY.allowed,
                ));
            }
        };
        Ok(Box::new(Pmj02 { owen }))
    },
};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::stream;

    /// True when every elementary interval of volume 2^−m (2^a × 2^(m−a)
    /// cells, a = 0..m) holds exactly one of the 2^m points, counted from
    /// the f64 coordinates.
    fn is_net(p: &[f64], m: u32) -> bool {
        let n = 1usize << m;
        (0..=m).all(|a| {
            let (nx, ny) = (1usize << a, 1usize << (m - a));
            let mut count = vec![0u32; n];
            for q in p[..2 * n].chunks(2) {
                let (cx, cy) = ((q[0] * nx as f64) as usize, (q[1] * ny as f64) as usize);
                count[cx * ny + cy] += 1;
            }
            count.iter().all(|&c| c == 1)
        })
    }

    #[test]
    fn every_power_of_two_prefix_is_a_net() {
        for owen in [false, true] {
            for seed in 0..20 {
                let s = Pmj02 { owen };
                let p = s.sample(1 << 10, &mut stream(seed, "t", 0, 0)).unwrap();
                for m in 0..=10 {
                    assert!(is_net(&p.coords, m), "owen {owen} seed {seed} m {m}");
                }
            }
        }
        // And at 2^16, where the search runs 16 digits deep.
        for owen in [false, true] {
            let p = Pmj02 { owen }
                .sample(1 << 16, &mut stream(7, "t", 0, 0))
                .unwrap();
            assert!(is_net(&p.coords, 16), "owen {owen} m 16");
        }
        // The oracle can fail: white noise is not a net.
        let mut rng = stream(1, "w", 0, 0);
        let w: Vec<f64> = (0..2048).map(|_| crate::rng::uniform(&mut rng)).collect();
        assert!(!is_net(&w, 4));
    }

    #[test]
    fn any_n_gives_n_points_and_larger_n_extends() {
        let s = Pmj02 { owen: false };
        let a = s.sample(100, &mut stream(4, "t", 0, 0)).unwrap();
        let b = s.sample(1000, &mut stream(4, "t", 0, 0)).unwrap();
        assert_eq!(a.len(), 100);
        assert_eq!(a.coords[..], b.coords[..200]);
    }

    /// Each point is uniform over realizations: point i of 4000 realizations
    /// in an 8 × 8 grid, chi-square with 63 degrees of freedom against its
    /// 0.999 quantile 103.4 (a false alarm per case at 1e-3; 8 cases).
    #[test]
    fn points_are_uniform_over_realizations() {
        let reps = 4000;
        for owen in [false, true] {
            for i in [0usize, 1, 5, 12] {
                let mut count = [0f64; 64];
                for r in 0..reps {
                    let p = Pmj02 { owen }
                        .sample(16, &mut stream(11, "u", 16, r))
                        .unwrap();
                    let (x, y) = (p.coords[2 * i], p.coords[2 * i + 1]);
                    count[(x * 8.0) as usize * 8 + (y * 8.0) as usize] += 1.0;
                }
                let e = reps as f64 / 64.0;
                let chi: f64 = count.iter().map(|c| (c - e) * (c - e) / e).sum();
                assert!(chi < 103.4, "owen {owen} point {i}: chi2 {chi}");
            }
        }
    }

    /// The estimator of ∫ x²y over 3000 realizations of N = 24 (not a power of
    /// 2) is within 4.5σ of 1/6 (a false alarm at 7e-6).
    #[test]
    fn estimator_is_unbiased() {
        for owen in [false, true] {
            let reps = 3000;
            let est: Vec<f64> = (0..reps)
                .map(|r| {
                    let p = Pmj02 { owen }
                        .sample(24, &mut stream(5, "b", 24, r))
                        .unwrap();
                    p.coords.chunks(2).map(|q| q[0] * q[0] * q[1]).sum::<f64>() / 24.0
                })
                .collect();
            let mean = est.iter().sum::<f64>() / reps as f64;
            let var = est.iter().map(|e| (e - mean).powi(2)).sum::<f64>() / (reps as f64 - 1.0);
            let se = (var / reps as f64).sqrt();
            assert!(
                (mean - 1.0 / 6.0).abs() < 4.5 * se,
                "owen {owen}: {mean} ± {se}"
            );
        }
    }

    /// Owen scrambling permutes dyadic intervals: the 2^8 values k·2^44
    /// (one per interval of width 2^−8) stay one per interval; and the
    /// scramble is not the identity.
    #[test]
    fn owen_scramble_permutes_dyadic_intervals() {
        let mut seen = [false; 256];
        for k in 0..256u64 {
            let s = owen_scramble(k << 44, 99);
            seen[(s >> 44) as usize] = true;
        }
        assert!(seen.iter().all(|&b| b));
        assert_ne!(owen_scramble(0, 99), 0);
    }

    /// The flip of digit k (0-based, weight 2^−(k+1)) under `flip` for the
    /// k digits above it `prefix` and the digits below it `below`, digit k
    /// itself 0: read off the scrambled value.
    fn digit_flip(
        flip: &dyn Fn(u64, u64) -> u64,
        k: u32,
        prefix: u64,
        key: u64,
        below: u64,
    ) -> u64 {
        let low_mask = (1u64 << (BITS - 1 - k)) - 1;
        let top = if k == 0 {
            0
        } else {
            (prefix & ((1u64 << k) - 1)) << (BITS - k)
        };
        let x = top | (below & low_mask);
        let s = scramble_with(x, key, flip);
        ((s ^ x) >> (BITS - 1 - k)) & 1
    }

    /// The largest |z| of the flip statistics of `flip` over 20 000 uniform
    /// keys, for digits k = 0..51: the count of flips of digit k that are 1,
    /// and the count of agreements of the flips of digit k for two different
    /// prefixes — siblings (differing in the digit just above k), differing
    /// in digit 0, and drawn at random — each with the digits below drawn
    /// anew. For Owen's independent fair coins each count is
    /// Binomial(20000, 1/2), z = (count − 10000)/√5000. As
    /// src/sampler/torus/sobol.rs's test of its hash.
    fn worst_flip_z(flip: &dyn Fn(u64, u64) -> u64) -> (f64, String) {
        const KEYS: usize = 20_000;
        let sigma = (KEYS as f64 * 0.25).sqrt();
        let z = |c: usize| (c as f64 - KEYS as f64 / 2.0) / sigma;
        let mut rng = stream(2018, "pmj02-flips", 0, 0);
        let keys: Vec<u64> = (0..KEYS).map(|_| rng.next_u64()).collect();
        let mut worst = (0.0f64, String::new());
        let mut note = |zz: f64, what: String| {
            if zz.abs() > worst.0.abs() {
                worst = (zz, what);
            }
        };
        for k in 0..BITS {
            // prefix bit j is digit k − 1 − j: bit 0 the digit just above k.
            let p = rng.next_u64() & ((1u64 << k) - 1);
            let sibling = p ^ 1;
            let first = if k >= 1 { p ^ (1u64 << (k - 1)) } else { p };
            let pairs = [
                (p, sibling),
                (p, first),
                (p, rng.next_u64() & ((1u64 << k) - 1)),
            ];
            let mut ones = 0;
            let mut agree = [0usize; 3];
            for &key in &keys {
                let below = rng.next_u64();
                ones += digit_flip(flip, k, p, key, below) as usize;
                for (j, &(a, b)) in pairs.iter().enumerate() {
                    let below2 = rng.next_u64();
                    agree[j] += (digit_flip(flip, k, a, key, below)
                        == digit_flip(flip, k, b, key, below2))
                        as usize;
                }
            }
            note(z(ones), format!("digit {k}: P(flip = 1)"));
            for (j, &c) in agree.iter().enumerate() {
                // Digit 0 has no digits above; a random pair may equal p.
                if k > 0 && pairs[j].0 != pairs[j].1 {
                    note(z(c), format!("digit {k}, prefix pair {j}: agreement"));
                }
            }
        }
        worst
    }

    /// The scramble's flips behave as independent fair coins (the nested
    /// uniform scramble of Owen 1995 needs one per node): every statistic
    /// of [`worst_flip_z`] within 4.5σ. False alarm 6.8e-6 per count
    /// (two-sided 4.5σ), under 1.4e-3 over the 205 counts (52 balances,
    /// 51 × 3 agreements). The check can fail: flips blind to the prefix
    /// (one coin per digit, a random digital shift), the unmixed key ⊕ node
    /// (whose top bit is the key's: nodes are below 2^53), and key ⊕
    /// mix(node) without the outer mix (two nodes' flips agree for every key
    /// or for none) are each caught.
    #[test]
    fn the_scrambles_flips_behave_as_independent_fair_coins() {
        let (z, what) = worst_flip_z(&node_flip);
        eprintln!("pmj02's flips: worst z = {z:.2} ({what})");
        assert!(z.abs() < 4.5, "pmj02's hash: {what}: z = {z}");
        let per_digit = |key: u64, node: u64| mix(key ^ u64::from(64 - node.leading_zeros())) >> 63;
        let (z, what) = worst_flip_z(&per_digit);
        assert!(z.abs() > 50.0, "one coin per digit passed: {what}: z = {z}");
        let (z, what) = worst_flip_z(&|key: u64, node: u64| (key ^ node) >> 63);
        assert!(z.abs() > 50.0, "key ^ node passed: {what}: z = {z}");
        let (z, what) = worst_flip_z(&|key: u64, node: u64| (key ^ mix(node)) >> 63);
        assert!(z.abs() > 50.0, "key ^ mix(node) passed: {what}: z = {z}");
    }

    /// Sample Pearson correlation of two equally long series.
    fn corr(a: &[f64], b: &[f64]) -> f64 {
        let n = a.len() as f64;
        let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
        let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
        for (x, y) in a.iter().zip(b) {
            sab += (x - ma) * (y - mb);
            saa += (x - ma) * (x - ma);
            sbb += (y - mb) * (y - mb);
        }
        sab / (saa * sbb).sqrt()
    }

    /// Distinct streams give independent scrambles. One unscrambled set
    /// (N = 16), scrambled under the keys of 4000 pairs of streams: the
    /// sampler's (realizations r and r + 1 of one seed; seeds 5 and 6 at
    /// realization r) and adversarial ones (keys t and t + 1). Per point
    /// i ∈ {0, 3, 9} and coordinate value, the scrambled values under the
    /// two keys of a pair are uncorrelated: |r| < 4.5/√4000 = 0.071 (under
    /// independence r is about N(0, 1/4000): a false alarm 6.8e-6 per
    /// correlation, under 1.3e-4 over the 18 checked: 3 pairings × 3 points
    /// × 2 coordinates). The bound can fail: the same key twice gives
    /// r = 1, and keys t and t ⊕ 1 under the outer-mix-free flip
    /// (key ⊕ mix(node)) give |r| > 0.9.
    #[test]
    fn distinct_streams_give_independent_scrambles() {
        const R: u64 = 4000;
        let bound = 4.5 / (R as f64).sqrt();
        let pts = construct(16, &mut stream(3, "fixed", 16, 0)).unwrap();
        let scale = 1.0 / (1u64 << BITS) as f64;
        let key = |seed: u64, r: u64| stream(seed, "pmj02-keys", 16, r).next_u64();
        type KeyPair = Box<dyn Fn(u64) -> (u64, u64)>;
        let key_pairs: [(&str, KeyPair); 3] = [
            (
                "realizations r, r + 1",
                Box::new(move |t| (key(5, t), key(5, t + 1))),
            ),
            ("seeds 5, 6", Box::new(move |t| (key(5, t), key(6, t)))),
            ("keys t, t + 1", Box::new(|t| (t, t + 1))),
        ];
        let series = |flip: &dyn Fn(u64, u64) -> u64, pair: &dyn Fn(u64) -> (u64, u64), x: u64| {
            let (mut a, mut b) = (Vec::new(), Vec::new());
            for t in 0..R {
                let (ka, kb) = pair(t);
                a.push(scramble_with(x, ka, flip) as f64 * scale);
                b.push(scramble_with(x, kb, flip) as f64 * scale);
            }
            (a, b)
        };
        let mut worst = 0.0f64;
        for (what, pair) in &key_pairs {
            for i in [0usize, 3, 9] {
                for (c, x) in [("x", pts[i].0), ("y", pts[i].1)] {
                    let (a, b) = series(&node_flip, pair.as_ref(), x);
                    let r = corr(&a, &b);
                    worst = worst.max(r.abs());
                    assert!(r.abs() < bound, "{what}, point {i} {c}: r = {r}");
                }
            }
        }
        eprintln!("pmj02 scrambles across streams: max |r| = {worst:.4} (bound {bound:.4})");
        // The statistic can fail.
        let (a, b) = series(&node_flip, &|t| (t, t), pts[3].0);
        assert!(corr(&a, &b) > 0.999);
        let weak = |key: u64, node: u64| (key ^ mix(node)) >> 63;
        let (a, b) = series(&weak, &|t| (2 * t, 2 * t + 1), pts[3].0);
        let r = corr(&a, &b);
        assert!(r.abs() > 0.9, "the weak flip's keys t, t ^ 1: r = {r}");
    }
}
