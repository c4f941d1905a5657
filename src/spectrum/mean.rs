//! The mean periodogram of a sampler over M realizations, in parallel and deterministic.
//!
//! The functions without a suffix run the exact kernel; the `_est` ones take
//! an [`Estimator`] (the exact kernel, the NUFFT, or the cheaper of the two).

use super::SpectrumGrid;
use super::estimator::{Estimator, PeriodogramPlan};
use crate::domain::PointSet;
use crate::error::{Error, Param, Result};
use rayon::prelude::*;

/// Realizations per parallel task. Tasks are summed in index order, so the
/// result does not depend on the thread count.
const BLOCK: usize = 8;
/// Tasks per wave: bounds memory at WAVE grids.
const WAVE: usize = 32;

pub use super::grid::{MAX_GRID, check_grid};

/// What a mean periodogram needs of a point process on T^d: its dimension,
/// which N it accepts, and realization r at N. Every
/// [`crate::sampler::TorusSampler`] is one (realization r drawn from
/// `stream(seed, stream_tag, n, r)`); the trait keeps this module below the
/// samplers in the layering.
pub trait TorusPoints: Sync {
    /// The dimension d.
    fn points_dim(&self) -> usize;
    /// Checks that N is valid.
    fn check_points(&self, n: usize) -> Result<()>;
    /// Realization r of N points under `seed`.
    fn realization(&self, n: usize, seed: u64, r: u64) -> Result<PointSet>;
}

/// The mean periodogram ⟨P_S(ω)⟩ on ‖ω‖∞ ≤ k over realizations 0..m of `sampler`
/// at N = n, realization r drawn from `stream(seed, sampler.stream_tag(), n, r)`.
pub fn mean_periodogram(
    sampler: &(impl TorusPoints + ?Sized),
    n: usize,
    m: usize,
    seed: u64,
    k: u64,
) -> Result<SpectrumGrid> {
    mean_periodogram_est(sampler, n, m, seed, k, Estimator::Exact)
}

/// [`mean_periodogram`] by the given estimator. With [`Estimator::Exact`] it
/// is [`mean_periodogram`], bit for bit.
pub fn mean_periodogram_est(
    sampler: &(impl TorusPoints + ?Sized),
    n: usize,
    m: usize,
    seed: u64,
    k: u64,
    estimator: Estimator,
) -> Result<SpectrumGrid> {
    mean_periodogram_with_est(sampler, n, m, seed, k, estimator, |_| 0.0).map(|(g, _)| g)
}

/// The mean periodogram of given point sets (e.g. read from a file).
pub fn mean_periodogram_of(sets: &[PointSet], k: u64) -> Result<SpectrumGrid> {
    mean_periodogram_of_est(sets, k, Estimator::Exact)
}

/// [`mean_periodogram_of`] by the given estimator.
pub fn mean_periodogram_of_est(
    sets: &[PointSet],
    k: u64,
    estimator: Estimator,
) -> Result<SpectrumGrid> {
    let Some(first) = sets.first() else {
        return Err(Error::param(
            Param::Input,
            "(empty)",
            "at least one realization",
        ));
    };
    check_grid(first.dim, k)?;
    mean_over_with(
        first.dim,
        k,
        first.len(),
        sets.len(),
        estimator,
        |r| Ok(sets[r].clone()),
        |_| 0.0,
    )
    .map(|(g, _)| g)
}

/// The mean periodogram, and `each(P_r)` for every realization r in order:
/// a scalar per realization (such as a prediction linear in P_r), from which
/// a standard error follows.
fn mean_over_with(
    dim: usize,
    k: u64,
    n: usize,
    m: usize,
    estimator: Estimator,
    realization: impl Fn(usize) -> Result<PointSet> + Sync,
    each: impl Fn(&SpectrumGrid) -> f64 + Sync,
) -> Result<(SpectrumGrid, Vec<f64>)> {
    // One plan, resolved (Auto) and set up once; each task works on a clone.
    let proto = PeriodogramPlan::new(dim, n, k, estimator)?;
    let mut total = SpectrumGrid::zeros(dim, k, n);
    let mut scalars = Vec::with_capacity(m);
    let blocks = m.div_ceil(BLOCK);
    for wave in (0..blocks).step_by(WAVE) {
        let sums: Vec<(SpectrumGrid, Vec<f64>)> = (wave..(wave + WAVE).min(blocks))
            .into_par_iter()
            .map(|b| {
                let mut plan = proto.clone();
                let mut acc = SpectrumGrid::zeros(dim, k, n);
                let mut vals = Vec::new();
                for r in b * BLOCK..((b + 1) * BLOCK).min(m) {
                    let g = plan.compute(&realization(r)?);
                    vals.push(each(&g));
                    acc.accumulate(&g);
                }
                Ok((acc, vals))
            })
            .collect::<Result<_>>()?;
        for (s, v) in &sums {
            total.accumulate(s);
            scalars.extend_from_slice(v);
        }
    }
    Ok((total.into_mean(), scalars))
}

/// [`mean_periodogram`], and `each(P_r)` for every realization in order.
pub fn mean_periodogram_with(
    sampler: &(impl TorusPoints + ?Sized),
    n: usize,
    m: usize,
    seed: u64,
    k: u64,
    each: impl Fn(&SpectrumGrid) -> f64 + Sync,
) -> Result<(SpectrumGrid, Vec<f64>)> {
    mean_periodogram_with_est(sampler, n, m, seed, k, Estimator::Exact, each)
}

/// [`mean_periodogram_with`] by the given estimator.
pub fn mean_periodogram_with_est(
    sampler: &(impl TorusPoints + ?Sized),
    n: usize,
    m: usize,
    seed: u64,
    k: u64,
    estimator: Estimator,
    each: impl Fn(&SpectrumGrid) -> f64 + Sync,
) -> Result<(SpectrumGrid, Vec<f64>)> {
    sampler.check_points(n)?;
    if m == 0 {
        return Err(Error::param(Param::Realizations, 0, "at least 1"));
    }
    check_grid(sampler.points_dim(), k)?;
    mean_over_with(
        sampler.points_dim(),
        k,
        n,
        m,
        estimator,
        |r| sampler.realization(n, seed, r as u64),
        each,
    )
}
