//! Benches mirroring src/: torus samplers (points per second) and the
//! periodogram (point·frequency terms per second), fast kernel beside the
//! naive sum and the NUFFT at four tolerances. Run: `cargo bench --bench
//! torus`; single-core figures: `RAYON_NUM_THREADS=1 cargo bench --bench torus`
//! (the periodogram kernels are single-threaded either way).

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use mcvar::params::{Spec, SpecKind};
use mcvar::rng::stream;
use mcvar::sampler::torus::REGISTRY as TORUS_SAMPLERS;
use mcvar::sampler::torus::rank1::spectral_korobov;
use mcvar::sampler::torus_sampler;
use mcvar::spectrum::naive::periodogram_naive;
use mcvar::spectrum::nufft::Nufft;
use mcvar::spectrum::periodogram::Periodogram;
use std::hint::black_box;
use std::time::Duration;

fn samplers(c: &mut Criterion) {
    // Time the generators, not the caches: a descriptor builds the sampler
    // itself (the registry's torus_sampler would wrap the optimizing ones in
    // the point-set cache, and a later run would read the sets an earlier
    // one wrote).
    let mut g = c.benchmark_group("sampler/torus");
    g.sample_size(20);
    for info in TORUS_SAMPLERS {
        let name = info.name;
        let s = (info.build)(&mut Spec::named(SpecKind::Sampler, name), 2).unwrap();
        // N = 1024 and 4096 = 64²: valid for every sampler.
        for n in [1024usize, 4096] {
            g.throughput(Throughput::Elements(n as u64));
            g.bench_with_input(BenchmarkId::new(name, n), &n, |b, &n| {
                let mut r = 0u64;
                b.iter(|| {
                    // A fresh stream each iteration: no cache hits.
                    r += 1;
                    black_box(s.sample(n, &mut stream(1, "bench", n as u64, r)).unwrap())
                })
            });
        }
    }
    g.finish();
}

/// The QMC samplers (issue 15) at the study's sizes, each randomization
/// side by side, with white noise as the baseline of the same run: points
/// per second. rank1 caches the generator it found per N, so its entries
/// time the sampling; the search for the spectral Korobov generator is
/// timed apart (`sampler/qmc/search/rank1-spectral`, one search per
/// iteration). Short measurements (1 s warm-up, 3 s, 10 samples) keep the
/// group under a few minutes: `RAYON_NUM_THREADS=1 cargo bench --bench
/// torus -- sampler/qmc`; the table is in benches/README.md.
fn qmc(c: &mut Criterion) {
    let mut g = c.benchmark_group("sampler/qmc");
    g.sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3));
    for spec in [
        "white",
        "sobol:scramble=none",
        "sobol:scramble=xor",
        "sobol:scramble=owen",
        "halton:scramble=none",
        "halton:scramble=permute",
        "halton:scramble=owen",
        "hammersley",
        "kronecker",
        "rank1:gen=auto",
        "rank1:gen=spectral",
        "pmj02:scramble=none",
        "pmj02:scramble=owen",
    ] {
        let s = torus_sampler(spec, 2).unwrap();
        for n in [4096usize, 65536] {
            g.throughput(Throughput::Elements(n as u64));
            g.bench_with_input(BenchmarkId::new(spec, n), &n, |b, &n| {
                let mut r = 0u64;
                b.iter(|| {
                    r += 1;
                    black_box(s.sample(n, &mut stream(1, "bench", n as u64, r)).unwrap())
                })
            });
        }
    }
    // The generator search alone, in points of the lattice it is for.
    for n in [4096u64, 65536] {
        g.throughput(Throughput::Elements(n));
        g.bench_with_input(BenchmarkId::new("search/rank1-spectral", n), &n, |b, &n| {
            b.iter(|| black_box(spectral_korobov(2, black_box(n)).unwrap()))
        });
    }
    g.finish();
}

fn periodogram(c: &mut Criterion) {
    let white = torus_sampler("white", 2).unwrap();
    let mut g = c.benchmark_group("spectrum/periodogram");
    g.sample_size(10);
    // Throughput counts delivered point·frequency terms, N·(2K+1)², for every
    // kernel (the fast one computes half of them and mirrors the rest).
    for (n, k) in [(1024usize, 32u64), (4096, 64), (16384, 128)] {
        let pts = white
            .sample(n, &mut stream(1, "bench", n as u64, 0))
            .unwrap();
        let terms = n as u64 * (2 * k + 1).pow(2);
        g.throughput(Throughput::Elements(terms));
        let mut plan = Periodogram::new(2, k);
        g.bench_with_input(
            BenchmarkId::new("fast", format!("N{n}-K{k}")),
            &pts,
            |b, p| b.iter(|| black_box(plan.compute(p))),
        );
        // The NUFFT, plan made once (as mean periodograms do): e.g.
        // nufft/tol1e-9/N16384-K128.
        for tol in [1e-3, 1e-6, 1e-9, 1e-12] {
            let mut plan = Nufft::new(2, k, tol).unwrap();
            g.bench_with_input(
                BenchmarkId::new(format!("nufft/tol{tol:e}"), format!("N{n}-K{k}")),
                &pts,
                |b, p| b.iter(|| black_box(plan.compute(p))),
            );
        }
        if n <= 4096 {
            g.bench_with_input(
                BenchmarkId::new("naive", format!("N{n}-K{k}")),
                &pts,
                |b, p| b.iter(|| black_box(periodogram_naive(p, k))),
            );
        }
    }
    g.finish();
}

criterion_group!(benches, samplers, qmc, periodogram);
criterion_main!(benches);
