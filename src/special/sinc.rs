//! sinc and the cancellation-free 1 − sinc² used by the jittered spectrum (E–40).

/// sinc(x) = sin(x)/x, with sinc(0) = 1.
#[inline]
pub fn sinc(x: f64) -> f64 {
    if x.abs() < 1e-4 {
        // Taylor series; the next term x⁶/5040 is below 2e-28 here.
        let x2 = x * x;
        1.0 - x2 / 6.0 * (1.0 - x2 / 20.0)
    } else {
        x.sin() / x
    }
}

/// sinc²(x).
#[inline]
pub fn sinc2(x: f64) -> f64 {
    let s = sinc(x);
    s * s
}

/// x − sin(x), accurate to a few ulps for all x (no cancellation near 0).
#[inline]
pub fn x_minus_sin(x: f64) -> f64 {
    if x.abs() >= 1.0 {
        return x - x.sin();
    }
    // x³/3! − x⁵/5! + x⁷/7! − …, summed from the small end; for |x| < 1 the
    // first omitted term, x²³/23!, is below 4e-23 of the leading x³/6.
    let x2 = x * x;
    let mut term = x * x2 / 6.0;
    let mut terms = [0.0; 11];
    for (i, t) in terms.iter_mut().enumerate() {
        *t = term;
        let a = (2 * i + 4) as f64;
        term *= -x2 / (a * (a + 1.0));
    }
    terms.iter().rev().sum()
}

/// 1 − sinc²(x) = (1 − sinc x)(1 + sinc x), with 1 − sinc x = (x − sin x)/x,
/// accurate for all x including x → 0, where it tends to x²/3.
#[inline]
pub fn one_minus_sinc2(x: f64) -> f64 {
    if x == 0.0 {
        return 0.0;
    }
    let one_minus = x_minus_sin(x) / x;
    one_minus * (2.0 - one_minus)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_minus_sinc2_matches_its_series_and_direct_form() {
        // Small x: 1 − sinc²x = x²/3 − 2x⁴/45 + x⁶/315 − … (series of sin²x/x²,
        // Abramowitz & Stegun 4.3.65 squared); direct evaluation loses everything here.
        for &x in &[1e-8_f64, 1e-5, 1e-3, 0.01, 0.1] {
            let x2 = x * x;
            let (x4, x6, x8) = (x2 * x2, x2 * x2 * x2, x2 * x2 * x2 * x2);
            let series = x2 / 3.0 - 2.0 * x4 / 45.0 + x6 / 315.0 - 2.0 * x8 / 14175.0;
            let got = one_minus_sinc2(x);
            // The first omitted term is 4x¹⁰/467775 < 1e-5·x¹⁰.
            assert!(
                (got - series).abs() <= 1e-15 * series + 1e-5 * x8 * x2,
                "x = {x}: {got} vs {series}"
            );
        }
        // Large x: the direct form has no cancellation.
        for &x in &[1.0_f64, 2.0, 3.0, 10.0, 1e3] {
            let direct = 1.0 - (x.sin() / x).powi(2);
            assert!((one_minus_sinc2(x) - direct).abs() < 4e-16, "x = {x}");
        }
        assert_eq!(one_minus_sinc2(0.0), 0.0);
    }

    #[test]
    fn x_minus_sin_is_continuous_across_the_switch() {
        let below = x_minus_sin(1.0 - 1e-12);
        let above = x_minus_sin(1.0);
        assert!((below - above).abs() < 1e-12);
    }
}
