//! The mean angular spectrum of a sphere or hemisphere sampler over M
//! realizations, in parallel and deterministic: each realization's spectrum
//! is computed on its own (any thread) and they are summed in index order,
//! a wave of realizations at a time.

use super::angular::{
    AngularEstimator, angular_spectrum, angular_spectrum_bounded, evaluations,
    hemisphere_from_folded, workspace_bytes,
};
use crate::budget;
use crate::domain::PointSet;
use crate::error::{Error, Param, Result};
use rayon::prelude::*;
use serde::Serialize;

/// The largest lmax mcvar computes.
pub const MAX_LMAX: usize = 4096;

/// A mean angular spectrum P̆_S(l), l = 0..=lmax.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AngularSpectrum {
    /// The largest degree L.
    pub lmax: usize,
    /// Points per realization.
    pub n: usize,
    /// Realizations averaged (0 for a closed form).
    pub realizations: usize,
    /// The domain: spectra on H² have only even degrees.
    pub hemisphere: bool,
    /// P̆_S(l) for l = 0..=L; P̆_S(0) = N.
    pub power: Vec<f64>,
    /// Each realization's P_S(l), kept so that quantities linear in the
    /// spectrum (S–24) get a standard error ([`mean_angular_spectrum`]);
    /// empty from [`mean_angular_power`]. Not serialized.
    #[serde(skip)]
    pub each: Vec<Vec<f64>>,
}

/// Checks 1 ≤ lmax ≤ MAX_LMAX.
pub fn check_lmax(lmax: usize) -> Result<()> {
    if lmax == 0 || lmax > MAX_LMAX {
        return Err(Error::param(
            Param::Lmax,
            lmax,
            format!("an integer from 1 to {MAX_LMAX}"),
        ));
    }
    Ok(())
}

/// The spectrum of one set on `domain` (see [`super::angular`]).
pub fn spectrum_of(
    points: &PointSet,
    lmax: usize,
    hemisphere: bool,
    est: AngularEstimator,
) -> Vec<f64> {
    let p = angular_spectrum(points, lmax, est);
    if hemisphere {
        hemisphere_from_folded(p)
    } else {
        p
    }
}

/// [`spectrum_of`] with the fast estimator's bound F5 (zero for the exact
/// estimators; zeroed with the spectrum at odd l on H²).
pub fn spectrum_and_bound_of(
    points: &PointSet,
    lmax: usize,
    hemisphere: bool,
    est: AngularEstimator,
) -> (Vec<f64>, Vec<f64>) {
    let (p, b) = match est {
        AngularEstimator::Fast { tolerance } => angular_spectrum_bounded(points, lmax, tolerance),
        _ => (angular_spectrum(points, lmax, est), vec![0.0; lmax + 1]),
    };
    if hemisphere {
        (hemisphere_from_folded(p), hemisphere_from_folded(b))
    } else {
        (p, b)
    }
}

/// Realizations per wave: computed in parallel, then added in index order.
const WAVE: usize = 64;

/// Checks a mean angular spectrum of m realizations of N points to degree L
/// against the memory budget (an error on L, or on `realizations` when the
/// realizations' spectra are kept) and the work cap (on `realizations`),
/// before it allocates.
pub fn check_angular_budget(
    n: usize,
    m: usize,
    lmax: usize,
    est: AngularEstimator,
    keep_each: bool,
    realizations: Param,
) -> Result<()> {
    if let AngularEstimator::Fast { tolerance } = est {
        super::angular_fast::check_fast(lmax, tolerance)?;
    }
    let spectrum = 8.0 * (lmax as f64 + 1.0) + 24.0;
    let threads = rayon::current_num_threads();
    let in_flight = m.min(WAVE).min(threads) as f64;
    // The total and a wave's spectra (WAVE + 1 spectra of L + 1 doubles);
    // per realization in flight (at most one per thread), its points twice
    // (the sampler's set and a wrapper's copy, 3N doubles each) and the
    // estimator's workspace.
    let bytes = spectrum * (1.0 + m.min(WAVE) as f64)
        + in_flight * (48.0 * n as f64 + workspace_bytes(n, lmax, est, threads));
    let what = format!("a mean angular spectrum of N = {n} points to L = {lmax}");
    budget::check_memory(Param::Lmax, lmax, bytes, &what)?;
    if keep_each {
        // Every realization's spectrum, kept for the prediction's standard error.
        budget::check_memory(
            realizations.clone(),
            m,
            bytes + m as f64 * spectrum,
            &format!("{what}, keeping each of the {m} realizations' spectra"),
        )?;
    }
    budget::check_work(
        realizations,
        m,
        m as f64 * (evaluations(n, lmax, est) + 3.0 * n as f64),
        &format!("{m} angular spectra of N = {n} points to L = {lmax}"),
    )
}

