//! Angular-spectrum throughput, direct SH sum beside the addition theorem, in
//! one run: `cargo run --release --example sh_throughput [N] [L]`. Single-threaded.

use mcvar::rng::stream;
use mcvar::sampler::sphere::sphere_sampler;
use mcvar::spectrum::angular::{addition, direct};
use std::time::Instant;

fn main() {
    let args: Vec<usize> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let n = args.first().copied().unwrap_or(4096);
    let l = args.get(1).copied().unwrap_or(128);
    let p = sphere_sampler("white", false, false)
        .unwrap()
        .sample(n, &mut stream(1, "sh", n as u64, 0))
        .unwrap();
    let t = Instant::now();
    let a = std::hint::black_box(direct(&p, l));
    let td = t.elapsed().as_secs_f64();
    let terms_d = n as f64 * ((l + 1) * (l + 2)) as f64 / 2.0;
    let t = Instant::now();
    let b = std::hint::black_box(addition(&p, l));
    let ta = t.elapsed().as_secs_f64();
    let terms_a = n as f64 * (n as f64 - 1.0) / 2.0 * l as f64;
    let diff = a
        .iter()
        .zip(&b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    println!("N = {n}, L = {l}");
    println!(
        "direct  : {td:.4} s  {:.3e} (point, l, m) terms/s",
        terms_d / td
    );
    println!(
        "addition: {ta:.4} s  {:.3e} (pair, l) terms/s",
        terms_a / ta
    );
    println!("max |difference| = {diff:.2e}");
}
