//! The spherical Fibonacci lattice (Marques, Bouville, Ribardière, Santos,
//! Bouatouch, "Spherical Fibonacci point sets for illumination integrals",
//! CGF 2013): z_j = 1 − (2j + 1)/N, φ_j = 2π·frac(j/Φ), Φ = (1 + √5)/2.

use super::SphereSampler;
use crate::domain::PointSet;
use crate::error::Result;
use crate::rng::Stream;
use crate::sampler::check_positive;
use crate::sampler::descriptor::{Cost, Descriptor, Dims, Family, SlopeCheck, SphereDescriptor};
use crate::spectrum::periodogram::frac_product;
use std::f64::consts::TAU;

/// 1/Φ = Φ − 1.
const INV_PHI: f64 = 0.618_033_988_749_894_9;

/// The Fibonacci lattice, any N ≥ 1. Deterministic: homogeneous only rotated.
#[derive(Debug, Clone, Copy)]
pub struct Fibonacci;

impl SphereSampler for Fibonacci {
    fn name(&self) -> &'static str {
        DESCRIPTOR.name
    }
    fn spec(&self) -> String {
        "fibonacci".into()
    }
    fn check_n(&self, n: usize) -> Result<()> {
        check_positive(n)
    }
    fn sample(&self, n: usize, _rng: &mut Stream) -> Result<PointSet> {
        self.check_n(n)?;
        let mut p = PointSet::with_capacity(3, n);
        for j in 0..n {
            let z = 1.0 - (2 * j + 1) as f64 / n as f64;
            // frac(j/Φ) from the exact product, so it keeps its digits at large j.
            let phi = TAU * frac_product(j as f64, INV_PHI);
            let s = (1.0 - z * z).max(0.0).sqrt();
            p.coords.extend([s * phi.cos(), s * phi.sin(), z]);
        }
        Ok(p)
    }
    fn homogeneous(&self) -> bool {
        false
    }
    fn deterministic_spectrum(&self) -> bool {
        true
    }
}

/// The registry entry.
pub const DESCRIPTOR: SphereDescriptor = Descriptor {
    name: "fibonacci",
    summary: "spherical Fibonacci lattice (Marques et al. 2013)",
    keys: &[],
    valid_n: "any N >= 1",
    dims: Dims::Only(2),
    cost: Cost::Fast,
    family: Family::Paper,
    cache: None,
    paper: None,
    slope: SlopeCheck::RATE,
    build: |_| Ok(Box::new(Fibonacci)),
};
