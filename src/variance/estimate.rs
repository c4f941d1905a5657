//! Measured variance of the estimator I_N = (µ(T^d)/N)·Σ_k F(s_k) (eq. 1) over T trials.

use super::Moments;
use crate::domain::sphere::{HEMISPHERE_MEASURE, SPHERE_MEASURE};
use crate::error::{Error, Param, Result};
use crate::integrand::TorusIntegrand;
use crate::integrand::sphere::SphereIntegrand;
use crate::rng::stream;
use crate::sampler::TorusSampler;
use crate::sampler::sphere::{SphereDomain, SphereSampler};
use rayon::prelude::*;
use serde::Serialize;

/// Trials per parallel block; blocks are merged in index order.
const BLOCK: usize = 64;

/// The measured statistics of I_N over T trials.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
pub struct Measurement {
    /// N.
    pub n: usize,
    /// T.
    pub trials: usize,
    /// The mean of I_N over the trials.
    pub mean: f64,
    /// mean − ∫F: the error of the mean estimate against the exact integral.
    pub bias: f64,
    /// The standard error of the mean, s/√T.
    pub bias_se: f64,
    /// The unbiased sample variance s² of I_N.
    pub variance: f64,
    /// The standard error of s² (from the fourth central moment).
    pub variance_se: f64,
    /// True when s is within a few rounding errors of f64 summation, so the
    /// variance measures floating-point noise rather than the sampler.
    pub resolution_limited: bool,
}

/// Runs T trials of I_N. Trial t uses the stream `(seed, sampler.stream_tag(), N, t)`,
/// so trial t sees exactly the points that `mcvar sample` writes as realization t.
/// Errors `I_N − ∫F` are accumulated (not I_N), which keeps their digits.
pub fn measure(
    sampler: &dyn TorusSampler,
    f: &dyn TorusIntegrand,
    n: usize,
    trials: usize,
    seed: u64,
) -> Result<Measurement> {
    sampler.check_n(n)?;
    if sampler.dim() != f.dim() {
        return Err(Error::param(
            Param::Dim,
            sampler.dim(),
            format!("the integrand {} lives in d = {}", f.spec(), f.dim()),
        ));
    }
    let tag = sampler.stream_tag();
    measure_with(n, trials, f.integral(), 1.0, |t| {
        let points = sampler.sample(n, &mut stream(seed, &tag, n as u64, t))?;
        Ok(points.points().map(|p| f.value(p)).sum())
    })
}

/// Runs T trials of I_N = (µ/N)Σ F(s_k) on S² (µ = 4π) or H² (µ = 2π).
pub fn measure_sphere(
    sampler: &dyn SphereSampler,
    f: &dyn SphereIntegrand,
    n: usize,
    trials: usize,
    seed: u64,
) -> Result<Measurement> {
    sampler.check_n(n)?;
    if sampler.domain() != f.domain() {
        return Err(Error::param(
            Param::Domain,
            format!("{:?}", sampler.domain()).to_lowercase(),
            format!("the integrand {} lives on the {:?}", f.spec(), f.domain()).to_lowercase(),
        ));
    }
    let mu = match f.domain() {
        SphereDomain::Sphere => SPHERE_MEASURE,
        SphereDomain::Hemisphere => HEMISPHERE_MEASURE,
    };
    let tag = sampler.stream_tag();
    measure_with(n, trials, f.integral(), mu, |t| {
        let points = sampler.sample(n, &mut stream(seed, &tag, n as u64, t))?;
        Ok(points.points().map(|p| f.value(p)).sum())
    })
}

/// The shared trial loop: `sum_of_trial(t)` returns Σ_k F(s_k) for trial t;
/// I_N = µ·sum/N. Blocks of trials run in parallel and merge in index order.
pub fn measure_with(
    n: usize,
    trials: usize,
    exact: f64,
    mu: f64,
    sum_of_trial: impl Fn(u64) -> Result<f64> + Sync,
) -> Result<Measurement> {
    if trials < 4 {
        return Err(Error::param(
            Param::Trials,
            trials,
            "at least 4 (the variance's standard error needs 4)",
        ));
    }
    let blocks: Vec<Moments> = (0..trials.div_ceil(BLOCK))
        .into_par_iter()
        .map(|b| {
            let mut m = Moments::default();
            for t in b * BLOCK..((b + 1) * BLOCK).min(trials) {
                let sum = sum_of_trial(t as u64)?;
                m.push(mu * sum / n as f64 - exact);
            }
            Ok(m)
        })
        .collect::<Result<_>>()?;
    let mut total = Moments::default();
    blocks.iter().for_each(|b| total.merge(b));
    let variance = total.variance();
    // Rounding of a sum of N terms of size ≤ |∫F|-ish: a few ε·|∫F|·√N in I_N.
    let scale = exact.abs().max(mu * 1e-3);
    let floor = 64.0 * f64::EPSILON * scale * (n as f64).sqrt();
    Ok(Measurement {
        n,
        trials,
        mean: exact + total.mean,
        bias: total.mean,
        bias_se: total.mean_se(),
        variance,
        variance_se: total.variance_se(),
        resolution_limited: variance.sqrt() <= floor,
    })
}
