//! The smallest set holding half of ∫F², by quadrature, for the analytic
//! integrands with no closed form ([`super::Concentration`]).
//!
//! By the bathtub principle (Lieb & Loss, *Analysis*, Thm. 1.14) the
//! smallest set S with ∫_S F² ≥ ½∫F² is a superlevel set {F² > s} (plus
//! part of the level set {F² = s} when F² has a plateau there). With
//! M(s) = P(F² > s) and E(s) = E\[F²; F² > s\] under the sampling measure
//! (uniform on T², S², H²), both decrease in s; [`half_energy`] bisects s
//! for E(s) = ½E(0) and interpolates between the two brackets, which is
//! exact across a plateau (there E is linear in M with slope s).
//!
//! Two quadratures feed it:
//! - [`separable`]: F² = a(x)·b(y) with x discretised (weights w_k, values
//!   a_k) and y handled by a closed form or table: P(b > r) and E\[b; b > r\]
//!   at r = s/a_k. Both are continuous in s, so the sums are too
//!   (the real Y_l^m with m ≠ 0, the periodic Gaussian).
//! - [`profile`]: F² of one variable t, tabulated at nodes and taken
//!   linear between them, with a sampling density w(t): each cell's part
//!   above s is an exact sub-interval, integrated by 4-point Gauss–Legendre
//!   (the zonal Y_l^0).

use super::Concentration;

/// Bisection steps on the level s: 2^−200 of the range is below any f64
/// spacing, and the loop stops earlier once the midpoint rounds to a bracket.
const STEPS: usize = 200;

/// The half-energy set from M(s), E(s) (see the module doc) on
/// s ∈ [0, `smax`], smax ≥ max F². None when E(0) is not positive.
pub fn half_energy(smax: f64, eval: impl Fn(f64) -> (f64, f64)) -> Option<Concentration> {
    let (m0, total) = eval(0.0);
    if !(total > 0.0 && total.is_finite() && smax > 0.0) {
        return None;
    }
    let half = 0.5 * total;
    let (mut lo, mut hi) = (0.0, smax);
    let (mut at_lo, mut at_hi) = ((m0, total), eval(smax));
    for _ in 0..STEPS {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        let v = eval(mid);
        if v.1 >= half {
            (lo, at_lo) = (mid, v);
        } else {
            (hi, at_hi) = (mid, v);
        }
    }
    // E(lo) ≥ half > E(hi): take the share of the level set between them.
    let ((m_lo, e_lo), (m_hi, e_hi)) = (at_lo, at_hi);
    let measure = if e_lo > e_hi {
        m_hi + (half - e_hi) / (e_lo - e_hi) * (m_lo - m_hi)
    } else {
        m_lo
    };
    Some(Concentration {
        measure,
        share: 0.5,
    })
}

/// F² = a(x)·b(y) under a product probability measure: `outer` holds the
/// quadrature weights w_k (summing to 1) and values a_k ≥ 0 of x,
/// `inner(r)` returns (P(b > r), E\[b; b > r\]) for r ≥ 0, and `bmax` ≥ max b.
pub fn separable(
    outer: &[(f64, f64)],
    bmax: f64,
    inner: impl Fn(f64) -> (f64, f64),
) -> Option<Concentration> {
    let amax = outer.iter().map(|&(_, a)| a).fold(0.0, f64::max);
    half_energy(amax * bmax, |s| {
        let (mut m, mut e) = (0.0, 0.0);
        for &(w, a) in outer {
            if a > 0.0 {
                let (q, eb) = inner(s / a);
                m += w * q;
                e += w * a * eb;
            }
        }
        (m, e)
    })
}

/// 4-point Gauss–Legendre on [−1, 1] (Abramowitz & Stegun, Table 25.4).
const GL4: [(f64, f64); 4] = [
    (-0.861_136_311_594_052_6, 0.347_854_845_137_453_9),
    (-0.339_981_043_584_856_3, 0.652_145_154_862_546_1),
    (0.339_981_043_584_856_3, 0.652_145_154_862_546_1),
    (0.861_136_311_594_052_6, 0.347_854_845_137_453_9),
];

/// F² = a(t), one variable, t ∈ [t_0, t_K] under the probability density
/// `density` (∫ density = 1 over the nodes' range): `nodes` are (t_k, a_k)
/// in increasing t, a taken linear between them.
pub fn profile(nodes: &[(f64, f64)], density: impl Fn(f64) -> f64) -> Option<Concentration> {
    let amax = nodes.iter().map(|&(_, a)| a).fold(0.0, f64::max);
    // ∫_p^q density·{1, a} with a linear between (t0, a0) and (t1, a1).
    let part = |p: f64, q: f64, (t0, a0): (f64, f64), (t1, a1): (f64, f64)| {
        let (c, h) = (0.5 * (p + q), 0.5 * (q - p));
        let (mut m, mut e) = (0.0, 0.0);
        for (x, w) in GL4 {
            let t = c + h * x;
            let d = w * h * density(t);
            m += d;
            e += d * (a0 + (a1 - a0) * (t - t0) / (t1 - t0));
        }
        (m, e)
    };
    // Whole cells, once.
    let whole: Vec<(f64, f64)> = nodes
        .windows(2)
        .map(|c| part(c[0].0, c[1].0, c[0], c[1]))
        .collect();
    half_energy(amax, |s| {
        let (mut m, mut e) = (0.0, 0.0);
        for (c, w) in nodes.windows(2).zip(&whole) {
            let ((t0, a0), (t1, a1)) = (c[0], c[1]);
            let (p, q) = match (a0 > s, a1 > s) {
                (false, false) => continue,
                (true, true) => {
                    m += w.0;
                    e += w.1;
                    continue;
                }
                // The linear a crosses s at tc.
                (true, false) => (t0, t0 + (a0 - s) / (a0 - a1) * (t1 - t0)),
                (false, true) => (t0 + (s - a0) / (a1 - a0) * (t1 - t0), t1),
            };
            let (dm, de) = part(p, q, c[0], c[1]);
            m += dm;
            e += de;
        }
        (m, e)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_plateau_gives_half_its_measure() {
        // F² ≡ 3 on [0, 1]: any half of it holds half the energy.
        let c = profile(&[(0.0, 3.0), (0.5, 3.0), (1.0, 3.0)], |_| 1.0).unwrap();
        assert!((c.measure - 0.5).abs() < 1e-15, "{c:?}");
        // Separable with a two-valued inner b: b = 4 on a quarter, 0
        // elsewhere; E[b] = 1; half the energy is half of that quarter.
        let inner = |r: f64| if r < 4.0 { (0.25, 1.0) } else { (0.0, 0.0) };
        let c = separable(&[(1.0, 1.0)], 4.0, inner).unwrap();
        assert!((c.measure - 0.125).abs() < 1e-15, "{c:?}");
    }

    #[test]
    fn a_linear_profile_matches_its_closed_form() {
        // F² = t on [0, 1], uniform: ∫_a^1 t dt = ½·½ gives a = 1/√2, and
        // the set [a, 1] has measure 1 − 1/√2.
        let nodes: Vec<(f64, f64)> = (0..=8).map(|k| (k as f64 / 8.0, k as f64 / 8.0)).collect();
        let c = profile(&nodes, |_| 1.0).unwrap();
        assert!((c.measure - (1.0 - 0.5f64.sqrt())).abs() < 1e-14, "{c:?}");
        assert!(profile(&[(0.0, 0.0), (1.0, 0.0)], |_| 1.0).is_none());
    }
}
