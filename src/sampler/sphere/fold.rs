//! Hemisphere samplers by folding: each point p of a sphere pattern becomes
//! p or −p, whichever has z ≥ 0 (the antipodal map that identifies H² with
//! the projective plane). Folding a uniform point gives a uniform point on H²,
//! and the symmetrized set {±p} is the sphere pattern's symmetrization, which
//! a random rotation makes homogeneous (paper/hemisphere.md).

use super::{SphereDomain, SphereSampler};
use crate::domain::PointSet;
use crate::domain::sphere::fold;
use crate::error::Result;
use crate::rng::Stream;

/// `inner` folded onto the upper hemisphere.
pub struct Folded<S> {
    /// The sphere pattern.
    pub inner: S,
}

impl<S: SphereSampler> SphereSampler for Folded<S> {
    fn name(&self) -> &'static str {
        self.inner.name()
    }
    fn spec(&self) -> String {
        format!("{}+fold", self.inner.spec())
    }
    fn check_n(&self, n: usize) -> Result<()> {
        self.inner.check_n(n)
    }
    fn sample(&self, n: usize, rng: &mut Stream) -> Result<PointSet> {
        let mut p = self.inner.sample(n, rng)?;
        for q in p.coords.chunks_exact_mut(3) {
            let f = fold(q);
            q.copy_from_slice(&f);
        }
        Ok(p)
    }
    fn homogeneous(&self) -> bool {
        self.inner.homogeneous()
    }
    fn deterministic_spectrum(&self) -> bool {
        self.inner.deterministic_spectrum()
    }
    fn is_white(&self) -> bool {
        self.inner.is_white()
    }
    fn domain(&self) -> SphereDomain {
        SphereDomain::Hemisphere
    }
    fn profile(&self) -> Option<crate::theory::ProfileClass> {
        self.inner.profile()
    }
    fn stream_tag(&self) -> String {
        self.inner.stream_tag()
    }
    fn realizations(&self, n: usize) -> Option<usize> {
        self.inner.realizations(n)
    }
    fn external(&self) -> Option<String> {
        self.inner.external()
    }
    fn content_digest(&self, n: usize) -> Result<Option<u64>> {
        self.inner.content_digest(n)
    }
    fn prepare(&self, n: usize, seed: u64, realizations: usize) -> Result<()> {
        self.inner.prepare(n, seed, realizations)
    }
    fn fixed_n(&self) -> Option<usize> {
        self.inner.fixed_n()
    }
}
