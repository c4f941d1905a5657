//! The regular grid of cell centres: points (i + 1/2)/k, i ∈ {0..k−1}^d, N = k^d.

use crate::domain::PointSet;
use crate::error::Result;
use crate::rng::Stream;
use crate::sampler::descriptor::{Cost, Descriptor, Dims, Family, SlopeCheck, TorusDescriptor};
use crate::sampler::{TorusSampler, perfect_power_root};
use crate::spectrum::{RegularSpectrum, SpectrumModel};
use crate::theory::ProfileClass;

/// The regular grid. Deterministic, hence not homogeneous; shifted, its
/// periodogram is N on the dual lattice kZ^d and 0 elsewhere off DC.
#[derive(Debug, Clone, Copy)]
pub struct Regular {
    /// The dimension d.
    pub dim: usize,
}

/// Writes the cell index `index` (< k^d) of a k^d grid as d digits in base k,
/// the first coordinate varying slowest.
pub(crate) fn cell_digits(mut index: usize, k: usize, digits: &mut [usize]) {
    for d in digits.iter_mut().rev() {
        *d = index % k;
        index /= k;
    }
}

impl TorusSampler for Regular {
    fn name(&self) -> &'static str {
        DESCRIPTOR.name
    }
    fn spec(&self) -> String {
        format!("regular:dim={}", self.dim)
    }
    fn dim(&self) -> usize {
        self.dim
    }
    fn check_n(&self, n: usize) -> Result<()> {
        perfect_power_root(n, self.dim, "regular").map(|_| ())
    }
    fn sample(&self, n: usize, _rng: &mut Stream) -> Result<PointSet> {
        let k = perfect_power_root(n, self.dim, "regular")?;
        let mut p = PointSet::with_capacity(self.dim, n);
        let mut digits = vec![0; self.dim];
        for i in 0..n {
            cell_digits(i, k, &mut digits);
            p.coords
                .extend(digits.iter().map(|&c| (c as f64 + 0.5) / k as f64));
        }
        Ok(p)
    }
    fn spectrum_model(&self, n: usize) -> Option<Box<dyn SpectrumModel>> {
        let k = perfect_power_root(n, self.dim, "regular").ok()?;
        Some(Box::new(RegularSpectrum {
            dim: self.dim,
            k: k as u64,
        }))
    }
    fn deterministic(&self) -> bool {
        true
    }
    fn homogeneous(&self) -> bool {
        false
    }
    fn profile(&self) -> Option<ProfileClass> {
        // Zero below the first alias k = N^{1/d}: a step at α = 1, γ = N on the
        // lattice (the step's worst-case rate, E–32, depends on α only).
        Some(ProfileClass::Step { alpha: 1.0 })
    }
}

/// The registry entry.
pub const DESCRIPTOR: TorusDescriptor = Descriptor {
    name: "regular",
    summary: "regular grid of cell centres (i + 1/2)/k",
    keys: &[],
    valid_n: "N = k^d",
    dims: Dims::Any,
    cost: Cost::Fast,
    family: Family::Paper,
    cache: None,
    paper: None,
    slope: SlopeCheck::RATE,
    build: |_, dim| Ok(Box::new(Regular { dim })),
};
