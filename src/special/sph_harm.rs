//! Spherical harmonics, complex and real, orthonormal on S² (convention in
//! [`legendre`](super::legendre)).
//!
//! Real harmonics: Y_{l,0} = P̄_l^0; for m > 0, Y_{l,m} = √2 (−1)^m P̄_l^m cos(mφ)
//! and Y_{l,−m} = √2 (−1)^m P̄_l^m sin(mφ). The (−1)^m cancels the
//! Condon–Shortley phase, so Y_{1,1} ∝ +x and Y_{1,−1} ∝ +y.

use super::legendre::{LegendreTable, column_offset, pbar};

/// (cos θ, sin θ, φ) of a unit vector; sin θ from √(x² + y²), accurate at the poles.
pub fn angles(p: &[f64]) -> (f64, f64, f64) {
    let s = (p[0] * p[0] + p[1] * p[1]).sqrt();
    let phi = if s == 0.0 { 0.0 } else { p[1].atan2(p[0]) };
    (p[2], s, phi)
}

/// All P̄_l^m (0 ≤ m ≤ l ≤ lmax) at one point, with their packing.
pub struct Harmonics {
    table: LegendreTable,
    values: Vec<f64>,
}

impl Harmonics {
    /// A workspace for degrees up to `lmax`.
    pub fn new(lmax: usize) -> Self {
        let table = LegendreTable::new(lmax);
        let size = (lmax + 1) * (lmax + 2) / 2;
        Harmonics {
            table,
            values: vec![0.0; size],
        }
    }

    /// Evaluates P̄_l^m at the unit vector p; returns φ.
    pub fn at(&mut self, p: &[f64]) -> f64 {
        let (x, s, phi) = angles(p);
        self.table.eval(x, s, &mut self.values);
        phi
    }

    /// P̄_l^m (m ≥ 0) of the last point.
    pub fn p(&self, l: usize, m: usize) -> f64 {
        self.values[column_offset(self.table.lmax, m) + l - m]
    }
}

/// Complex Y_l^m(p) = P̄_l^|m| e^{imφ}, with Y_l^{−m} = (−1)^m conj(Y_l^m).
pub fn ylm(l: usize, m: i64, p: &[f64]) -> (f64, f64) {
    let (x, s, phi) = angles(p);
    let ma = m.unsigned_abs() as usize;
    let v = pbar(l, ma, x, s);
    let (s, c) = (m as f64 * phi).sin_cos();
    let sign = if m < 0 && ma % 2 == 1 { -1.0 } else { 1.0 };
    (sign * v * c, sign * v * s)
}

/// Real Y_{l,m}(p) (see the module doc).
pub fn ylm_real(l: usize, m: i64, p: &[f64]) -> f64 {
    let (x, s, phi) = angles(p);
    let ma = m.unsigned_abs() as usize;
    let v = pbar(l, ma, x, s);
    let cs = if ma % 2 == 1 { -1.0 } else { 1.0 };
    match m {
        0 => v,
        m if m > 0 => std::f64::consts::SQRT_2 * cs * v * (m as f64 * phi).cos(),
        _ => std::f64::consts::SQRT_2 * cs * v * (ma as f64 * phi).sin(),
    }
}
