//! Latin hypercube (N-rooks) sampling: along every axis, one point in each of N slabs.

use crate::domain::PointSet;
use crate::domain::torus::in_stratum;
use crate::error::Result;
use crate::rng::{Stream, permutation, uniform};
use crate::sampler::descriptor::{Cost, Descriptor, Dims, Family, SlopeCheck, TorusDescriptor};
use crate::sampler::{TorusSampler, check_positive};
use crate::spectrum::{LatinHypercubeSpectrum, SpectrumModel};
use crate::theory::ProfileClass;

/// Latin hypercube sampling: point k has coordinate i equal to
/// (π_i(k) + u)/N with independent uniform permutations π_i and jitters u.
/// Its slabs are fixed, so it is not homogeneous (§3.1).
#[derive(Debug, Clone, Copy)]
pub struct LatinHypercube {
    /// The dimension d.
    pub dim: usize,
}

impl TorusSampler for LatinHypercube {
    fn name(&self) -> &'static str {
        DESCRIPTOR.name
    }
    fn spec(&self) -> String {
        format!("latin-hypercube:dim={}", self.dim)
    }
    fn dim(&self) -> usize {
        self.dim
    }
    fn check_n(&self, n: usize) -> Result<()> {
        check_positive(n)
    }
    fn sample(&self, n: usize, rng: &mut Stream) -> Result<PointSet> {
        self.check_n(n)?;
        let perms: Vec<Vec<usize>> = (0..self.dim).map(|_| permutation(rng, n)).collect();
        let mut p = PointSet::with_capacity(self.dim, n);
        for k in 0..n {
            for perm in &perms {
                p.coords.push(in_stratum(perm[k], uniform(rng), n));
            }
        }
        Ok(p)
    }
    fn spectrum_model(&self, n: usize) -> Option<Box<dyn SpectrumModel>> {
        Some(Box::new(LatinHypercubeSpectrum {
            dim: self.dim,
            n: n as u64,
        }))
    }
    fn homogeneous(&self) -> bool {
        false
    }
    fn profile(&self) -> Option<ProfileClass> {
        // Off the axes the mean spectrum is 1 + O(1/N): a constant profile.
        Some(ProfileClass::Constant)
    }
}

/// The registry entry.
pub const DESCRIPTOR: TorusDescriptor = Descriptor {
    name: "latin-hypercube",
    summary: "Latin hypercube (N-rooks): one point in each of N slabs along every axis",
    keys: &[],
    valid_n: "any N >= 1",
    dims: Dims::Any,
    cost: Cost::Fast,
    family: Family::Paper,
    cache: None,
    paper: None,
    slope: SlopeCheck::RATE,
    build: |_, dim| Ok(Box::new(LatinHypercube { dim })),
};
