//! Convergence slopes: least squares of log Var against log N.

use serde::Serialize;

/// A fitted slope of log Var(I_N) against log N.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Slope {
    /// The least-squares slope.
    pub value: f64,
    /// Its standard error from the fit's residuals, √(s²_res/Σ(x − x̄)²) with
    /// n − 2 degrees of freedom; None with fewer than 3 points.
    pub se: Option<f64>,
    /// Its standard error propagated from the variances' own standard errors
    /// (δ log v ≈ se_v/v), which the residuals ignore.
    pub se_measurement: f64,
    /// How many points were fitted.
    pub points: usize,
}

/// Fits log v = a + b log n by ordinary least squares over the points with
/// v > 0 (and finite). `v_se` are the standard errors of v. None with fewer
/// than two usable points.
pub fn fit_slope(n: &[f64], v: &[f64], v_se: &[f64]) -> Option<Slope> {
    let pts: Vec<(f64, f64, f64)> = n
        .iter()
        .zip(v)
        .zip(v_se)
        .filter(|((n, v), _)| **n > 0.0 && **v > 0.0 && v.is_finite())
        .map(|((n, v), se)| (n.ln(), v.ln(), se / v))
        .collect();
    let m = pts.len();
    if m < 2 {
        return None;
    }
    let xbar = pts.iter().map(|p| p.0).sum::<f64>() / m as f64;
    let ybar = pts.iter().map(|p| p.1).sum::<f64>() / m as f64;
    let sxx: f64 = pts.iter().map(|p| (p.0 - xbar).powi(2)).sum();
    if sxx == 0.0 {
        return None;
    }
    let sxy: f64 = pts.iter().map(|p| (p.0 - xbar) * (p.1 - ybar)).sum();
    let b = sxy / sxx;
    let a = ybar - b * xbar;
    let se = (m >= 3).then(|| {
        let rss: f64 = pts.iter().map(|p| (p.1 - a - b * p.0).powi(2)).sum();
        (rss / (m - 2) as f64 / sxx).sqrt()
    });
    // b = Σ w_i y_i with w_i = (x_i − x̄)/Sxx, so Var(b) = Σ w_i² Var(y_i).
    let se_measurement = pts
        .iter()
        .map(|p| ((p.0 - xbar) / sxx).powi(2) * p.2 * p.2)
        .sum::<f64>()
        .sqrt();
    Some(Slope {
        value: b,
        se,
        se_measurement,
        points: m,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_an_exact_power_law() {
        let n = [16.0, 64.0, 256.0, 1024.0];
        let v: Vec<f64> = n.iter().map(|n: &f64| 3.0 * n.powf(-1.5)).collect();
        let s = fit_slope(&n, &v, &[0.0; 4]).unwrap();
        assert!((s.value + 1.5).abs() < 1e-12);
        assert!(s.se.unwrap() < 1e-12);
    }

    #[test]
    fn residual_se_matches_textbook_example() {
        // y = x + noise on x = 0, 1, 2 (as ln n): y = 0, 1.1, 1.9.
        // b = Sxy/Sxx = 1.9/2 = 0.95; residuals 0.05, −0.1, 0.05 → RSS = 0.015;
        // se = √(0.015/1/2) = 0.0866.
        let n: Vec<f64> = [0.0f64, 1.0, 2.0].iter().map(|x| x.exp()).collect();
        let v: Vec<f64> = [0.0f64, 1.1, 1.9].iter().map(|y| y.exp()).collect();
        let s = fit_slope(&n, &v, &[0.0; 3]).unwrap();
        assert!((s.value - 0.95).abs() < 1e-12);
        assert!((s.se.unwrap() - (0.0075f64).sqrt()).abs() < 1e-12);
    }

    #[test]
    fn skips_zero_variances() {
        assert!(fit_slope(&[1.0, 2.0], &[0.0, 1.0], &[0.0, 0.0]).is_none());
    }
}
