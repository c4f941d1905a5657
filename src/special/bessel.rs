//! Bessel functions of orders 0 and 1, from `libm` (a port of FreeBSD's msun,
//! Sun's fdlibm), and of the orders ν = d/2, d = 1…4, that the Fourier
//! transform of a ball in R^d needs: the half-integer orders in closed form
//! (Abramowitz & Stegun 10.1.11–12 with 10.1.1), J_2 and Y_2 by the
//! recurrence 9.1.27, and a power series (9.1.10) near 0.

/// J0(x), the Bessel function of the first kind of order 0.
#[inline]
pub fn j0(x: f64) -> f64 {
    libm::j0(x)
}

/// The n-th positive zero j_{0,n} of J0 (n ≥ 1): McMahon's expansion
/// (Abramowitz & Stegun 9.5.12) refined by Newton's method, J0' = −J1.
pub fn j0_zero(n: usize) -> f64 {
    let b = (n as f64 - 0.25) * std::f64::consts::PI;
    let mut x = b + 1.0 / (8.0 * b) - 31.0 / (384.0 * b.powi(3)) + 3779.0 / (15360.0 * b.powi(5));
    for _ in 0..8 {
        let dx = j0(x) / j1(x);
        x += dx;
        if dx.abs() < 1e-15 * x {
            break;
        }
    }
    x
}

/// J1(x), the Bessel function of the first kind of order 1.
#[inline]
pub fn j1(x: f64) -> f64 {
    libm::j1(x)
}

/// Y1(x), the Bessel function of the second kind of order 1.
#[inline]
pub fn y1(x: f64) -> f64 {
    libm::y1(x)
}

/// An upper bound C(x0) with J1(x)² ≤ C(x0)/x for every x ≥ x0 > 0.
///
/// Nicholson's formula makes x·(J_ν(x)² + Y_ν(x)²) a decreasing function of
/// x for ν > 1/2 (Watson, *A Treatise on the Theory of Bessel Functions*,
/// §13.74), tending to 2/π. So for x ≥ x0, J1(x)² ≤ J1² + Y1² ≤ x0(J1(x0)² + Y1(x0)²)/x.
pub fn j1_squared_envelope(x0: f64) -> f64 {
    let (j, y) = (j1(x0), y1(x0));
    x0 * (j * j + y * y)
}

/// Γ(ν + 1) for ν = d/2, d = 1…4: √π/2, 1, 3√π/4, 2.
fn gamma_half_order_plus_one(d: usize) -> f64 {
    let sqrt_pi = std::f64::consts::PI.sqrt();
    match d {
        1 => 0.5 * sqrt_pi,
        2 => 1.0,
        3 => 0.75 * sqrt_pi,
        _ => 2.0,
    }
}

/// Below this x, J_{d/2} is summed from its power series (A&S 9.1.10):
/// the terms fall at least as (x²/4)/m per step, and the closed forms
/// (sin x/x − cos x, 2J1/x − J0) lose digits to cancellation as x → 0.
const SERIES_BELOW: f64 = 2.0;

/// J_ν(x), ν = d/2, by A&S 9.1.10: (x/2)^ν Σ_m (−x²/4)^m / (m! Γ(m + ν + 1)),
/// for 0 ≤ x < [`SERIES_BELOW`]; 30 terms reach f64 rounding there.
fn j_half_order_series(d: usize, x: f64) -> f64 {
    let nu = 0.5 * d as f64;
    let q = -0.25 * x * x;
    let mut term = 1.0 / gamma_half_order_plus_one(d);
    let mut sum = term;
    for m in 1..30 {
        let m = m as f64;
        term *= q / (m * (m + nu));
        sum += term;
    }
    (0.5 * x).powf(nu) * sum
}

