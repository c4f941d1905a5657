//! Median single-thread time per realization of every sampler at N = 1024
//! and 4096, caches bypassed: each sampler is built from its descriptor,
//! not through the registry's cache wrapper.
//! Run: `cargo run --release --example sampler_times [runs]`.
use mcvar::params::{Spec, SpecKind};
use mcvar::rng::stream;
use mcvar::sampler::sphere::{REGISTRY as SPHERE_SAMPLERS, Rotated, SphereSampler};
use mcvar::sampler::torus::REGISTRY as TORUS_SAMPLERS;
use std::time::Instant;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let runs: u64 = std::env::args().nth(1).map_or(3, |s| s.parse().unwrap());
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let time = |f: &(dyn Fn(u64) + Sync)| {
        median(
            (0..runs)
                .map(|r| {
                    let t = Instant::now();
                    pool.install(|| f(r));
                    t.elapsed().as_secs_f64()
                })
                .collect(),
        )
    };
    for info in TORUS_SAMPLERS {
        let s = (info.build)(&mut Spec::named(SpecKind::Sampler, info.name), 2).unwrap();
        let t: Vec<String> = [1024usize, 4096]
            .iter()
            .map(|&n| {
                let secs = time(&|r| {
                    s.sample(n, &mut stream(9, "times", n as u64, r)).unwrap();
                });
                format!("{secs:.3e} s")
            })
            .collect();
        println!(
            "torus  {:<16} N=1024: {}  N=4096: {}",
            info.name, t[0], t[1]
        );
    }
    for info in SPHERE_SAMPLERS {
        let s = Rotated {
            inner: (info.build)(&mut Spec::named(SpecKind::Sampler, info.name)).unwrap(),
        };
        let sizes = if s.check_n(1024).is_ok() {
            [1024usize, 4096]
        } else {
            [768, 3072]
        };
        let t: Vec<String> = sizes
            .iter()
            .map(|&n| {
                let secs = time(&|r| {
                    s.sample(n, &mut stream(9, "times", n as u64, r)).unwrap();
                });
                format!("N={n}: {secs:.3e} s")
            })
            .collect();
        println!("sphere {:<16} {}  {}", info.name, t[0], t[1]);
    }
}
