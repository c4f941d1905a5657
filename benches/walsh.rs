//! The Walsh variance components (src/integrand/walsh.rs) at the depths the
//! scrambled-net prediction needs (b^D = N): the Gaussian on T² at depth 16
//! (per-axis sums: 2·(2^17 − 1) interval integrals), the disk at depth 12
//! (boundary boxes only), the Gaussian on T⁴ at depth 5; and, side by side
//! at depth 8, the fast paths against the per-box loop they replace. Run:
//! `cargo bench --bench walsh`.

use criterion::{Criterion, criterion_group, criterion_main};
use mcvar::integrand::torus_integrand;
use mcvar::integrand::walsh::{walsh_components, walsh_components_by_boxes};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("walsh");
    g.sample_size(10);
    for (spec, d, depth) in [
        ("gaussian:sigma=0.25", 2, 16),
        ("disk:r=0.25", 2, 12),
        ("gaussian:sigma=0.25", 4, 5),
    ] {
        let f = torus_integrand(spec, d).unwrap();
        g.bench_function(format!("{spec}/d={d}/depth={depth}"), |b| {
            b.iter(|| black_box(walsh_components(f.as_ref(), 2, depth).unwrap()))
        });
    }
    for spec in ["gaussian:sigma=0.25", "disk:r=0.25"] {
        let f = torus_integrand(spec, 2).unwrap();
        g.bench_function(format!("{spec}/d=2/depth=8/fast"), |b| {
            b.iter(|| black_box(walsh_components(f.as_ref(), 2, 8).unwrap()))
        });
        g.bench_function(format!("{spec}/d=2/depth=8/by_boxes"), |b| {
            b.iter(|| black_box(walsh_components_by_boxes(f.as_ref(), 2, 8).unwrap()))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
