//! Spectral estimators' speed against accuracy: for each estimator and
//! tolerance, the time of one periodogram against its error versus a
//! reference computed independently (the naive O(N·K²) sum where it is
//! affordable, else the exact kernel). Times are wall-clock medians on one
//! thread and depend on the machine; errors depend only on the points.

use crate::error::Result;
use crate::rng::stream;
use crate::sampler::TorusSampler;
use crate::spectrum::SpectrumGrid;
use crate::spectrum::estimator::{Estimator, PeriodogramPlan};
use crate::spectrum::naive::periodogram_naive;
use serde::Serialize;
use std::time::Instant;

/// One estimator at one (N, K).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EstimatorRow {
    /// `naive`, `exact` or `nufft`.
    pub estimator: String,
    /// The NUFFT's tolerance ε (None for the others).
    pub tolerance: Option<f64>,
    /// N (white-noise points).
    pub n: usize,
    /// K.
    pub k: u64,
    /// Median seconds per periodogram, one thread.
    pub seconds: f64,
    /// max_ω |P̃(ω) − P(ω)| / N against the reference (0 for the reference).
    pub error: f64,
    /// What the error is measured against.
    pub reference: &'static str,
}

fn max_error(a: &SpectrumGrid, b: &SpectrumGrid) -> f64 {
    let n = a.n.max(1) as f64;
    a.power
        .iter()
        .zip(&b.power)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
        / n
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Times every estimator on one white-noise set of N points at K: the naive
/// sum (when `naive`), the exact kernel, and the NUFFT at each tolerance.
pub fn run_estimators(
    n: usize,
    k: u64,
    tolerances: &[f64],
    naive: bool,
    runs: usize,
) -> Result<Vec<EstimatorRow>> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("a one-thread pool");
    let white = crate::sampler::torus::White { dim: 2 };
    let pts = white.sample(n, &mut stream(0x5eed, "estimators", n as u64, 0))?;
    let time = |f: &mut (dyn FnMut() -> SpectrumGrid + Send)| -> (f64, SpectrumGrid) {
        let mut out = None;
        let t: Vec<f64> = (0..runs.max(1))
            .map(|_| {
                let t0 = Instant::now();
                let g = pool.install(&mut *f);
                let s = t0.elapsed().as_secs_f64();
                out = Some(g);
                s
            })
            .collect();
        (median(t), out.expect("one run"))
    };
    let mut rows = Vec::new();
    let mut exact_plan = PeriodogramPlan::new(2, n, k, Estimator::Exact)?;
    let (t_exact, exact) = time(&mut || exact_plan.compute(&pts));
    let (reference, ref_name) = if naive {
        let (t, g) = time(&mut || periodogram_naive(&pts, k));
        rows.push(EstimatorRow {
            estimator: "naive".into(),
            tolerance: None,
            n,
            k,
            seconds: t,
            error: 0.0,
            reference: "naive",
        });
        (g, "naive")
    } else {
        (exact.clone(), "exact")
    };
    rows.push(EstimatorRow {
        estimator: "exact".into(),
        tolerance: None,
        n,
        k,
        seconds: t_exact,
        error: max_error(&exact, &reference),
        reference: ref_name,
    });
    for &tol in tolerances {
        let mut plan = PeriodogramPlan::new(2, n, k, Estimator::Nufft { tolerance: tol })?;
        let (t, g) = time(&mut || plan.compute(&pts));
        rows.push(EstimatorRow {
            estimator: "nufft".into(),
            tolerance: Some(tol),
            n,
            k,
            seconds: t,
            error: max_error(&g, &reference),
            reference: ref_name,
        });
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_are_against_an_independent_reference_and_meet_the_tolerance() {
        let rows = run_estimators(200, 8, &[1e-3, 1e-9], true, 1).unwrap();
        assert_eq!(rows.len(), 4);
        assert_eq!(rows[0].estimator, "naive");
        assert!(rows[1].error < 1e-12, "exact vs naive {}", rows[1].error);
        // |P̃ − P| ≤ ε(2√(N·P) + εN) ≤ ε(2N + εN) since P ≤ N: error ≤ ε(2 + ε).
        for r in &rows[2..] {
            let eps = r.tolerance.unwrap();
            assert!(r.error <= eps * (2.0 + eps), "{r:?}");
        }
    }
}
