//! Jittered (stratified) sampling: one uniform point in each of the k^d cells of side 1/k.

use super::regular::cell_digits;
use crate::domain::PointSet;
use crate::domain::torus::in_stratum;
use crate::error::Result;
use crate::rng::{Stream, uniform};
use crate::sampler::descriptor::{Cost, Descriptor, Dims, Family, SlopeCheck, TorusDescriptor};
use crate::sampler::{TorusSampler, perfect_power_root};
use crate::spectrum::{JitteredSpectrum, SpectrumModel};
use crate::theory::ProfileClass;
use crate::theory::bounds::PaperBounds;
use crate::theory::profile::SpectralProfile;

/// Jittered sampling, N = k^d. Its strata are fixed, so it is not homogeneous
/// (§3.1); its mean periodogram is E–40, 1 − Π sinc²(πω_i/k).
#[derive(Debug, Clone, Copy)]
pub struct Jittered {
    /// The dimension d.
    pub dim: usize,
}

impl TorusSampler for Jittered {
    fn name(&self) -> &'static str {
        DESCRIPTOR.name
    }
    fn spec(&self) -> String {
        format!("jittered:dim={}", self.dim)
    }
    fn dim(&self) -> usize {
        self.dim
    }
    fn check_n(&self, n: usize) -> Result<()> {
        perfect_power_root(n, self.dim, "jittered").map(|_| ())
    }
    fn sample(&self, n: usize, rng: &mut Stream) -> Result<PointSet> {
        let k = perfect_power_root(n, self.dim, "jittered")?;
        let mut p = PointSet::with_capacity(self.dim, n);
        let mut digits = vec![0; self.dim];
        for i in 0..n {
            cell_digits(i, k, &mut digits);
            for &c in &digits {
                p.coords.push(in_stratum(c, uniform(rng), k));
            }
        }
        Ok(p)
    }
    fn spectrum_model(&self, n: usize) -> Option<Box<dyn SpectrumModel>> {
        let k = perfect_power_root(n, self.dim, "jittered").ok()?;
        Some(Box::new(JitteredSpectrum {
            dim: self.dim,
            k: k as u64,
        }))
    }
    fn homogeneous(&self) -> bool {
        false
    }
    fn profile(&self) -> Option<ProfileClass> {
        // §7.3: bounded by quadratic ramps (b = 2) with α = √3/π.
        Some(ProfileClass::Polynomial { b: 2.0 })
    }
}

/// The registry entry: Fig. 4(a), bounded by ramps of degree 2 with α = √3/π.
pub const DESCRIPTOR: TorusDescriptor = Descriptor {
    name: "jittered",
    summary: "jittered (stratified): one uniform point in each of k^d cells",
    keys: &[],
    valid_n: "N = k^d",
    dims: Dims::Any,
    cost: Cost::Fast,
    family: Family::Paper,
    cache: None,
    paper: Some(|| {
        let alpha = 3f64.sqrt() / std::f64::consts::PI;
        PaperBounds::new(
            "4(a)",
            SpectralProfile::ramp(alpha, 0.5, 2.0),
            SpectralProfile::ramp(alpha, 1.0, 2.0),
        )
    }),
    slope: SlopeCheck::RATE,
    build: |_, dim| Ok(Box::new(Jittered { dim })),
};