/// J_{d/2}(x) for d = 1…4 and x ≥ 0: J_{1/2} = √(2/πx) sin x, J_1 (libm),
/// J_{3/2} = √(2/πx)(sin x/x − cos x) (A&S 10.1.11 with 10.1.1), J_2 =
/// 2J_1/x − J_0 (A&S 9.1.27); near 0 the series. Panics on another d (a
/// programming error: the ball checks its dimension).
pub fn j_half_order(d: usize, x: f64) -> f64 {
    assert!((1..=4).contains(&d), "J_(d/2) for d = 1..4, not {d}");
    if d == 2 {
        return j1(x);
    }
    if x < SERIES_BELOW {
        return j_half_order_series(d, x);
    }
    let r = (2.0 / (std::f64::consts::PI * x)).sqrt();
    match d {
        1 => r * x.sin(),
        3 => r * (x.sin() / x - x.cos()),
        _ => 2.0 * j1(x) / x - j0(x),
    }
}

/// Y_{d/2}(x) for d = 1…4 and x > 0: Y_{1/2} = −√(2/πx) cos x, Y_1 (libm),
/// Y_{3/2} = −√(2/πx)(cos x/x + sin x) (A&S 10.1.12 with 10.1.1), Y_2 =
/// 2Y_1/x − Y_0 (A&S 9.1.27; no cancellation: both terms are negative
/// near 0, and only the envelope below uses it).
pub fn y_half_order(d: usize, x: f64) -> f64 {
    assert!((1..=4).contains(&d), "Y_(d/2) for d = 1..4, not {d}");
    let r = (2.0 / (std::f64::consts::PI * x)).sqrt();
    match d {
        1 => -r * x.cos(),
        2 => y1(x),
        3 => -r * (x.cos() / x + x.sin()),
        _ => 2.0 * y1(x) / x - libm::y0(x),
    }
}

