//! Legendre polynomials and fully normalized associated Legendre functions.
//!
//! Convention (used throughout mcvar): the orthonormal spherical harmonics
//! Y_l^m(θ, φ) = P̄_l^m(cos θ) e^{imφ}, with
//! P̄_l^m(x) = √((2l+1)/(4π) · (l−m)!/(l+m)!) · P_l^m(x), m ≥ 0, and P_l^m
//! including the Condon–Shortley phase (−1)^m; Y_l^{−m} = (−1)^m conj(Y_l^m).
//! So ∫_{S²} Y_l^m conj(Y_l'^m') dΩ = δ_ll' δ_mm'. The paper's S–15 has an extra
//! √(2 − δ_0m) (the normalization of *real* harmonics) while its Table 1 says
//! the inner product is 4π; mcvar uses neither: its harmonics are orthonormal,
//! and its sampling spectra carry the factor 4π/N that makes white noise 1.
//!
//! P̄_l^m is computed by the standard forward column recurrences (e.g.
//! Holmes & Featherstone 2002, J. Geodesy 76:279, eqs. 11–13):
//! P̄_0^0 = 1/√(4π); P̄_m^m = −√((2m+1)/(2m)) sinθ P̄_{m−1}^{m−1};
//! P̄_{m+1}^m = √(2m+3) x P̄_m^m;
//! P̄_l^m = a_lm (x P̄_{l−1}^m − b_lm P̄_{l−2}^m), a_lm = √((4l²−1)/(l²−m²)),
//! b_lm = √(((l−1)²−m²)/(4(l−1)²−1)). No factorial is ever formed. Near the
//! poles x·P̄ is formed as ±(P̄ − u·P̄) with u = 1 − |x| = sin²θ/(1 + |x|),
//! which keeps the digits that x = cos θ itself loses there. Near the
//! poles the sectoral values sin^m θ underflow; as Holmes & Featherstone do,
//! the recurrence runs on values scaled by 10^280 ([`SCALE`]), which extends
//! the range to ~1e-588 before a sectoral value is flushed to zero, and
//! unscales at the end. Values below ~1e-280 in magnitude (far inside the
//! evanescent zone near a pole at high m) may therefore come out as 0: an
//! absolute error under 1e-280, never a NaN or a subnormal-born garbage value.

/// The scale of the recurrences: values are carried × 1e280.
pub const SCALE: f64 = 1e280;
/// 1/SCALE.
pub const INV_SCALE: f64 = 1e-280;

/// P_l(x) for l = 0..=lmax by Bonnet's recurrence (l+1)P_{l+1} = (2l+1)xP_l − lP_{l−1}.
pub fn legendre_p_all(lmax: usize, x: f64, out: &mut [f64]) {
    out[0] = 1.0;
    if lmax == 0 {
        return;
    }
    out[1] = x;
    for l in 1..lmax {
        let lf = l as f64;
        out[l + 1] = ((2.0 * lf + 1.0) * x * out[l] - lf * out[l - 1]) / (lf + 1.0);
    }
}

/// P_l(x).
pub fn legendre_p(l: usize, x: f64) -> f64 {
    let mut v = vec![0.0; l + 1];
    legendre_p_all(l, x, &mut v);
    v[l]
}

/// The recurrence coefficients of P̄_l^m up to degree L, precomputed once.
#[derive(Debug, Clone)]
pub struct LegendreTable {
    /// The largest degree L.
    pub lmax: usize,
    /// −√((2m+1)/(2m)) for m = 1..=L (index m; index 0 unused).
    pub sectoral: Vec<f64>,
    /// a_lm, b_lm at [offset(m) + l − m].
    pub a: Vec<f64>,
    /// b_lm.
    pub b: Vec<f64>,
}

impl LegendreTable {
    /// Coefficients for degrees 0..=lmax.
    pub fn new(lmax: usize) -> Self {
        let mut sectoral = vec![0.0; lmax + 1];
        for (m, s) in sectoral.iter_mut().enumerate().skip(1) {
            let mf = m as f64;
            *s = -((2.0 * mf + 1.0) / (2.0 * mf)).sqrt();
        }
        let size = (lmax + 1) * (lmax + 2) / 2;
        let (mut a, mut b) = (vec![0.0; size], vec![0.0; size]);
        for m in 0..=lmax {
            let off = column_offset(lmax, m);
            for l in m..=lmax {
                let (lf, mf) = (l as f64, m as f64);
                if l == m {
                    continue;
                }
                if l == m + 1 {
                    a[off + l - m] = (2.0 * mf + 3.0).sqrt();
                    continue;
                }
                a[off + l - m] = ((4.0 * lf * lf - 1.0) / (lf * lf - mf * mf)).sqrt();
                let l1 = lf - 1.0;
                b[off + l - m] = ((l1 * l1 - mf * mf) / (4.0 * l1 * l1 - 1.0)).sqrt();
            }
        }
        LegendreTable {
            lmax,
            sectoral,
            a,
            b,
        }
    }

    /// The start of column m in the packed arrays.
    pub fn offset(&self, m: usize) -> usize {
        column_offset(self.lmax, m)
    }

