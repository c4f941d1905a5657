//! White noise: N independent uniform points on T^d.

use crate::domain::PointSet;
use crate::error::Result;
use crate::rng::{Stream, uniform};
use crate::sampler::descriptor::{Cost, Descriptor, Dims, Family, SlopeCheck, TorusDescriptor};
use crate::sampler::{TorusSampler, check_positive};
use crate::spectrum::{SpectrumModel, WhiteSpectrum};
use crate::theory::ProfileClass;

/// White noise. ⟨P_S(ω)⟩ = 1 for ω ≠ 0 (§7.3): a constant profile, γ = 1.
#[derive(Debug, Clone, Copy)]
pub struct White {
    /// The dimension d.
    pub dim: usize,
}

impl TorusSampler for White {
    fn name(&self) -> &'static str {
        DESCRIPTOR.name
    }
    fn spec(&self) -> String {
        format!("white:dim={}", self.dim)
    }
    fn dim(&self) -> usize {
        self.dim
    }
    fn check_n(&self, n: usize) -> Result<()> {
        check_positive(n)
    }
    fn sample(&self, n: usize, rng: &mut Stream) -> Result<PointSet> {
        self.check_n(n)?;
        let mut p = PointSet::with_capacity(self.dim, n);
        p.coords.extend((0..n * self.dim).map(|_| uniform(rng)));
        Ok(p)
    }
    fn spectrum_model(&self, _n: usize) -> Option<Box<dyn SpectrumModel>> {
        Some(Box::new(WhiteSpectrum { dim: self.dim }))
    }
    fn homogeneous(&self) -> bool {
        true
    }
    fn profile(&self) -> Option<ProfileClass> {
        Some(ProfileClass::Constant)
    }
}

/// The registry entry: white noise, §7's constant profile γ = 1.
pub const DESCRIPTOR: TorusDescriptor = Descriptor {
    name: "white",
    summary: "white noise: N independent uniform points",
    keys: &[],
    valid_n: "any N >= 1",
    dims: Dims::Any,
    cost: Cost::Fast,
    family: Family::Paper,
    cache: None,
    paper: None,
    slope: SlopeCheck::RATE,
    build: |_, dim| Ok(Box::new(White { dim })),
};