/// An upper bound C(x0) with J_{d/2}(x)² ≤ C(x0)/x for every x ≥ x0 > 0,
/// d = 1…4: x0·(J_ν(x0)² + Y_ν(x0)²), ν = d/2, by Nicholson's formula as in
/// [`j1_squared_envelope`] (x(J_ν² + Y_ν²) decreases for ν > 1/2, Watson
/// §13.74; for ν = 1/2 it is the constant 2/π, since J² + Y² = 2/(πx)).
/// Rounded up by 1e-12 so that rounding of J and Y cannot break it.
pub fn j_half_order_squared_envelope(d: usize, x0: f64) -> f64 {
    if d == 2 {
        return j1_squared_envelope(x0);
    }
    if d == 1 {
        return 2.0 / std::f64::consts::PI * (1.0 + 1e-12);
    }
    let (j, y) = (j_half_order(d, x0), y_half_order(d, x0));
    x0 * (j * j + y * y) * (1.0 + 1e-12)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn j1_matches_published_values() {
        // Abramowitz & Stegun Table 9.1 (10 decimals).
        assert!((j1(1.0) - 0.4400505857).abs() < 1e-10);
        assert!((j1(2.0) - 0.5767248078).abs() < 1e-10);
        assert!((j1(5.0) - -0.3275791376).abs() < 1e-10);
        // First zero j_{1,1} = 3.8317059702 (A&S Table 9.5).
        assert!(j1(3.8317059702).abs() < 1e-9);
    }

    #[test]
    fn j0_and_its_zeros_match_published_values() {
        // Abramowitz & Stegun Table 9.1 and Table 9.5 (zeros j_{0,s}).
        assert!((j0(1.0) - 0.7651976866).abs() < 1e-10);
        assert!((j0(5.0) - -0.1775967713).abs() < 1e-10);
        for (n, z) in [
            (1, 2.4048255577),
            (2, 5.5200781103),
            (6, 18.0710639679),
            (20, 62.0484691902),
        ] {
            assert!((j0_zero(n) - z).abs() < 1e-9, "n = {n}: {}", j0_zero(n));
        }
    }

    #[test]
    fn envelope_bounds_j1_squared_and_tends_to_two_over_pi() {
        for &x0 in &[0.5_f64, 1.0, std::f64::consts::FRAC_PI_2, 3.0, 10.0] {
            let c = j1_squared_envelope(x0);
            let mut x = x0;
            while x < 400.0 {
                assert!(j1(x).powi(2) <= c / x * (1.0 + 1e-12), "x0 = {x0}, x = {x}");
                x += 0.01;
            }
        }
        assert!((j1_squared_envelope(1e4) - 2.0 / std::f64::consts::PI).abs() < 1e-4);
    }

    /// J_ν and Y_ν, ν = 1/2, 3/2, 2: Abramowitz & Stegun Table 9.1 (J_2,
    /// Y_2 at 1, 2, 5, 10) and Table 10.1 (j_n = √(π/2x) J_{n+1/2}), the
    /// values here to 15 digits from mpmath 1.3 at 30 digits (hypergeometric
    /// series, not these closed forms), agreeing with the tables' 10.
    #[test]
    fn half_orders_match_published_values() {
        let j = [
            (
                1,
                [
                    0.251892940326001,
                    0.540973789934528,
                    0.671396707141803,
                    0.513016136561828,
                    -0.342167984798162,
                    -0.13726373575505,
                ],
            ),
            (
                2,
                [
                    0.049937526036242,
                    0.242268457674874,
                    0.440050585744934,
                    0.576724807756873,
                    -0.327579137591465,
                    0.0434727461688614,
                ],
            ),
            (
                3,
                [
                    0.00840203430150014,
                    0.0917016996256513,
                    0.240297839123427,
                    0.491293778687162,
                    -0.169651306144741,
                    0.197982492755893,
                ],
            ),
            (
                4,
                [
                    0.00124895865879992,
                    0.0306040234586826,
                    0.1149034849319,
                    0.352834028615638,
                    0.0465651162777522,
                    0.254630313685121,
                ],
            ),
        ];
        let xs = [0.1, 0.5, 1.0, 2.0, 5.0, 10.0];
        for (d, want) in j {
            for (x, w) in xs.iter().zip(want) {
                let got = j_half_order(d, *x);
                assert!(
                    (got - w).abs() < 2e-14 * w.abs().max(0.1),
                    "J_{d}/2({x}) = {got} vs {w}"
                );
            }
        }
        let y = [
            (
                1,
                [
                    -0.990245880243405,
                    -0.431098868018376,
                    0.234785710406248,
                    -0.101217709185108,
                ],
            ),
            (
                3,
                [
                    -2.52146555042134,
                    -1.10249557516018,
                    -0.395623281358704,
                    0.32192444296114,
                ],
            ),
            (
                4,
                [
                    -5.44137083717427,
                    -1.65068260681625,
                    -0.617408104190683,
                    0.367662882605525,
                ],
            ),
        ];
        for (d, want) in y {
            for (x, w) in [0.5, 1.0, 2.0, 5.0].iter().zip(want) {
                let got = y_half_order(d, *x);
                assert!(
                    (got - w).abs() < 2e-14 * w.abs(),
                    "Y_{d}/2({x}) = {got} vs {w}"
                );
            }
        }
        // Series and closed form meet at the switch (continuity at x = 2).
        for d in [1, 3, 4] {
            let (a, b) = (
                j_half_order_series(d, SERIES_BELOW),
                j_half_order(d, SERIES_BELOW),
            );
            assert!((a - b).abs() < 1e-14, "d = {d}: {a} vs {b}");
        }
    }

    #[test]
    fn half_order_envelopes_bound_the_squares() {
        for d in 1..=4 {
            for &x0 in &[0.3_f64, 1.0, 2.5, 7.0] {
                let c = j_half_order_squared_envelope(d, x0);
                let mut x = x0;
                while x < 300.0 {
                    assert!(
                        j_half_order(d, x).powi(2) <= c / x,
                        "d = {d}, x0 = {x0}, x = {x}"
                    );
                    x += 0.013;
                }
            }
            // It tends to 2/π (the asymptotic amplitude of J_ν²·x).
            let c = j_half_order_squared_envelope(d, 1e4);
            assert!(
                (c - 2.0 / std::f64::consts::PI).abs() < 1e-3,
                "d = {d}: {c}"
            );
        }
    }
}
