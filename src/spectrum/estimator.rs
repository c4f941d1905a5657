//! Which periodogram estimator to run: the exact kernel, the NUFFT, or the
//! cheaper of the two for (d, N, K, ε) by a cost model measured on the
//! development machine.
//!
//! ## The cost model (seconds per realization, one core)
//!
//! Measured with `RAYON_NUM_THREADS=1` on the 2-core AMD EPYC development
//! machine (AVX, no AVX-512), on white-noise sets, d ∈ {1, 2, 3},
//! N ∈ {1, 1024, 8192, 16384}, K from 4 to 1024, ε ∈ {1e-3, 1e-6, 1e-9,
//! 1e-12}, and fitted by least squares on relative errors:
//!
//! - exact ([`Periodogram`]): t = N(2K+1)^d / R_d + N·d·(2K+1)^{d−1}·o_d with
//!   R_1 = 1.1e8, R_2 = 3.9e9, R_3 = 4.2e9 terms/s and o_1 = 0,
//!   o_2 = 7.9e-9 s, o_3 = 2.7e-9 s (the row and column factors). Within 20%
//!   of every measurement.
//! - NUFFT ([`Nufft`]) with width w and fine size n:
//!   t = N·w^d·s + N·d·w(w+3)·h + N·d·p + F·f + (2K+1)^d·g, with
//!   s = 0.57 ns per stencil cell (1.04 ns when the spreading is
//!   Kahan-compensated), h = 0.19 ns per Horner term, p = 36 ns per point
//!   and axis (binning, stencil set-up), f = 0.87 ns per unit of
//!   F = n·log2(n)·(n^{d−1}/2 + Σ_{a=0}^{d−2} n^a (2K+1)^{d−2−a}(K+1)), the
//!   length-n FFTs of the pruned transform, and g = 8.9 ns per output value.
//!   Within a factor 1.9 of every measurement.
//!
//! [`Estimator::Auto`] takes the NUFFT when its predicted time is lower. Plan
//! construction (about 1 ms for the NUFFT) is left out: a plan serves all
//! realizations of a mean. Both kernels are single-threaded per realization;
//! [`mean`](super::mean) runs realizations in parallel.

use super::SpectrumGrid;
use super::nufft::{Nufft, check_tolerance};
use super::periodogram::Periodogram;
use crate::domain::PointSet;
use crate::error::Result;

/// The default tolerance of [`Estimator::Auto`] and [`Estimator::Nufft`].
pub const DEFAULT_TOLERANCE: f64 = 1e-9;

/// A periodogram estimator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Estimator {
    /// The exact kernel ([`Periodogram`]): exact to rounding (about 1e-13).
    Exact,
    /// The type-1 NUFFT ([`Nufft`]): max_ω |S̃(ω) − S(ω)| ≤ tolerance·N.
    Nufft {
        /// ε ∈ [1e-12, 1e-3].
        tolerance: f64,
    },
    /// Whichever of the two the cost model predicts to be faster for (d, N, K),
    /// the NUFFT at this tolerance.
    Auto {
        /// ε ∈ [1e-12, 1e-3].
        tolerance: f64,
    },
}

impl Estimator {
    /// Checks the tolerance (an `--tolerance` error outside [1e-12, 1e-3]).
    pub fn check(&self) -> Result<()> {
        match *self {
            Estimator::Exact => Ok(()),
            Estimator::Nufft { tolerance } | Estimator::Auto { tolerance } => {
                check_tolerance(tolerance)
            }
        }
    }

    /// The name the CLI uses: exact, nufft or auto.
    pub fn name(&self) -> &'static str {
        match self {
            Estimator::Exact => "exact",
            Estimator::Nufft { .. } => "nufft",
            Estimator::Auto { .. } => "auto",
        }
    }
}

/// Predicted seconds of one exact periodogram (see the module doc).
pub fn exact_cost(dim: usize, n: usize, k: u64) -> f64 {
    let side = (2 * k + 1) as f64;
    let (rate, overhead) = match dim {
        1 => (1.1e8, 0.0),
        2 => (3.9e9, 7.9e-9),
        _ => (4.2e9, 2.7e-9),
    };
    let n = n as f64;
    n * side.powi(dim as i32) / rate + n * dim as f64 * side.powi(dim as i32 - 1) * overhead
}

/// Predicted seconds of one NUFFT periodogram with this plan (see the module doc).
pub fn nufft_cost(plan: &Nufft, n: usize) -> f64 {
    let (d, w, nf) = (plan.dim(), plan.width() as f64, plan.fine_size() as f64);
    let k = plan.max_freq() as f64;
    let side = 2.0 * k + 1.0;
    let np = n as f64;
    let cell = if plan.compensated(n) {
        1.04e-9
    } else {
        0.57e-9
    };
    let mut ffts = nf.powi(d as i32 - 1) / 2.0;
    for a in 0..d.saturating_sub(1) {
        ffts += nf.powi(a as i32) * side.powi((d - 2 - a) as i32) * (k + 1.0);
    }
    let units = nf * nf.log2() * ffts;
    np * w.powi(d as i32) * cell
        + np * d as f64 * w * (w + 3.0) * 0.19e-9
        + np * d as f64 * 36e-9
        + units * 0.87e-9
        + side.powi(d as i32) * 8.9e-9
}

