//! Periodogram throughput, fast kernel beside the naive sum, in one run:
//! `cargo run --release --example throughput [N] [K]`. Single-threaded.

use mcvar::rng::stream;
use mcvar::sampler::torus_sampler;
use mcvar::spectrum::naive::periodogram_naive;
use mcvar::spectrum::periodogram::Periodogram;
use std::time::Instant;

fn main() {
    let args: Vec<usize> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let n = args.first().copied().unwrap_or(4096);
    let k = args.get(1).copied().unwrap_or(64) as u64;
    let pts = torus_sampler("white", 2)
        .unwrap()
        .sample(n, &mut stream(1, "throughput", n as u64, 0))
        .unwrap();
    let terms = n as f64 * ((2 * k + 1) as f64).powi(2);
    let mut plan = Periodogram::new(2, k);
    let _ = plan.compute(&pts);
    let reps = 5;
    let t = Instant::now();
    for _ in 0..reps {
        std::hint::black_box(plan.compute(&pts));
    }
    let fast = t.elapsed().as_secs_f64() / reps as f64;
    let t = Instant::now();
    std::hint::black_box(periodogram_naive(&pts, k));
    let naive = t.elapsed().as_secs_f64();
    println!("N = {n}, K = {k}: {terms:.3e} terms");
    println!("fast : {:.4} s  {:.3e} terms/s", fast, terms / fast);
    println!("naive: {:.4} s  {:.3e} terms/s", naive, terms / naive);
    println!("speedup: {:.1}x", naive / fast);
}