#[allow(clippy::too_many_arguments)]
fn mean_over(
    n: usize,
    m: usize,
    lmax: usize,
    hemisphere: bool,
    est: AngularEstimator,
    keep_each: bool,
    realizations: Param,
    realization: impl Fn(usize) -> Result<PointSet> + Sync,
) -> Result<AngularSpectrum> {
    mean_and_bound_over(
        n,
        m,
        lmax,
        hemisphere,
        est,
        keep_each,
        realizations,
        realization,
    )
    .map(|(s, _)| s)
}

/// [`mean_over`] with the mean of the realizations' bounds F5 (fast
/// estimator; zeros otherwise): the mean's error is within it.
#[allow(clippy::too_many_arguments)]
fn mean_and_bound_over(
    n: usize,
    m: usize,
    lmax: usize,
    hemisphere: bool,
    est: AngularEstimator,
    keep_each: bool,
    realizations: Param,
    realization: impl Fn(usize) -> Result<PointSet> + Sync,
) -> Result<(AngularSpectrum, Vec<f64>)> {
    check_angular_budget(n, m, lmax, est, keep_each, realizations)?;
    let fast = matches!(est, AngularEstimator::Fast { .. });
    let mut bound = vec![0.0; lmax + 1];
    // A wave of realizations at a time, each wave's spectra added into the
    // total in index order: the same additions in the same order as one pass
    // over all of them, with a wave's spectra in memory (and every one only
    // when `keep_each`).
    let mut total = vec![0.0; lmax + 1];
    let mut each = Vec::new();
    for wave in (0..m).step_by(WAVE) {
        let spectra: Vec<Vec<f64>> = if fast {
            let both: Vec<(Vec<f64>, Vec<f64>)> = (wave..(wave + WAVE).min(m))
                .into_par_iter()
                .map(|r| {
                    Ok(spectrum_and_bound_of(
                        &realization(r)?,
                        lmax,
                        hemisphere,
                        est,
                    ))
                })
                .collect::<Result<_>>()?;
            both.into_iter()
                .map(|(p, b)| {
                    bound.iter_mut().zip(&b).for_each(|(a, v)| *a += v);
                    p
                })
                .collect()
        } else {
            (wave..(wave + WAVE).min(m))
                .into_par_iter()
                .map(|r| Ok(spectrum_of(&realization(r)?, lmax, hemisphere, est)))
                .collect::<Result<_>>()?
        };
        for s in &spectra {
            total.iter_mut().zip(s).for_each(|(a, v)| *a += v);
        }
        if keep_each {
            each.extend(spectra);
        }
    }
    total.iter_mut().for_each(|v| *v /= m as f64);
    bound.iter_mut().for_each(|v| *v /= m as f64);
    Ok((
        AngularSpectrum {
            lmax,
            n,
            realizations: m,
            hemisphere,
            power: total,
            each,
        },
        bound,
    ))
}

/// What a mean angular spectrum needs of a point process on S² or H²:
/// which N it accepts, whether it lives on H², and realization r at N.
/// Every [`crate::sampler::sphere::SphereSampler`] is one; the trait keeps
/// this module below the samplers in the layering.
pub trait SpherePoints: Sync {
    /// Checks that N is valid.
    fn check_points(&self, n: usize) -> Result<()>;
    /// True on the hemisphere (its even extension has even degrees only).
    fn on_hemisphere(&self) -> bool;
    /// Realization r of N unit vectors under `seed`.
    fn realization(&self, n: usize, seed: u64, r: u64) -> Result<PointSet>;
    /// Realizations 0..m of N points under `seed` are about to be drawn
    /// (see `SphereSampler::prepare`); the default does nothing.
    fn prepare_points(&self, _n: usize, _seed: u64, _m: usize) -> Result<()> {
        Ok(())
    }
    /// Realizations 0..m of N points under `seed`, prepared first, in order.
    fn realizations(&self, n: usize, seed: u64, m: usize) -> Result<Vec<PointSet>> {
        self.prepare_points(n, seed, m)?;
        (0..m as u64)
            .map(|r| self.realization(n, seed, r))
            .collect()
    }
}

