//! Gauss–Legendre quadrature: n nodes integrate polynomials of degree ≤ 2n − 1
//! exactly on [−1, 1] (Abramowitz & Stegun 25.4.29).

use std::f64::consts::PI;

/// Nodes and weights of the n-point Gauss–Legendre rule, nodes descending.
/// Newton's method on P_n from the Tricomi initial guesses
/// cos(π(i − 1/4)/(n + 1/2)); converges to machine precision in a few steps.
pub fn gauss_legendre(n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut nodes = vec![0.0; n];
    let mut weights = vec![0.0; n];
    for i in 0..n {
        let mut x = (PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 0.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, x);
            for k in 1..n {
                let kf = k as f64;
                let p2 = ((2.0 * kf + 1.0) * x * p1 - kf * p0) / (kf + 1.0);
                p0 = p1;
                p1 = p2;
            }
            let pn = if n == 0 { 1.0 } else { p1 };
            let pn1 = p0;
            dp = n as f64 * (x * pn - pn1) / (x * x - 1.0);
            let dx = pn / dp;
            x -= dx;
            if dx.abs() < 1e-16 {
                break;
            }
        }
        nodes[i] = x;
        weights[i] = 2.0 / ((1.0 - x * x) * dp * dp);
    }
    (nodes, weights)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integrates_monomials_exactly() {
        // ∫_{-1}^{1} x^k dx = 2/(k+1) for even k, 0 for odd k, for k ≤ 2n − 1.
        let (x, w) = gauss_legendre(20);
        for k in 0..40 {
            let q: f64 = x.iter().zip(&w).map(|(x, w)| w * x.powi(k)).sum();
            let exact = if k % 2 == 0 {
                2.0 / (k as f64 + 1.0)
            } else {
                0.0
            };
            assert!((q - exact).abs() < 1e-14, "k = {k}: {q} vs {exact}");
        }
    }
}
