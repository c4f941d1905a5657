//! White noise on S²: N independent uniform directions.

use super::SphereSampler;
use crate::domain::PointSet;
use crate::domain::sphere::uniform_point;
use crate::error::Result;
use crate::rng::Stream;
use crate::sampler::check_positive;
use crate::sampler::descriptor::{Cost, Descriptor, Dims, Family, SlopeCheck, SphereDescriptor};
use crate::theory::bounds::PaperBounds;
use crate::theory::profile::SpectralProfile;

/// White noise; its mean angular spectrum is 1 for every l ≥ 1.
#[derive(Debug, Clone, Copy)]
pub struct SphereWhite;

impl SphereSampler for SphereWhite {
    fn name(&self) -> &'static str {
        DESCRIPTOR.name
    }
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
    fn profile(&self) -> Option<crate::theory::ProfileClass> {
        Some(crate::theory::ProfileClass::Constant)
    }
}

/// The registry entry: Fig. 5(a), constant bounds 0.7 and 1.3.
pub const DESCRIPTOR: SphereDescriptor = Descriptor {
    name: "white",
    summary: "white noise: N independent uniform directions",
    keys: &[],
    valid_n: "any N >= 1",
    dims: Dims::Only(2),
    cost: Cost::Fast,
    family: Family::Paper,
    cache: None,
    paper: Some(|| {
        PaperBounds::new(
            "5(a)",
            SpectralProfile::constant(0.7),
            SpectralProfile::constant(1.3),
        )
    }),
    slope: SlopeCheck::RATE,
    build: |_| Ok(Box::new(SphereWhite)),
};
