//! Central moments up to the fourth, merged pairwise in a fixed order.
//!
//! Pébay, "Formulas for robust, one-pass parallel computation of covariances
//! and arbitrary-order statistical moments", Sandia SAND2008-6212, eqs. 3.1
//! (the pairwise update of Chan, Golub & LeVeque 1979 for M2, extended to M3
//! and M4). A single value is the merge of (1, x, 0, 0, 0) into the
//! accumulator, so one-pass accumulation and the parallel merge are one code
//! path; blocks are merged in index order, so the result depends on the data
//! and the block size only, never on the thread count.

/// Count, mean and central sums M_p = Σ(x − mean)^p for p = 2, 3, 4.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Moments {
    /// Number of values.
    pub count: u64,
    /// Their mean.
    pub mean: f64,
    /// Σ(x − mean)².
    pub m2: f64,
    /// Σ(x − mean)³.
    pub m3: f64,
    /// Σ(x − mean)⁴.
    pub m4: f64,
}

impl Moments {
    /// Adds one value.
    pub fn push(&mut self, x: f64) {
        self.merge(&Moments {
            count: 1,
            mean: x,
            m2: 0.0,
            m3: 0.0,
            m4: 0.0,
        });
    }

    /// Merges `b` into `self` (Pébay 2008, eq. 3.1).
    pub fn merge(&mut self, b: &Moments) {
        if b.count == 0 {
            return;
        }
        if self.count == 0 {
            *self = *b;
            return;
        }
        let (na, nb) = (self.count as f64, b.count as f64);
        let n = na + nb;
        let delta = b.mean - self.mean;
        let d_n = delta / n;
        let m2 = self.m2 + b.m2 + delta * d_n * na * nb;
        let m3 = self.m3
            + b.m3
            + delta * d_n * d_n * na * nb * (na - nb)
            + 3.0 * d_n * (na * b.m2 - nb * self.m2);
        let m4 = self.m4
            + b.m4
            + delta * d_n * d_n * d_n * na * nb * (na * na - na * nb + nb * nb)
            + 6.0 * d_n * d_n * (na * na * b.m2 + nb * nb * self.m2)
            + 4.0 * d_n * (na * b.m3 - nb * self.m3);
        self.count += b.count;
        self.mean += d_n * nb;
        self.m2 = m2;
        self.m3 = m3;
        self.m4 = m4;
    }

    /// The unbiased sample variance s² = M2/(T − 1); 0 for T < 2.
    pub fn variance(&self) -> f64 {
        if self.count < 2 {
            0.0
        } else {
            self.m2 / (self.count - 1) as f64
        }
    }

    /// The standard error of s²: √((m4 − (T−3)/(T−1)·s⁴)/T), from
    /// Var(s²) = µ4/T − σ⁴(T−3)/(T(T−1)), with m4 = M4/T estimating µ4.
    /// NaN for T < 4.
    pub fn variance_se(&self) -> f64 {
        let t = self.count as f64;
        if self.count < 4 {
            return f64::NAN;
        }
        let s2 = self.variance();
        let m4 = self.m4 / t;
        ((m4 - (t - 3.0) / (t - 1.0) * s2 * s2) / t).max(0.0).sqrt()
    }

    /// The standard error of the mean, s/√T.
    pub fn mean_se(&self) -> f64 {
        (self.variance() / self.count as f64).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two-pass moments, exact for small integers: the oracle.
    fn two_pass(xs: &[f64]) -> (f64, f64, f64, f64) {
        let n = xs.len() as f64;
        let mean = xs.iter().sum::<f64>() / n;
        let m = |p: i32| xs.iter().map(|x| (x - mean).powi(p)).sum::<f64>();
        (mean, m(2), m(3), m(4))
    }

    #[test]
    fn push_and_merge_agree_with_two_pass() {
        let xs: Vec<f64> = (0..1000).map(|i| ((i * 7919) % 101) as f64 + 1e6).collect();
        let (mean, m2, m3, m4) = two_pass(&xs);
        let mut one = Moments::default();
        xs.iter().for_each(|&x| one.push(x));
        let mut merged = Moments::default();
        for chunk in xs.chunks(37) {
            let mut c = Moments::default();
            chunk.iter().for_each(|&x| c.push(x));
            merged.merge(&c);
        }
        for m in [one, merged] {
            assert_eq!(m.count, 1000);
            assert!((m.mean - mean).abs() < 1e-9);
            assert!((m.m2 / m2 - 1.0).abs() < 1e-10);
            assert!((m.m3 - m3).abs() < 1e-8 * m4.sqrt() * 1000f64.sqrt());
            assert!((m.m4 / m4 - 1.0).abs() < 1e-10);
        }
    }

    #[test]
    fn variance_of_known_set() {
        // {1, 2, 3, 4}: s² = 5/3, exactly.
        let mut m = Moments::default();
        [1.0, 2.0, 3.0, 4.0].iter().for_each(|&x| m.push(x));
        assert!((m.variance() - 5.0 / 3.0).abs() < 1e-15);
        // m4 = (2·(1.5⁴ + 0.5⁴))/4 = 2.5625; se² = (2.5625 − (1/3)(25/9))/4.
        let se2: f64 = (2.5625 - (1.0 / 3.0) * (25.0 / 9.0)) / 4.0;
        assert!((m.variance_se() - se2.sqrt()).abs() < 1e-15);
    }
}
