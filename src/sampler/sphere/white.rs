//! White noise on S²: N independent uniform directions.

use super::SphereSampler;
use crate::domain::PointSet;
use crate::domain::sphere::uniform_point;
use crate::error::Result;
use crate::rng::Stream;
use crate::sampler::check_positive;

/// White noise; its mean angular spectrum is 1 for every l ≥ 1.
#[derive(Debug, Clone, Copy)]
pub struct SphereWhite;

impl SphereSampler for SphereWhite {
    fn spec(&self) -> String {
        "white".into()
    }
    fn check_n(&self, n: usize) -> Result<()> {
        check_positive(n)
    }
    fn sample(&self, n: usize, rng: &mut Stream) -> Result<PointSet> {
        self.check_n(n)?;
        let mut p = PointSet::with_capacity(3, n);
        for _ in 0..n {
            p.coords.extend(uniform_point(rng));
        }
        Ok(p)
    }
    fn homogeneous(&self) -> bool {
        true
    }
    fn is_white(&self) -> bool {
        true
    }
    fn profile(&self) -> Option<crate::theory::Profile> {
        Some(crate::theory::Profile::Constant)
    }
}
