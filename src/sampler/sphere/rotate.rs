//! Homogenization on S²: a uniform random rotation (Haar measure on SO(3)) of
//! each realization (§3.1), drawn from the realization's stream after the
//! inner points. The angular spectrum is rotation-invariant, so the wrapper
//! leaves it unchanged.

use super::{SphereDomain, SphereSampler};
use crate::domain::PointSet;
use crate::domain::sphere::Rotation;
use crate::error::Result;
use crate::rng::Stream;

/// `inner`, each realization rotated uniformly at random.
pub struct Rotated<S> {
    /// The pattern being homogenized.
    pub inner: S,
}

impl<S: SphereSampler> SphereSampler for Rotated<S> {
    fn name(&self) -> &'static str {
        self.inner.name()
    }
    fn spec(&self) -> String {
        format!("{}+rotate", self.inner.spec())
    }
    fn check_n(&self, n: usize) -> Result<()> {
        self.inner.check_n(n)
    }
    fn sample(&self, n: usize, rng: &mut Stream) -> Result<PointSet> {
        let mut p = self.inner.sample(n, rng)?;
        Rotation::uniform(rng).rotate(&mut p);
        Ok(p)
    }
    fn homogeneous(&self) -> bool {
        true
    }
    fn deterministic_spectrum(&self) -> bool {
        self.inner.deterministic_spectrum()
    }
    fn is_white(&self) -> bool {
        self.inner.is_white()
    }
    fn domain(&self) -> SphereDomain {
        self.inner.domain()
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
