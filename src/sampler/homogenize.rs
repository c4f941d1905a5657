//! Homogenization by a uniform random toroidal shift of each realization (§3.1).
//!
//! Any pattern becomes homogeneous when each realization is translated by an
//! independent uniform τ ∈ T^d; Appendix A shows the estimator is then
//! unbiased, and §4.2 (E–6 to E–10) that its variance is the spectral product.
//! The shift multiplies the Fourier coefficients by a phase e^{−2πiω·τ}, so
//! the periodogram, and hence the spectrum model, is the inner pattern's.

use super::TorusSampler;
use crate::domain::PointSet;
use crate::error::Result;
use crate::rng::{Stream, uniform};
use crate::spectrum::SpectrumModel;
use crate::theory::ProfileClass;

/// `inner`, each realization shifted by a uniform random τ ∈ T^d, drawn from
/// the realization's stream after the inner points.
pub struct Shifted<S> {
    /// The pattern being homogenized.
    pub inner: S,
}

impl<S: TorusSampler> TorusSampler for Shifted<S> {
    fn name(&self) -> &'static str {
        self.inner.name()
    }
    fn spec(&self) -> String {
        format!("{}+shift", self.inner.spec())
    }
    fn dim(&self) -> usize {
        self.inner.dim()
    }
    fn check_n(&self, n: usize) -> Result<()> {
        self.inner.check_n(n)
    }
    fn sample(&self, n: usize, rng: &mut Stream) -> Result<PointSet> {
        let mut points = self.inner.sample(n, rng)?;
        let tau: Vec<f64> = (0..self.dim()).map(|_| uniform(rng)).collect();
        points.shift(&tau);
        Ok(points)
    }
    fn spectrum_model(&self, n: usize) -> Option<Box<dyn SpectrumModel>> {
        self.inner.spectrum_model(n)
    }
    fn homogeneous(&self) -> bool {
        true
    }
    fn deterministic_spectrum(&self) -> bool {
        self.inner.deterministic_spectrum()
    }
    fn profile(&self) -> Option<ProfileClass> {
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
    fn nested_scramble(&self) -> std::result::Result<super::NestedScramble, String> {
        Err(match self.inner.nested_scramble() {
            Ok(_) => format!(
                "{} is shifted at random after its nested scramble, which the gains do not \
                 describe (drop the shift: --no-shift)",
                self.inner.spec()
            ),
            Err(why) => why,
        })
    }
}

impl TorusSampler for Box<dyn TorusSampler> {
    fn deterministic(&self) -> bool {
        (**self).deterministic()
    }
    fn deterministic_spectrum(&self) -> bool {
        (**self).deterministic_spectrum()
    }
    fn name(&self) -> &'static str {
        (**self).name()
    }
    fn spec(&self) -> String {
        (**self).spec()
    }
    fn dim(&self) -> usize {
        (**self).dim()
    }
    fn check_n(&self, n: usize) -> Result<()> {
        (**self).check_n(n)
    }
    fn sample(&self, n: usize, rng: &mut Stream) -> Result<PointSet> {
        (**self).sample(n, rng)
    }
    fn spectrum_model(&self, n: usize) -> Option<Box<dyn SpectrumModel>> {
        (**self).spectrum_model(n)
    }
    fn homogeneous(&self) -> bool {
        (**self).homogeneous()
    }
    fn profile(&self) -> Option<ProfileClass> {
        (**self).profile()
    }
    fn stream_tag(&self) -> String {
        (**self).stream_tag()
    }
    fn realizations(&self, n: usize) -> Option<usize> {
        (**self).realizations(n)
    }
    fn external(&self) -> Option<String> {
        (**self).external()
    }
    fn content_digest(&self, n: usize) -> Result<Option<u64>> {
        (**self).content_digest(n)
    }
    fn prepare(&self, n: usize, seed: u64, realizations: usize) -> Result<()> {
        (**self).prepare(n, seed, realizations)
    }
    fn fixed_n(&self) -> Option<usize> {
        (**self).fixed_n()
    }
    fn nested_scramble(&self) -> std::result::Result<super::NestedScramble, String> {
        (**self).nested_scramble()
    }
}
