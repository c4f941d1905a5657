//! The mean periodogram of a sampler over M realizations, in parallel and deterministic.
//!
//! The functions without a suffix run the exact kernel; the `_est` ones take
//! an [`Estimator`] (the exact kernel, the NUFFT, or the cheaper of the two).

use super::SpectrumGrid;
use super::estimator::{Estimator, PeriodogramPlan};
use crate::budget;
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
    /// Realizations 0..m of N points under `seed` are about to be drawn
    /// (see `TorusSampler::prepare`); the default does nothing.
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
    mean_periodogram_with_est(sampler, n, m, seed, k, estimator, |_| 0.0, |_| ())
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
        |_| (),
    )
}

/// Checks a mean periodogram of m realizations of N points on the grid
/// ‖ω‖∞ ≤ K against the memory budget (an error on K) and the work cap (an
/// error on `realizations`), before it allocates. `plan` is the resolved
/// workspace; None before it is built (the exact kernel's then stands for it). The parallel tasks in flight are at most the threads.
pub fn check_mean_budget(
    plan: Option<&PeriodogramPlan>,
    dim: usize,
    n: usize,
    m: usize,
    k: u64,
    realizations: Param,
) -> Result<()> {
    let cells = (2.0 * k as f64 + 1.0).powi(dim as i32);
    let grid = 8.0 * cells;
    let tasks = (m.div_ceil(BLOCK).min(WAVE)) as f64;
    let in_flight = tasks.min(rayon::current_num_threads() as f64);
    let workspace = plan.map_or(super::periodogram::workspace_bytes(dim, k), |p| {
        p.workspace_bytes(n)
    });
    // The running total (one grid); a wave's block sums, collected before
    // they are added (one grid per task); per task in flight, a clone of the
    // plan's workspace, its block sum and the realization's periodogram (two
    // grids), and the realization's points twice (the sampler's set and a
    // wrapper's copy, N·d doubles each).
    let bytes =
        grid + tasks * grid + in_flight * (workspace + 2.0 * grid + 16.0 * n as f64 * dim as f64);
    budget::check_memory(
        Param::MaxFreq,
        k,
        bytes,
        &format!("a mean periodogram on the (2K+1)^{dim} = {cells:.0} frequencies of the grid"),
    )?;
    // Per realization: the periodogram and the N·d coordinates drawn.
    let per = plan.map_or(n as f64 * cells, |p| p.evaluations(n, dim, k));
    budget::check_work(
        realizations,
        m,
        m as f64 * (per + n as f64 * dim as f64),
        &format!("{m} periodograms of N = {n} points on {cells:.0} frequencies"),
    )
}

/// The mean periodogram, and `each(P_r)` for every realization r, handed to
/// `sink` in realization order: a scalar per realization (such as a
/// prediction linear in P_r), from which a standard error follows. Nothing
/// per realization is kept: memory is a wave of block sums.
#[allow(clippy::too_many_arguments)]
fn mean_over_with(
    dim: usize,
    k: u64,
    n: usize,
    m: usize,
    estimator: Estimator,
    realization: impl Fn(usize) -> Result<PointSet> + Sync,
    each: impl Fn(&SpectrumGrid) -> f64 + Sync,
    mut sink: impl FnMut(f64),
) -> Result<SpectrumGrid> {
    check_mean_budget(None, dim, n, m, k, Param::Realizations)?;
    // One plan, resolved (Auto) and set up once; each task works on a clone.
    let proto = PeriodogramPlan::new(dim, n, k, estimator)?;
    check_mean_budget(Some(&proto), dim, n, m, k, Param::Realizations)?;
    let mut total = SpectrumGrid::zeros(dim, k, n);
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
            v.iter().for_each(|&x| sink(x));
        }
    }
    Ok(total.into_mean())
}

/// [`mean_periodogram`], and `each(P_r)` for every realization, handed to
/// `sink` in realization order.
pub fn mean_periodogram_with(
    sampler: &(impl TorusPoints + ?Sized),
    n: usize,
    m: usize,
    seed: u64,
    k: u64,
    each: impl Fn(&SpectrumGrid) -> f64 + Sync,
    sink: impl FnMut(f64),
) -> Result<SpectrumGrid> {
    mean_periodogram_with_est(sampler, n, m, seed, k, Estimator::Exact, each, sink)
}

/// [`mean_periodogram_with`] by the given estimator.
#[allow(clippy::too_many_arguments)]
pub fn mean_periodogram_with_est(
    sampler: &(impl TorusPoints + ?Sized),
    n: usize,
    m: usize,
    seed: u64,
    k: u64,
    estimator: Estimator,
    each: impl Fn(&SpectrumGrid) -> f64 + Sync,
    sink: impl FnMut(f64),
) -> Result<SpectrumGrid> {
    sampler.check_points(n)?;
    if m == 0 {
        return Err(Error::param(Param::Realizations, 0, "at least 1"));
    }
    check_grid(sampler.points_dim(), k)?;
    sampler.prepare_points(n, seed, m)?;
    mean_over_with(
        sampler.points_dim(),
        k,
        n,
        m,
        estimator,
        |r| sampler.realization(n, seed, r as u64),
        each,
        sink,
    )
}
