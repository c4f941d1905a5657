//! The gain coefficients of a point set (src/spectrum/gains.rs) at N = 65536,
//! d = 2, depth 16 in base 2: 289 − 1 gains by prefix counts. Run: `cargo
//! bench --bench gains` (single-threaded either way).

use criterion::{Criterion, criterion_group, criterion_main};
use mcvar::rng::stream;
use mcvar::sampler::torus_sampler;
use mcvar::spectrum::gains::gains;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let n = 65536;
    let mut g = c.benchmark_group("gains");
    g.sample_size(10);
    for spec in ["white", "sobol:scramble=none"] {
        let s = torus_sampler(spec, 2).unwrap();
        let p = s.sample(n, &mut stream(1, "bench", n as u64, 0)).unwrap();
        g.bench_function(format!("{spec}/n={n}/d=2/depth=16"), |b| {
            b.iter(|| black_box(gains(&p.coords, 2, 2, 16).unwrap()))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