/// The mean angular spectrum over realizations 0..m of `sampler` at N = n.
pub fn mean_angular_spectrum(
    sampler: &(impl SpherePoints + ?Sized),
    n: usize,
    m: usize,
    seed: u64,
    lmax: usize,
    est: AngularEstimator,
) -> Result<AngularSpectrum> {
    mean_of_sampler(sampler, n, m, seed, lmax, est, true)
}

/// [`mean_angular_spectrum`] without the realizations' spectra (`each` is
/// empty): memory bounded by a wave of spectra, whatever m; the mean is
/// bitwise the same.
pub fn mean_angular_power(
    sampler: &(impl SpherePoints + ?Sized),
    n: usize,
    m: usize,
    seed: u64,
    lmax: usize,
    est: AngularEstimator,
) -> Result<AngularSpectrum> {
    mean_of_sampler(sampler, n, m, seed, lmax, est, false)
}

/// [`mean_angular_power`] with the mean bound F5 of the fast estimator
/// (zeros for the exact ones): |P̄̃_S(l) − P̄_S(l)| ≤ bound[l].
pub fn mean_angular_power_bounded(
    sampler: &(impl SpherePoints + ?Sized),
    n: usize,
    m: usize,
    seed: u64,
    lmax: usize,
    est: AngularEstimator,
) -> Result<(AngularSpectrum, Vec<f64>)> {
    let hemi = prepare_mean(sampler, n, m, seed, lmax)?;
    mean_and_bound_over(n, m, lmax, hemi, est, false, Param::Realizations, |r| {
        sampler.realization(n, seed, r as u64)
    })
}

/// Checks a mean of `m` realizations of `sampler` at N to `lmax`, prepares
/// them, and says whether the points lie on H².
fn prepare_mean(
    sampler: &(impl SpherePoints + ?Sized),
    n: usize,
    m: usize,
    seed: u64,
    lmax: usize,
) -> Result<bool> {
    sampler.check_points(n)?;
    check_lmax(lmax)?;
    if m == 0 {
        return Err(Error::param(Param::Realizations, 0, "at least 1"));
    }
    sampler.prepare_points(n, seed, m)?;
    Ok(sampler.on_hemisphere())
}

/// [`mean_angular_spectrum`] (`keep_each`) or [`mean_angular_power`].
fn mean_of_sampler(
    sampler: &(impl SpherePoints + ?Sized),
    n: usize,
    m: usize,
    seed: u64,
    lmax: usize,
    est: AngularEstimator,
    keep_each: bool,
) -> Result<AngularSpectrum> {
    let hemi = prepare_mean(sampler, n, m, seed, lmax)?;
    mean_over(n, m, lmax, hemi, est, keep_each, Param::Realizations, |r| {
        sampler.realization(n, seed, r as u64)
    })
}

/// The mean angular spectrum of given sets of unit vectors.
pub fn mean_angular_spectrum_of(
    sets: &[PointSet],
    lmax: usize,
    hemisphere: bool,
) -> Result<AngularSpectrum> {
    mean_angular_spectrum_of_est(sets, lmax, hemisphere, AngularEstimator::Auto).map(|(s, _)| s)
}

/// [`mean_angular_spectrum_of`] by a given estimator, with the mean bound
/// F5 (zeros for the exact estimators).
pub fn mean_angular_spectrum_of_est(
    sets: &[PointSet],
    lmax: usize,
    hemisphere: bool,
    est: AngularEstimator,
) -> Result<(AngularSpectrum, Vec<f64>)> {
    check_lmax(lmax)?;
    let Some(first) = sets.first() else {
        return Err(Error::param(
            Param::Input,
            "(empty)",
            "at least one realization",
        ));
    };
    mean_and_bound_over(
        first.len(),
        sets.len(),
        lmax,
        hemisphere,
        est,
        false,
        Param::Input,
        |r| Ok(sets[r].clone()),
    )
}
