//! Sampler efficiency: generation time against variance, at equal N and at
//! equal time. A sampler's variance at N times the time it takes to make N
//! points is its cost for a given accuracy; the one with the smaller product
//! wins at equal time (issue 5's speed-versus-accuracy chart).
//!
//! Times are wall-clock medians of fresh realizations made on one thread
//! with the caches bypassed: a stream that does not start at word 0 is never
//! cached (see [`crate::sampler::cache`]), so timing streams start at word
//! 2. Times depend on the machine; variances depend only on (seed,
//! parameters) and come from [`crate::variance::measure`] and
//! [`crate::variance::measure_sphere`] with the study's streams, so they
//! reuse cached realizations of earlier runs.

use crate::error::Result;
use crate::experiment::Progress;
use crate::experiment::study::build_sampler;
use crate::integrand::sphere::sphere_integrand;
use crate::integrand::torus_integrand;
use crate::rng::{Stream, stream};
use crate::sampler::sphere::{SphereDomain, sphere_sampler};
use crate::variance::{Measurement, measure, measure_sphere};
use serde::Serialize;
use std::time::Instant;

/// One sampler at one N: time per realization and variance.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EfficiencyRow {
    /// "torus" or "sphere".
    pub domain: &'static str,
    /// The sampler's spec (homogenized).
    pub sampler: String,
    /// The integrand's spec.
    pub integrand: String,
    /// N.
    pub n: usize,
    /// Median wall-clock seconds to make one realization, one thread.
    pub seconds: f64,
    /// The measured variance.
    pub variance: f64,
    /// Its standard error.
    pub variance_se: f64,
    /// variance × seconds: smaller is better at equal time.
    pub efficiency: f64,
}

/// What to run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EfficiencyPlan {
    /// Torus samplers with their N values.
    pub torus: Vec<(String, Vec<usize>)>,
    /// Sphere samplers with their N values.
    pub sphere: Vec<(String, Vec<usize>)>,
    /// Trials per variance.
    pub trials: usize,
    /// Timed realizations per (sampler, N); the median is reported.
    pub timing_runs: usize,
    /// The seed of the variance trials.
    pub seed: u64,
}

/// A stream that the caches skip: it starts at word 2, not 0.
fn uncached(tag: &str, n: usize, r: u64) -> Stream {
    let mut s = stream(0x7153, tag, n as u64, r);
    s.set_word_pos(2);
    s
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// The median time of `runs` fresh realizations made by `sample` on the
/// one-thread `pool`, each from an uncached stream of `tag`.
fn time_median(
    pool: &rayon::ThreadPool,
    runs: usize,
    tag: &str,
    n: usize,
    sample: impl Fn(&mut Stream) -> Result<crate::domain::PointSet> + Sync,
) -> Result<f64> {
    let times: Vec<f64> = (0..runs.max(1))
        .map(|r| {
            let mut rng = uncached(tag, n, r as u64);
            let t = Instant::now();
            pool.install(|| sample(&mut rng))
                .map(|_| t.elapsed().as_secs_f64())
        })
        .collect::<Result<_>>()?;
    Ok(median(times))
}

impl EfficiencyRow {
    fn new(
        domain: &'static str,
        sampler: String,
        integrand: String,
        seconds: f64,
        m: Measurement,
    ) -> Self {
        EfficiencyRow {
            domain,
            sampler,
            integrand,
            n: m.n,
            seconds,
            variance: m.variance,
            variance_se: m.variance_se,
            efficiency: m.variance * seconds,
        }
    }
}

/// Runs the plan: the disk on T² and the cap on S², one row per (sampler, N).
pub fn run_efficiency(plan: &EfficiencyPlan, progress: &Progress) -> Result<Vec<EfficiencyRow>> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("a one-thread pool");
    let mut rows = Vec::new();
    let disk = torus_integrand("disk", 2)?;
    for (name, ns) in &plan.torus {
        let s = build_sampler(name, 2, true)?;
        for &n in ns {
            progress.note(&format!("efficiency: {} at N = {n}", s.spec()));
            let seconds = time_median(&pool, plan.timing_runs, &s.stream_tag(), n, |rng| {
                s.sample(n, rng)
            })?;
            let m = measure(s.as_ref(), disk.as_ref(), n, plan.trials, plan.seed)?;
            rows.push(EfficiencyRow::new(
                "torus",
                s.spec(),
                disk.spec(),
                seconds,
                m,
            ));
        }
    }
    let cap = sphere_integrand("cap", SphereDomain::Sphere)?;
    for (name, ns) in &plan.sphere {
        let s = sphere_sampler(name, true, false)?;
        for &n in ns {
            progress.note(&format!("efficiency: {} at N = {n}", s.spec()));
            let seconds = time_median(&pool, plan.timing_runs, &s.stream_tag(), n, |rng| {
                s.sample(n, rng)
            })?;
            let m = measure_sphere(s.as_ref(), cap.as_ref(), n, plan.trials, plan.seed)?;
            rows.push(EfficiencyRow::new(
                "sphere",
                s.spec(),
                cap.spec(),
                seconds,
                m,
            ));
        }
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn timing_streams_bypass_the_caches_and_variances_are_the_studys() {
        let plan = EfficiencyPlan {
            torus: vec![("white".into(), vec![16]), ("jittered".into(), vec![16])],
            sphere: vec![("fibonacci".into(), vec![12])],
            trials: 50,
            timing_runs: 3,
            seed: 2015,
        };
        let rows = run_efficiency(&plan, &Progress::new(false)).unwrap();
        assert_eq!(rows.len(), 3);
        let s = build_sampler("jittered", 2, true).unwrap();
        let f = torus_integrand("disk", 2).unwrap();
        let m = measure(s.as_ref(), f.as_ref(), 16, 50, 2015).unwrap();
        assert_eq!(rows[1].variance, m.variance);
        assert!(rows.iter().all(|r| r.seconds > 0.0 && r.efficiency > 0.0));
        assert_ne!(uncached("t", 4, 0).get_word_pos(), 0);
    }
}
