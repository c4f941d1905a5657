//! The Hammersley set (Hammersley 1960): point i of N is (i/N, φ_2(i),
//! φ_3(i), …, φ_{p_{d−1}}(i)), i = 0..N−1, the radical inverses of
//! [`super::halton`] in the first d − 1 primes after i/N. In d = 1 it is the
//! grid i/N. Deterministic; the set depends on N (it is not a sequence).

use super::halton::{PRIMES, QMC_SLOPE, radical_inverse};
use crate::domain::PointSet;
use crate::error::Result;
use crate::rng::Stream;
use crate::sampler::descriptor::{Cost, Descriptor, Dims, Family, TorusDescriptor};
use crate::sampler::{TorusSampler, check_positive};

/// The Hammersley set in d ≤ 16 dimensions.
#[derive(Debug, Clone, Copy)]
pub struct Hammersley {
    /// The dimension d.
    pub dim: usize,
}

impl TorusSampler for Hammersley {
    fn name(&self) -> &'static str {
        DESCRIPTOR.name
    }
    fn spec(&self) -> String {
        format!("hammersley:dim={}", self.dim)
    }
    fn dim(&self) -> usize {
        self.dim
    }
    fn check_n(&self, n: usize) -> Result<()> {
        check_positive(n)
    }
    fn sample(&self, n: usize, _rng: &mut Stream) -> Result<PointSet> {
        self.check_n(n)?;
        let bases = &PRIMES[..self.dim - 1];
        let mut p = PointSet::with_capacity(self.dim, n);
        for i in 0..n as u64 {
            p.coords.push(i as f64 / n as f64);
            p.coords
                .extend(bases.iter().map(|&b| radical_inverse(i, b)));
        }
        Ok(p)
    }
    fn deterministic(&self) -> bool {
        true
    }
    fn homogeneous(&self) -> bool {
        false
    }
}

/// The registry entry.
pub const DESCRIPTOR: TorusDescriptor = Descriptor {
    name: "hammersley",
    summary: "Hammersley set: i/N, then radical inverses of i in the first d-1 primes, d <= 16",
    keys: &[],
    valid_n: "any N >= 1 (the set depends on N)",
    dims: Dims::UpTo(PRIMES.len()),
    cost: Cost::Fast,
    family: Family::Qmc,
    cache: None,
    paper: None,
    slope: QMC_SLOPE,
    build: |_, dim| Ok(Box::new(Hammersley { dim })),
};
