//! STUB (replaced by the rs branch).
use crate::error::Result;
use crate::integrand::TorusIntegrand;
use crate::sampler::TorusSampler;
/// Stub.
pub fn shift_variance_of(
    _sampler: &dyn TorusSampler,
    _f: &dyn TorusIntegrand,
    _n: usize,
    _seed: u64,
) -> Result<Option<f64>> {
    Ok(None)
}
