//! The indicator of an axis-aligned cube on T^d (d = 1…4): a discontinuous
//! integrand whose Fourier coefficients are a separable product of sincs.

use crate::domain::torus::torus_delta;
use crate::error::{Error, Param, Result};
use crate::integrand::TorusIntegrandDescriptor;
use crate::integrand::{Concentration, Envelope, TorusIntegrand};
use crate::params::Key;
use crate::theory::IntegrandClass;
use rustfft::num_complex::Complex64;
use std::f64::consts::{PI, TAU};

/// F(x) = 1 when |x_i − c_i| < L/2 (toroidally) on every axis, else 0, on
/// T^d with d = 1…4 and 0 < L < 1: the box c + (−L/2, L/2)^d.
///
/// F factors into 1-D indicators of length L, whose coefficients are
/// ∫_{−L/2}^{L/2} e^{−2πiωt} dt = sin(πωL)/(πω) (L at ω = 0), so
/// F̂(ω) = e^{−2πiω·c}·Π_i sin(πω_iL)/(πω_i), ∫F = ∫|F|² = L^d.
/// |F̂(ω)|² ≤ L^{2d} Π_i min(1, (1/(πLω_i))²), a separable envelope
/// ([`Envelope::SincProduct`] with w = 1/L). Its radial mean decays as
/// ρ^{−(d+1)}, as for any body with a piecewise smooth boundary (the faces'
/// normals carry the slowest decay, ρ^{−2} on the axes): §6's worst case.
#[derive(Debug, Clone, Copy)]
pub struct AxisBox {
    side: f64,
    c: [f64; 4],
    dim: usize,
}

impl AxisBox {
    /// A box of side `side` centred at `c`, in d = `c.len()` dimensions.
    pub fn new(side: f64, c: &[f64]) -> Result<Self> {
        let dim = c.len();
        super::check_dim("box", dim)?;
        if !(side > 0.0 && side < 1.0) {
            return Err(Error::param(
                Param::integrand_key("box", "side"),
                crate::params::num(side),
                "a side with 0 < side < 1",
            ));
        }
        let mut centre = [0.5; 4];
        centre[..dim].copy_from_slice(c);
        Ok(AxisBox {
            side,
            c: centre,
            dim,
        })
    }

    fn centre(&self) -> &[f64] {
        &self.c[..self.dim]
    }

    /// The length of [a, b) ∩ ⋃_n (c − L/2 + n, c + L/2 + n), [a, b) ⊆
    /// [0, 1): the images n = −1, 0, 1 of c reduced to [0, 1) (see
    /// [`TorusIntegrand::box_integral`]).
    fn overlap(&self, c: f64, a: f64, b: f64) -> f64 {
        let h = 0.5 * self.side;
        let c = c.rem_euclid(1.0);
        (-1..=1)
            .map(|n| {
                let (l, r) = (c - h + n as f64, c + h + n as f64);
                (b.min(r) - a.max(l)).max(0.0)
            })
            .sum::<f64>()
    }

    /// sin(πwL)/(πw), L at w = 0.
    fn factor(&self, w: i64) -> f64 {
        if w == 0 {
            self.side
        } else {
            let x = PI * w as f64;
            (x * self.side).sin() / x
        }
    }
}

