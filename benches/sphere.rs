//! Benches mirroring src/ on S²: sphere samplers (points per second) and the
//! angular spectrum, the direct SH sum ((point, l, m) terms per second) beside
//! the addition theorem ((pair, l) terms per second) and the fast NUFFT
//! estimator (per direct-sum term it replaces); the environment map's
//! exact angular spectrum (pixels per second); the Cornell box's ambient
//! occlusion (secondary rays per second).
//! Run: `cargo bench --bench sphere`; single core: `RAYON_NUM_THREADS=1 cargo bench --bench sphere`.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use mcvar::params::{Spec, SpecKind};
use mcvar::rng::stream;
use mcvar::sampler::sphere::{REGISTRY as SPHERE_SAMPLERS, Rotated, SphereSampler, sphere_sampler};
use mcvar::spectrum::angular::{addition, direct};
use mcvar::spectrum::angular_fast::{FAST_TOLERANCE, fast};
use std::hint::black_box;

fn samplers(c: &mut Criterion) {
    // Time the generators, not the caches: a descriptor builds the sampler
    // itself (the registry's sphere_sampler would wrap the optimizing ones
    // in the point-set cache), rotated as in the studies.
    let mut g = c.benchmark_group("sampler/sphere");
    g.sample_size(20);
    for info in SPHERE_SAMPLERS {
        let name = info.name;
        let s = Rotated {
            inner: (info.build)(&mut Spec::named(SpecKind::Sampler, name)).unwrap(),
        };
        // N = 1024 and 4096 where the pattern takes any N; HEALPix depths 3
        // and 4 (768 and 3072) otherwise.
        let sizes = if s.check_n(1024).is_ok() {
            [1024usize, 4096]
        } else {
            [768, 3072]
        };
        for n in sizes {
            g.throughput(Throughput::Elements(n as u64));
            g.bench_with_input(BenchmarkId::new(name, n), &n, |b, &n| {
                let mut r = 0u64;
                b.iter(|| {
                    r += 1;
                    black_box(s.sample(n, &mut stream(1, "bench", n as u64, r)).unwrap())
                })
            });
        }
    }
    g.finish();
}

fn angular(c: &mut Criterion) {
    let white = sphere_sampler("white", false, false).unwrap();
    let mut g = c.benchmark_group("spectrum/angular");
    g.sample_size(10);
    for (n, l) in [(1024usize, 64usize), (4096, 128)] {
        let pts = white
            .sample(n, &mut stream(1, "bench", n as u64, 0))
            .unwrap();
        g.throughput(Throughput::Elements((n * (l + 1) * (l + 2) / 2) as u64));
        g.bench_with_input(
            BenchmarkId::new("direct", format!("N{n}-L{l}")),
            &pts,
            |b, p| b.iter(|| black_box(direct(p, l))),
        );
        g.throughput(Throughput::Elements((n * (n - 1) / 2 * l) as u64));
        g.bench_with_input(
            BenchmarkId::new("addition", format!("N{n}-L{l}")),
            &pts,
            |b, p| b.iter(|| black_box(addition(p, l))),
        );
        // The fast estimator at its default tolerance: per (point, l, m) term
        // of the direct sum it replaces, so the throughputs compare.
        g.throughput(Throughput::Elements((n * (l + 1) * (l + 2) / 2) as u64));
        g.bench_with_input(
            BenchmarkId::new("fast", format!("N{n}-L{l}")),
            &pts,
            |b, p| b.iter(|| black_box(fast(p, l, FAST_TOLERANCE).unwrap())),
        );
    }
    // The fast estimator at the sizes of benches/peers (L = 4⌈√N⌉ + 16),
    // where the direct sum takes seconds.
    for (n, l) in [(4096usize, 272usize), (16384, 528)] {
        let pts = white
            .sample(n, &mut stream(1, "bench", n as u64, 0))
            .unwrap();
        g.throughput(Throughput::Elements((n * (l + 1) * (l + 2) / 2) as u64));
        g.bench_with_input(
            BenchmarkId::new("fast", format!("N{n}-L{l}")),
            &pts,
            |b, p| b.iter(|| black_box(fast(p, l, FAST_TOLERANCE).unwrap())),
        );
        // At the peers' 1e-10, where the plan at σ = 1.5 is the cheaper.
        g.bench_with_input(
            BenchmarkId::new("fast-1e-10", format!("N{n}-L{l}")),
            &pts,
            |b, p| b.iter(|| black_box(fast(p, l, 1e-10).unwrap())),
        );
    }
    g.finish();
}

fn envmap(c: &mut Criterion) {
    use mcvar::integrand::sphere::{Envmap, SphereIntegrand};
    use mcvar::sampler::sphere::SphereDomain;
    let img = mcvar::io::decode(mcvar::io::BUILTIN, mcvar::io::BUILTIN_NAME).unwrap();
    let lum = img.luminance();
    let mut g = c.benchmark_group("integrand/envmap");
    g.sample_size(10);
    for lmax in [64usize, 256] {
        g.throughput(Throughput::Elements(lum.len() as u64));
        g.bench_with_input(BenchmarkId::new("spectrum", lmax), &lmax, |b, &l| {
            // A fresh grid each time: the spectrum is cached per grid.
            b.iter(|| {
                let f = Envmap::from_grid(
                    img.width,
                    img.height,
                    lum.clone(),
                    "bench",
                    SphereDomain::Sphere,
                )
                .unwrap();
                black_box(f.angular_power(l))
            })
        });
    }
    g.finish();
}

fn cornell(c: &mut Criterion) {
    use mcvar::scene::{AoMode, CornellRecipe, render_cornell};
    let recipe = CornellRecipe {
        width: 16,
        height: 16,
        ..CornellRecipe::quick()
    };
    let mut g = c.benchmark_group("scene/cornell-ao");
    g.sample_size(10);
    for (mode, n) in [(AoMode::Sphere, 192usize), (AoMode::Hemisphere, 192)] {
        g.throughput(Throughput::Elements((recipe.pixels() * n) as u64));
        g.bench_with_input(
            BenchmarkId::new(format!("healpix-jittered/{}", mode.name()), n),
            &n,
            |b, &n| {
                b.iter(|| black_box(render_cornell("healpix-jittered", mode, n, &recipe).unwrap()))
            },
        );
    }
    g.finish();
}

criterion_group!(benches, samplers, angular, envmap, cornell);
criterion_main!(benches);
