//! The mean angular spectrum of a sphere or hemisphere sampler over M
//! realizations, in parallel and deterministic: each realization's spectrum
//! is computed on its own (any thread) and they are summed in index order.

use super::angular::{AngularEstimator, angular_spectrum, hemisphere_from_folded};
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
    /// spectrum (S–24) get a standard error. Not serialized.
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

fn mean_over(
    n: usize,
    m: usize,
    lmax: usize,
    hemisphere: bool,
    est: AngularEstimator,
    realization: impl Fn(usize) -> Result<PointSet> + Sync,
) -> Result<AngularSpectrum> {
    // Memory: M·(L+1) values, at most a few MB for the recipes here.
    let each: Vec<Vec<f64>> = (0..m)
        .into_par_iter()
        .map(|r| Ok(spectrum_of(&realization(r)?, lmax, hemisphere, est)))
        .collect::<Result<_>>()?;
    let mut total = vec![0.0; lmax + 1];
    for s in &each {
        total.iter_mut().zip(s).for_each(|(a, v)| *a += v);
    }
    total.iter_mut().for_each(|v| *v /= m as f64);
    Ok(AngularSpectrum {
        lmax,
        n,
        realizations: m,
        hemisphere,
        power: total,
        each,
    })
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
    sampler.check_points(n)?;
    check_lmax(lmax)?;
    if m == 0 {
        return Err(Error::param(Param::Realizations, 0, "at least 1"));
    }
    let hemi = sampler.on_hemisphere();
    mean_over(n, m, lmax, hemi, est, |r| {
        sampler.realization(n, seed, r as u64)
    })
}

/// The mean angular spectrum of given sets of unit vectors.
pub fn mean_angular_spectrum_of(
    sets: &[PointSet],
    lmax: usize,
    hemisphere: bool,
) -> Result<AngularSpectrum> {
    check_lmax(lmax)?;
    let Some(first) = sets.first() else {
        return Err(Error::param(
            Param::Input,
            "(empty)",
            "at least one realization",
        ));
    };
    mean_over(
        first.len(),
        sets.len(),
        lmax,
        hemisphere,
        AngularEstimator::Auto,
        |r| Ok(sets[r].clone()),
    )
}