    /// P̄_l^m(cos θ) for all 0 ≤ m ≤ l ≤ L at one point, packed by column m
    /// ([`offset`](Self::offset)(m) + l − m), given x = cos θ and s = sin θ ≥ 0.
    pub fn eval(&self, x: f64, s: f64, out: &mut [f64]) {
        let lmax = self.lmax;
        // u = 1 − |x| = s²/(1 + |x|), exact to a few ulps even where x rounds to ±1.
        let u = s * s / (1.0 + x.abs());
        let sign = if x < 0.0 { -1.0 } else { 1.0 };
        let mut pmm = SCALE / (4.0 * std::f64::consts::PI).sqrt();
        for m in 0..=lmax {
            if m > 0 {
                pmm *= self.sectoral[m] * s;
                if pmm.abs() < f64::MIN_POSITIVE {
                    // Below 1e-588 unscaled: flush rather than carry a subnormal.
                    pmm = 0.0;
                }
            }
            let off = self.offset(m);
            out[off] = pmm * INV_SCALE;
            if m == lmax {
                break;
            }
            let mut p2 = pmm;
            let mut p1 = self.a[off + 1] * x * pmm;
            out[off + 1] = p1 * INV_SCALE;
            for l in m + 2..=lmax {
                let i = off + l - m;
                // x·p1 as sign·(p1 − u·p1): keeps the digits of u = 1 − |x| near the poles.
                let xp1 = sign * (p1 - u * p1);
                let p = self.a[i] * (xp1 - self.b[i] * p2);
                out[i] = p * INV_SCALE;
                p2 = p1;
                p1 = p;
            }
        }
    }
}

/// The start of column m when columns m = 0..=L, of lengths L − m + 1, are
/// packed: Σ_{j<m}(L − j + 1) = m(L + 1) − m(m − 1)/2.
pub fn column_offset(lmax: usize, m: usize) -> usize {
    m * (lmax + 1) - m * m.saturating_sub(1) / 2
}

/// P̄_l^m(cos θ) for one (l, m) at many points: [`pbar`]'s recurrences
/// with their coefficients formed once (the same operations, so the same
/// values to the bit).
pub struct PbarColumn {
    l: usize,
    m: usize,
    /// −√((2k+1)/(2k)), k = 1..=m.
    sectoral: Vec<f64>,
    /// (a_dm, b_dm) for d = m+2..=l.
    ab: Vec<(f64, f64)>,
}

impl PbarColumn {
    /// The column of degree `l` and order `m` ≤ l.
    pub fn new(l: usize, m: usize) -> Self {
        debug_assert!(m <= l);
        let sectoral = (1..=m)
            .map(|k| {
                let kf = k as f64;
                -((2.0 * kf + 1.0) / (2.0 * kf)).sqrt()
            })
            .collect();
        let mf = m as f64;
        let ab = (m + 2..=l)
            .map(|d| {
                let lf = d as f64;
                let a = ((4.0 * lf * lf - 1.0) / (lf * lf - mf * mf)).sqrt();
                let l1 = lf - 1.0;
                (a, ((l1 * l1 - mf * mf) / (4.0 * l1 * l1 - 1.0)).sqrt())
            })
            .collect();
        PbarColumn { l, m, sectoral, ab }
    }

    /// P̄_l^m at x = cos θ, s = sin θ ≥ 0; equal to [`pbar`]`(l, m, x, s)`.
    pub fn at(&self, x: f64, s: f64) -> f64 {
        let u = s * s / (1.0 + x.abs());
        let sign = if x < 0.0 { -1.0 } else { 1.0 };
        let mut pmm = SCALE / (4.0 * std::f64::consts::PI).sqrt();
        for c in &self.sectoral {
            pmm *= c * s;
            if pmm.abs() < f64::MIN_POSITIVE {
                return 0.0;
            }
        }
        if self.l == self.m {
            return pmm * INV_SCALE;
        }
        let mut p2 = pmm;
        let mut p1 = (2.0 * self.m as f64 + 3.0).sqrt() * x * pmm;
        for &(a, b) in &self.ab {
            let p = a * (sign * (p1 - u * p1) - b * p2);
            p2 = p1;
            p1 = p;
        }
        p1 * INV_SCALE
    }
}

/// One value P̄_l^m(cos θ), 0 ≤ m ≤ l, by the same recurrences as
/// [`LegendreTable::eval`] with coefficients formed on the fly: O(l), no allocation.
pub fn pbar(l: usize, m: usize, x: f64, s: f64) -> f64 {
    debug_assert!(m <= l);
    let u = s * s / (1.0 + x.abs());
    let sign = if x < 0.0 { -1.0 } else { 1.0 };
    let mut pmm = SCALE / (4.0 * std::f64::consts::PI).sqrt();
    for k in 1..=m {
        let kf = k as f64;
        pmm *= -((2.0 * kf + 1.0) / (2.0 * kf)).sqrt() * s;
        if pmm.abs() < f64::MIN_POSITIVE {
            return 0.0;
        }
    }
    if l == m {
        return pmm * INV_SCALE;
    }
    let mf = m as f64;
    let mut p2 = pmm;
    let mut p1 = (2.0 * mf + 3.0).sqrt() * x * pmm;
    for d in m + 2..=l {
        let lf = d as f64;
        let a = ((4.0 * lf * lf - 1.0) / (lf * lf - mf * mf)).sqrt();
        let l1 = lf - 1.0;
        let b = ((l1 * l1 - mf * mf) / (4.0 * l1 * l1 - 1.0)).sqrt();
        let p = a * (sign * (p1 - u * p1) - b * p2);
        p2 = p1;
        p1 = p;
    }
    p1 * INV_SCALE
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_column_equals_pbar_to_the_bit() {
        for (l, m) in [(0, 0), (1, 0), (1, 1), (4, 0), (7, 3), (40, 40), (300, 17)] {
            let col = PbarColumn::new(l, m);
            for t in [0.0f64, 1e-9, 0.3, 1.0, 1.57, 2.0, 3.1, std::f64::consts::PI] {
                let (s, x) = t.sin_cos();
                assert_eq!(
                    col.at(x, s).to_bits(),
                    pbar(l, m, x, s).to_bits(),
                    "{l} {m} {t}"
                );
            }
        }
    }
}
