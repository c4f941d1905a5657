//! E_S, the spectral term of step noise (see [`super`], "Energy"): λ times
//! the mean periodogram P(ω) = |S(ω)|²/N over 0 < |ω| ≤ ν_L, and its
//! gradient ∂|S(ω)|²/∂x_i = 4πω Im(conj S(ω) e^{−2πiω·x_i}).

use crate::spectrum::periodogram::phases;
use std::f64::consts::PI;

/// The spectral term E_S = λ · mean of P(ω) over 0 < |ω| ≤ ν_L (a half plane
/// of them: P(−ω) = P(ω)).
pub(super) struct LowFreq {
    pub(super) freqs: Vec<(usize, i64)>,
    pub(super) k: usize,
    pub(super) scale: f64,
    /// e^{−2πi a x_i} for a chunk of points, at a·CHUNK + i (real, imaginary),
    /// a = 0..=k; likewise y.
    pub(super) xr: Vec<f64>,
    pub(super) xi: Vec<f64>,
    pub(super) yr: Vec<f64>,
    pub(super) yi: Vec<f64>,
}

/// Points per block of phases in [`LowFreq`]: bounds its memory.
pub(super) const CHUNK: usize = 1024;

impl LowFreq {
    pub(super) fn new(n: usize, nu_l: f64, lambda: f64) -> Self {
        let k = nu_l.floor().max(0.0) as i64;
        let mut freqs = Vec::new();
        for a in 0..=k {
            for b in -k..=k {
                let r2 = (a * a + b * b) as f64;
                if (a > 0 || b > 0) && r2 <= nu_l * nu_l {
                    freqs.push((a as usize, b));
                }
            }
        }
        let scale = if freqs.is_empty() {
            0.0
        } else {
            lambda / (freqs.len() as f64 * n as f64)
        };
        let len = (k as usize + 1) * CHUNK;
        LowFreq {
            freqs,
            k: k as usize,
            scale,
            xr: vec![0.0; len],
            xi: vec![0.0; len],
            yr: vec![0.0; len],
            yi: vec![0.0; len],
        }
    }

    /// The phases of a chunk of at most CHUNK points.
    pub(super) fn set_phases(&mut self, pts: &[[f64; 2]]) {
        let k = self.k;
        let (mut re, mut im) = (vec![0.0; k + 1], vec![0.0; k + 1]);
        for (i, p) in pts.iter().enumerate() {
            phases(p[0], k, &mut re, &mut im);
            for a in 0..=k {
                self.xr[a * CHUNK + i] = re[a];
                self.xi[a * CHUNK + i] = im[a];
            }
            phases(p[1], k, &mut re, &mut im);
            for a in 0..=k {
                self.yr[a * CHUNK + i] = re[a];
                self.yi[a * CHUNK + i] = im[a];
            }
        }
    }

    /// The phase slices of frequency (a, b) for a chunk of `len` points, and
    /// the sign of y's imaginary part (conjugated for b < 0).
    pub(super) fn slices(&self, a: usize, b: i64, len: usize) -> ([&[f64]; 4], f64) {
        let bu = b.unsigned_abs() as usize;
        let sign = if b >= 0 { 1.0 } else { -1.0 };
        (
            [
                &self.xr[a * CHUNK..][..len],
                &self.xi[a * CHUNK..][..len],
                &self.yr[bu * CHUNK..][..len],
                &self.yi[bu * CHUNK..][..len],
            ],
            sign,
        )
    }

    /// S(ω) for every ω, and E_S.
    pub(super) fn evaluate(&mut self, pts: &[[f64; 2]], s: &mut Vec<(f64, f64)>) -> f64 {
        s.clear();
        s.resize(self.freqs.len(), (0.0, 0.0));
        if self.freqs.is_empty() {
            return 0.0;
        }
        for chunk in pts.chunks(CHUNK) {
            self.set_phases(chunk);
            let len = chunk.len();
            for (f, &(a, b)) in self.freqs.iter().enumerate() {
                let ([xr, xi, yr, yi], sign) = self.slices(a, b, len);
                // e^{−2πi(ax + by)}; four interleaved partial sums, fixed order.
                let mut acc = [[0.0f64; 2]; 4];
                let quads = len / 4;
                for q in 0..quads {
                    for (l, al) in acc.iter_mut().enumerate() {
                        let i = 4 * q + l;
                        let (ur, ui) = (yr[i], sign * yi[i]);
                        al[0] += xr[i] * ur - xi[i] * ui;
                        al[1] += xr[i] * ui + xi[i] * ur;
                    }
                }
                let mut tail = [0.0f64; 2];
                for i in 4 * quads..len {
                    let (ur, ui) = (yr[i], sign * yi[i]);
                    tail[0] += xr[i] * ur - xi[i] * ui;
                    tail[1] += xr[i] * ui + xi[i] * ur;
                }
                s[f].0 += (acc[0][0] + acc[1][0]) + (acc[2][0] + acc[3][0]) + tail[0];
                s[f].1 += (acc[0][1] + acc[1][1]) + (acc[2][1] + acc[3][1]) + tail[1];
            }
        }
        self.scale * s.iter().map(|(r, i)| r * r + i * i).sum::<f64>()
    }

    /// Adds ∂E_S/∂x_i: ∂|S(ω)|²/∂x_i = 4πω Im(conj(S(ω)) e^{−2πiω·x_i}).
    pub(super) fn gradient(&mut self, pts: &[[f64; 2]], s: &[(f64, f64)], grad: &mut [[f64; 2]]) {
        if self.freqs.is_empty() {
            return;
        }
        let c = 4.0 * PI * self.scale;
        for (chunk, gchunk) in pts.chunks(CHUNK).zip(grad.chunks_mut(CHUNK)) {
            self.set_phases(chunk);
            let len = chunk.len();
            for (&(a, b), &(sr, si)) in self.freqs.iter().zip(s) {
                let ([xr, xi, yr, yi], sign) = self.slices(a, b, len);
                let (ca, cb) = (c * a as f64, c * b as f64);
                for (i, g) in gchunk.iter_mut().enumerate() {
                    let (ur, ui) = (yr[i], sign * yi[i]);
                    let er = xr[i] * ur - xi[i] * ui;
                    let ei = xr[i] * ui + xi[i] * ur;
                    let t = sr * ei - si * er;
                    g[0] += ca * t;
                    g[1] += cb * t;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampler::torus::step::white;

    #[test]
    fn spectral_term_is_the_mean_periodogram_of_its_band() {
        let n = 300;
        let pts = white(n, 6);
        let mut low = LowFreq::new(n, 2.5, 1.0);
        // Half plane of |ω| ≤ 2.5: (0,1), (0,2) and a = 1, 2 with |b| ≤ 2 or 1.
        assert_eq!(low.freqs.len(), 2 + 5 + 3);
        let mut s = Vec::new();
        let e = low.evaluate(&pts, &mut s);
        let mut mean = 0.0;
        for &(a, b) in &low.freqs {
            let (mut re, mut im) = (0.0, 0.0);
            for p in &pts {
                let t = -2.0 * PI * (a as f64 * p[0] + b as f64 * p[1]);
                re += t.cos();
                im += t.sin();
            }
            mean += (re * re + im * im) / n as f64 / low.freqs.len() as f64;
        }
        assert!((e - mean).abs() < 1e-10 * mean, "{e} vs {mean}");
    }
}
