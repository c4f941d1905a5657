//! Measures the conversion's rounding in F4 of src/spectrum/angular_fast.rs:
//! max over (l, m) of |S̃_lm − S_lm|/(λ_l·N·(l+2)·u) at ε = 1e-12 on a few
//! points, the exact S_lm from the direct P̄_l^m table (special::sph_harm).
//! Run: `cargo run --release --example fastsh_rounding -- L`.
use mcvar::domain::PointSet;
use mcvar::special::legendre::column_offset;
use mcvar::special::sph_harm::Harmonics;
use mcvar::spectrum::angular_fast::harmonic_sums;
use std::f64::consts::PI;

fn main() {
    let lmax: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(2048);
    let angles = [
        (0.3, 0.0),
        (0.9, 1.7),
        (1.5, 3.4),
        (2.1, 5.1),
        (2.7, 0.5),
        (1e-12, 1.0),
        (PI / 2.0, 0.0),
    ];
    let pts = PointSet::from_points(
        angles
            .iter()
            .map(|&(t, p): &(f64, f64)| [t.sin() * p.cos(), t.sin() * p.sin(), t.cos()])
            .collect(),
    );
    let n = pts.len() as f64;
    let size = (lmax + 1) * (lmax + 2) / 2;
    let (mut re, mut im) = (vec![0.0; size], vec![0.0; size]);
    let mut h = Harmonics::new(lmax);
    for p in pts.points() {
        let phi = h.at(p);
        for m in 0..=lmax {
            let (s, c) = (m as f64 * phi).sin_cos();
            for l in m..=lmax {
                let v = h.p(l, m);
                let i = column_offset(lmax, m) + l - m;
                re[i] += v * c;
                im[i] -= v * s;
            }
        }
    }
    let s = harmonic_sums(&pts, lmax, 1e-12).unwrap();
    let u = f64::EPSILON / 2.0;
    let mut worst = 0.0f64;
    for l in 0..=lmax {
        let lam = ((2 * l + 1) as f64 / (4.0 * PI)).sqrt();
        for m in 0..=l {
            let i = column_offset(lmax, m) + l - m;
            let e = ((s.re[i] - re[i]).powi(2) + (s.im[i] - im[i]).powi(2)).sqrt();
            worst = worst.max(e / (lam * n * (l + 2) as f64 * u));
        }
    }
    println!(
        "L = {lmax}: max |S̃ − S|/(λ_l N (l+2) u) = {worst:.3}  (ε = 1e-12 is {:.3} of it at l = L)",
        1e-12 / ((lmax + 2) as f64 * u)
    );
}