impl TorusIntegrand for AxisBox {
    fn name(&self) -> &'static str {
        DESCRIPTOR.name
    }
    fn spec(&self) -> String {
        let mut out = format!("box:side={}", crate::params::num(self.side));
        for (key, c) in super::CENTRE_KEYS.iter().zip(self.centre()) {
            out.push_str(&format!(",{}={}", key.name, crate::params::num(*c)));
        }
        out
    }
    fn dim(&self) -> usize {
        self.dim
    }
    fn value(&self, x: &[f64]) -> f64 {
        let inside = x
            .iter()
            .zip(self.centre())
            .all(|(&x, &c)| torus_delta(x, c).abs() < 0.5 * self.side);
        if inside { 1.0 } else { 0.0 }
    }
    fn integral(&self) -> f64 {
        self.side.powi(self.dim as i32)
    }
    fn l2_norm_sq(&self) -> f64 {
        self.side.powi(self.dim as i32)
    }
    fn fourier(&self, omega: &[i64]) -> Complex64 {
        let amp: f64 = omega.iter().map(|&w| self.factor(w)).product();
        let phase: f64 = omega
            .iter()
            .zip(self.centre())
            .map(|(&w, c)| w as f64 * c)
            .sum();
        Complex64::from_polar(amp, -TAU * phase)
    }
    fn power(&self, omega: &[i64]) -> f64 {
        omega.iter().map(|&w| self.factor(w).powi(2)).product()
    }
    fn envelope(&self, _rho_min: f64) -> Envelope {
        // sin²(πwL)/(πw)² ≤ min(L², 1/(πw)²) = L²·min(1, (1/(πLw))²) per axis.
        Envelope::SincProduct {
            a: self.side.powi(2 * self.dim as i32),
            w: 1.0 / self.side,
            dim: self.dim,
        }
    }
    fn class(&self) -> IntegrandClass {
        IntegrandClass::WorstCase
    }
    /// F² = F is 1 on the box of measure L^d (L < 1: no overlap with its
    /// copies): half of it holds half of ∫F², and no smaller set can.
    fn concentration(&self) -> Option<Concentration> {
        Some(Concentration::of_indicator(self.integral()))
    }
    /// C(δ) = Π_i ℓ(δ_i): the box is a product of 1-D intervals of length
    /// L, so the overlap of the box with its translate is the product of
    /// the 1-D periodic overlaps ℓ(t) = Σ_{n∈Z} max(0, L − |t + n|). With t
    /// reduced to [−½, ½] and L < 1, only n ∈ {−1, 0, 1} can contribute
    /// (|t + n| ≥ 3/2 > L otherwise).
    /// The overlap volume of the box [lo, hi) with the periodic box: per
    /// axis the length of [lo_j, hi_j) ∩ ⋃_n (c_j − s/2 + n, c_j + s/2 + n);
    /// since [lo_j, hi_j) ⊆ [0, 1) and s < 1, the images n = −1, 0, 1 of the
    /// centre reduced to [0, 1) are the only ones that can meet it, and they
    /// are disjoint.
    fn box_integral(&self, lo: &[f64], hi: &[f64]) -> Option<f64> {
        Some(
            lo.iter()
                .zip(hi)
                .zip(self.centre())
                .map(|((&a, &b), &c)| self.overlap(c, a, b))
                .product(),
        )
    }
    /// The length of [lo, hi) ∩ the periodic interval of axis `axis`: the
    /// factors of [`TorusIntegrand::box_integral`], bit for bit.
    fn axis_integral(&self, axis: usize, lo: f64, hi: f64) -> Option<f64> {
        (axis < self.dim).then(|| self.overlap(self.c[axis], lo, hi))
    }
    fn autocorrelation(&self, delta: &[f64]) -> Option<f64> {
        let l = self.side;
        Some(
            delta
                .iter()
                .map(|&t| {
                    let t = t - t.round();
                    (-1..=1)
                        .map(|n| (l - (t + n as f64).abs()).max(0.0))
                        .sum::<f64>()
                })
                .product(),
        )
    }
    fn tabulated(&self) -> bool {
        false
    }
}

/// The default side.
pub const DEFAULT_SIDE: f64 = 0.5;

/// The registry entry: a discontinuous integrand with a separable spectrum, d = 1…4.
pub const DESCRIPTOR: TorusIntegrandDescriptor = TorusIntegrandDescriptor {
    name: "box",
    summary: "indicator of the axis-aligned cube of side `side` centred at (cx[, cy, cz, cw]) on T^d, d = 1..4; F^ = product of sin(pi w L)/(pi w)",
    keys: &[
        Key {
            name: "side",
            default: "0.5",
            allowed: "0 < side < 1",
        },
        super::CX,
        super::CY,
        super::CZ,
        super::CW,
    ],
    build: |spec, dim| {
        super::check_dim("box", dim)?;
        let side = spec.f64("side", DEFAULT_SIDE)?;
        let c = super::centre(spec, dim)?;
        Ok(Box::new(AxisBox::new(side, &c[..dim])?))
    },
};
