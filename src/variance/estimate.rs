//! Measured variance of the estimator I_N = (µ(T^d)/N)·Σ_k F(s_k) (eq. 1) over T trials.

use super::Moments;
use crate::budget;
use crate::domain::sphere::{HEMISPHERE_MEASURE, SPHERE_MEASURE};
use crate::error::{Error, Param, Result};
use crate::integrand::TorusIntegrand;
use crate::integrand::sphere::SphereIntegrand;
use crate::rng::stream;
use crate::sampler::TorusSampler;
use crate::sampler::sphere::{SphereDomain, SphereSampler};
use rayon::prelude::*;
use serde::Serialize;

/// Trials per block of moments; blocks are merged in index order.
const BLOCK: usize = 64;
/// Blocks per wave: bounds the blocks' moments kept at once.
const WAVE: usize = 1024;

/// Refuses T trials of N points whose work is over the cap: each trial
/// draws N points (d ≤ 16 coordinates, counted as one evaluation each) and
/// evaluates F at each, about 2N evaluations a trial.
pub fn check_trials(n: usize, trials: usize) -> Result<()> {
    budget::check_work(
        Param::Trials,
        trials,
        2.0 * trials as f64 * n as f64,
        &format!("{trials} trials of N = {n} points"),
    )
}

/// Refuses T trials of N points in dimension `dim` whose memory is over the
/// budget: each trial in flight (at most one per thread) holds its points
/// three times (the sampler's set, a wrapper's copy such as the shift, the
/// integrand's view), N·d doubles each; a sampler's own working memory is
/// its own to check.
pub fn check_trial_memory(n: usize, dim: usize) -> Result<()> {
    let threads = rayon::current_num_threads() as f64;
    budget::check_memory(
        Param::N,
        n,
        threads * 3.0 * budget::bytes_of::<f64>(n as f64 * dim as f64),
        &format!("{threads} trials in flight of N points in d = {dim}"),
    )
}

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
    check_trial_memory(n, sampler.dim())?;
    check_held(sampler.realizations(n), sampler.external(), trials)?;
    sampler.prepare(n, seed, trials)?;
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
    check_trial_memory(n, 3)?;
    check_held(sampler.realizations(n), sampler.external(), trials)?;
    sampler.prepare(n, seed, trials)?;
    let tag = sampler.stream_tag();
    measure_with(n, trials, f.integral(), mu, |t| {
        let points = sampler.sample(n, &mut stream(seed, &tag, n as u64, t))?;
        Ok(points.points().map(|p| f.value(p)).sum())
    })
}

/// Refuses more trials than a sampler from outside holds realizations
/// (`held`: its R at N, `source`: where they come from).
pub fn check_held(held: Option<usize>, source: Option<String>, trials: usize) -> Result<()> {
    match held {
        Some(r) if trials > r => Err(Error::param(
            Param::Trials,
            trials,
            format!(
                "{} holds {r} realizations; at most {r}",
                source.unwrap_or_else(|| "the sampler".into())
            ),
        )),
        _ => Ok(()),
    }
}

/// The shared trial loop: `sum_of_trial(t)` returns Σ_k F(s_k) for trial t;
/// I_N = µ·sum/N. Trials run in parallel; their moments are taken in blocks
/// and the blocks merged in index order, whatever the threads.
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
    check_trials(n, trials)?;
    // A wave of blocks at a time: its trials' values are computed in
    // parallel, one trial a task (the optimizing samplers' 64 trials are one
    // block, which as a task would run on one thread), then each block's
    // moments are pushed in trial order and merged into the total in block
    // order: the same pushes and merges as one pass over all blocks, with
    // memory bounded by a wave's values.
    let blocks = trials.div_ceil(BLOCK);
    let mut total = Moments::default();
    for wave in (0..blocks).step_by(WAVE) {
        let trial_range = wave * BLOCK..((wave + WAVE) * BLOCK).min(trials);
        let values: Vec<f64> = trial_range
            .into_par_iter()
            .map(|t| Ok(mu * sum_of_trial(t as u64)? / n as f64 - exact))
            .collect::<Result<_>>()?;
        for block in values.chunks(BLOCK) {
            let mut m = Moments::default();
            block.iter().for_each(|&x| m.push(x));
            total.merge(&m);
        }
    }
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
