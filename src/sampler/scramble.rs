//! Nested uniform scrambling (Owen 1995, "Randomly permuted (t,m,s)-nets
//! and (t,s)-sequences") in base 2 on top of any torus sampler, and the
//! description of a scrambled pattern that the Walsh prediction of
//! [`crate::variance::walsh`] needs ([`NestedScramble`]).
//!
//! [`Scrambled`] applies, per realization and per coordinate, a nested
//! uniform scramble of the first 52 binary digits: digit k flips by an
//! independent fair bit of its node (k and the k digits above), the hash of
//! [`crate::sampler::torus::pmj02::owen_scramble`]. Digits below 2^−52 of
//! the given points are dropped, an error of at most 2^−52 per coordinate
//! (the theory scrambles every digit; the 52 kept are all that an f64 in
//! [1/2, 1) holds). A sampler that holds R realizations (a file) is reused
//! cyclically: trial t scrambles its realization t mod R afresh, so one
//! point set can be scrambled as many times as a study asks.

use super::TorusSampler;
use crate::domain::PointSet;
use crate::error::Result;
use crate::rng::{Stream, key_of, stream};
use crate::sampler::torus::pmj02::owen_scramble;
use rand::Rng;
use std::sync::Arc;

/// A pattern randomized by nested uniform scrambling in one base.
pub struct NestedScramble {
    /// The base b of the scramble.
    pub base: u64,
    /// The unscrambled pattern: its realization r under the scrambled
    /// sampler's seed is the set that realization r scrambles.
    pub unscrambled: Arc<dyn TorusSampler>,
}

/// Digits of a coordinate kept by [`Scrambled`].
const BITS: u32 = 52;

/// Any sampler under nested uniform scrambling in base 2 (module doc).
pub struct Scrambled {
    /// The pattern scrambled.
    pub inner: Arc<dyn TorusSampler>,
}

impl Scrambled {
    /// `inner` under nested uniform scrambling.
    pub fn new(inner: Box<dyn TorusSampler>) -> Scrambled {
        Scrambled {
            inner: Arc::from(inner),
        }
    }
}

/// Realization r of `inner` asked for by `rng`'s key, wrapped to r mod R
/// when `inner` holds R realizations; then nested-uniform-scrambled with
/// one key per coordinate drawn from `rng`.
fn scrambled(inner: &dyn TorusSampler, n: usize, rng: &mut Stream) -> Result<PointSet> {
    let (seed, _, r) = key_of(rng);
    let mut points = match inner.realizations(n) {
        Some(held) if held > 0 && r >= held as u64 => inner.sample(
            n,
            &mut stream(seed, &inner.stream_tag(), n as u64, r % held as u64),
        )?,
        _ => inner.sample(n, rng)?,
    };
    let keys: Vec<u64> = (0..points.dim).map(|_| rng.next_u64()).collect();
    let scale = (1u64 << BITS) as f64;
    for (i, x) in points.coords.iter_mut().enumerate() {
        // x ∈ [0, 1): x·2^52 is exact and its floor the first 52 digits.
        let digits = (*x * scale).floor() as u64;
        *x = owen_scramble(digits, keys[i % keys.len()]) as f64 / scale;
    }
    Ok(points)
}

impl TorusSampler for Scrambled {
    fn name(&self) -> &'static str {
        self.inner.name()
    }
    fn spec(&self) -> String {
        format!("{}+owen", self.inner.spec())
    }
    fn dim(&self) -> usize {
        self.inner.dim()
    }
    fn check_n(&self, n: usize) -> Result<()> {
        self.inner.check_n(n)
    }
    fn sample(&self, n: usize, rng: &mut Stream) -> Result<PointSet> {
        scrambled(self.inner.as_ref(), n, rng)
    }
    fn homogeneous(&self) -> bool {
        false
    }
    fn stream_tag(&self) -> String {
        self.inner.stream_tag()
    }
    // Cyclic reuse: as many realizations as asked.
    fn realizations(&self, _n: usize) -> Option<usize> {
        None
    }
    fn external(&self) -> Option<String> {
        self.inner.external()
    }
    fn content_digest(&self, n: usize) -> Result<Option<u64>> {
        self.inner.content_digest(n)
    }
    fn prepare(&self, n: usize, seed: u64, realizations: usize) -> Result<()> {
        let held = self.inner.realizations(n).unwrap_or(realizations);
        self.inner.prepare(n, seed, realizations.min(held.max(1)))
    }
    fn fixed_n(&self) -> Option<usize> {
        self.inner.fixed_n()
    }
    fn nested_scramble(&self) -> std::result::Result<NestedScramble, String> {
        Ok(NestedScramble {
            base: 2,
            unscrambled: self.inner.clone(),
        })
    }
}

/// A pattern drawn under another pattern's stream tag, so that its
/// realization r is the set realization r of that pattern starts from
/// (the unscrambled side of [`NestedScramble`] for samplers whose spec
/// names the scramble).
pub struct Tagged<S> {
    /// The pattern.
    pub inner: S,
    /// The stream tag it is drawn under.
    pub tag: String,
}

impl<S: TorusSampler> TorusSampler for Tagged<S> {
    fn name(&self) -> &'static str {
        self.inner.name()
    }
    fn spec(&self) -> String {
        self.inner.spec()
    }
    fn dim(&self) -> usize {
        self.inner.dim()
    }
    fn check_n(&self, n: usize) -> Result<()> {
        self.inner.check_n(n)
    }
    fn sample(&self, n: usize, rng: &mut Stream) -> Result<PointSet> {
        self.inner.sample(n, rng)
    }
    fn deterministic(&self) -> bool {
        self.inner.deterministic()
    }
    fn homogeneous(&self) -> bool {
        self.inner.homogeneous()
    }
    fn stream_tag(&self) -> String {
        self.tag.clone()
    }
}