/// The estimator [`Estimator::Auto`] resolves to for N-point sets in
/// dimension d up to K: `Nufft { tolerance }` where the cost model predicts it
/// faster and its fine grid fits, else `Exact`. Errors only for a bad
/// tolerance or grid.
pub fn choose(dim: usize, n: usize, k: u64, tolerance: f64) -> Result<Estimator> {
    Ok(match auto_plan(dim, n, k, tolerance)? {
        Some(_) => Estimator::Nufft { tolerance },
        None => Estimator::Exact,
    })
}

/// The NUFFT plan if [`Estimator::Auto`] takes it, else None.
fn auto_plan(dim: usize, n: usize, k: u64, tolerance: f64) -> Result<Option<Nufft>> {
    check_tolerance(tolerance)?;
    super::grid::check_grid(dim, k)?;
    Ok(match Nufft::new(dim, k, tolerance) {
        Ok(plan) if nufft_cost(&plan, n) < exact_cost(dim, n, k) => Some(plan),
        // Cheaper exactly, or a fine grid too large for the NUFFT.
        _ => None,
    })
}

/// A reusable periodogram workspace for either estimator, with
/// [`Periodogram`]'s API. Cloning gives an independent workspace.
#[derive(Clone)]
#[allow(clippy::large_enum_variant)] // one per task, never in bulk
pub enum PeriodogramPlan {
    /// The exact kernel.
    Exact(Periodogram),
    /// The NUFFT.
    Nufft(Nufft),
}

impl PeriodogramPlan {
    /// A plan for N-point sets (N sets the choice of [`Estimator::Auto`] only)
    /// in dimension `dim` up to `k`.
    pub fn new(dim: usize, n: usize, k: u64, estimator: Estimator) -> Result<Self> {
        estimator.check()?;
        match estimator {
            Estimator::Exact => {
                super::grid::check_grid(dim, k)?;
                Ok(PeriodogramPlan::Exact(Periodogram::new(dim, k)))
            }
            Estimator::Nufft { tolerance } => {
                Ok(PeriodogramPlan::Nufft(Nufft::new(dim, k, tolerance)?))
            }
            Estimator::Auto { tolerance } => Ok(match auto_plan(dim, n, k, tolerance)? {
                Some(plan) => PeriodogramPlan::Nufft(plan),
                None => PeriodogramPlan::Exact(Periodogram::new(dim, k)),
            }),
        }
    }

    /// The estimator this plan runs: `Exact` or `Nufft`.
    pub fn estimator(&self) -> Estimator {
        match self {
            PeriodogramPlan::Exact(_) => Estimator::Exact,
            PeriodogramPlan::Nufft(p) => Estimator::Nufft {
                tolerance: p.tolerance(),
            },
        }
    }

    /// The bytes of this workspace on `n`-point sets, an estimate for the
    /// memory budget (see each estimator's `workspace_bytes`).
    pub fn workspace_bytes(&self, n: usize) -> f64 {
        match self {
            PeriodogramPlan::Exact(p) => p.workspace_bytes(),
            PeriodogramPlan::Nufft(p) => p.workspace_bytes(n),
        }
    }

    /// Elementary evaluations of one periodogram of `n` points (for the work
    /// cap): exact, N·(2K+1)^d terms; NUFFT, N·w^d spreading terms plus
    /// n^d·log2(n^d) for the FFT and (2K+1)^d outputs.
    pub fn evaluations(&self, n: usize, dim: usize, k: u64) -> f64 {
        let g = (2.0 * k as f64 + 1.0).powi(dim as i32);
        match self {
            PeriodogramPlan::Exact(_) => n as f64 * g,
            PeriodogramPlan::Nufft(p) => p.evaluations(n) + g,
        }
    }

    /// The periodogram of one point set.
    pub fn compute(&mut self, points: &PointSet) -> SpectrumGrid {
        match self {
            PeriodogramPlan::Exact(p) => p.compute(points),
            PeriodogramPlan::Nufft(p) => p.compute(points),
        }
    }

    /// Adds the periodogram of `points` to `grid` and counts one realization.
    pub fn accumulate(&mut self, points: &PointSet, grid: &mut SpectrumGrid) {
        match self {
            PeriodogramPlan::Exact(p) => p.accumulate(points, grid),
            PeriodogramPlan::Nufft(p) => p.accumulate(points, grid),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::{Error, Param};

    #[test]
    fn auto_takes_the_exact_kernel_for_small_problems_and_the_nufft_for_large() {
        assert_eq!(choose(2, 16, 4, 1e-9).unwrap(), Estimator::Exact);
        assert_eq!(choose(2, 1, 128, 1e-9).unwrap(), Estimator::Exact);
        assert_eq!(
            choose(2, 16384, 128, 1e-9).unwrap(),
            Estimator::Nufft { tolerance: 1e-9 }
        );
        assert_eq!(
            choose(2, 1024, 32, 1e-6).unwrap(),
            Estimator::Nufft { tolerance: 1e-6 }
        );
    }

    #[test]
    fn bad_tolerances_name_the_parameter() {
        for tol in [0.0, 1e-13, 2e-3, f64::NAN, -1e-6] {
            let e = PeriodogramPlan::new(2, 10, 4, Estimator::Auto { tolerance: tol })
                .err()
                .expect("rejected");
            assert!(
                matches!(
                    e,
                    Error::InvalidParameter {
                        param: Param::Tolerance,
                        ..
                    }
                ),
                "{e}"
            );
        }
        let e = PeriodogramPlan::new(2, 10, 0, Estimator::Nufft { tolerance: 1e-6 })
            .err()
            .expect("rejected");
        assert!(
            matches!(
                e,
                Error::InvalidParameter {
                    param: Param::MaxFreq,
                    ..
                }
            ),
            "{e}"
        );
    }
}
