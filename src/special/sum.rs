//! The Neumaier-compensated sum (Neumaier 1974, "Rundungsfehleranalyse
//! einiger Verfahren zur Summation endlicher Summen", ZAMM 54): Kahan's
//! summation with the carry taken from whichever of the two operands is
//! larger, so that a term larger than the running sum loses nothing.

/// A running compensated sum: the total and its carry.
#[derive(Debug, Default, Clone, Copy)]
pub struct Sum {
    s: f64,
    c: f64,
}

impl Sum {
    /// Adds `x`.
    #[inline]
    pub fn add(&mut self, x: f64) {
        let t = self.s + x;
        if self.s.abs() >= x.abs() {
            self.c += (self.s - t) + x;
        } else {
            self.c += (x - t) + self.s;
        }
        self.s = t;
    }
    /// The compensated total.
    pub fn value(&self) -> f64 {
        self.s + self.c
    }
    /// Adds another sum's two parts, in order (its total, then its carry).
    pub fn merge(&mut self, other: &Sum) {
        self.add(other.s);
        self.add(other.c);
    }
    /// Adds `k` times another sum's two parts, in order.
    pub fn merge_scaled(&mut self, other: &Sum, k: f64) {
        self.add(k * other.s);
        self.add(k * other.c);
    }
}

#[cfg(test)]
mod tests {
    use super::Sum;

    /// 1 + 1e100 + 1 − 1e100 is 2; plain f64 summation gives 0, Kahan's
    /// (carry from the running sum only) gives 0 too (the example of
    /// Neumaier's paper).
    #[test]
    fn recovers_what_plain_and_kahan_summation_lose() {
        let mut s = Sum::default();
        for x in [1.0, 1e100, 1.0, -1e100] {
            s.add(x);
        }
        assert_eq!(s.value(), 2.0);
        let plain: f64 = [1.0, 1e100, 1.0, -1e100].iter().sum();
        assert_eq!(plain, 0.0);
    }
}
