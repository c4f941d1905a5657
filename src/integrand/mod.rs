//! Integrands with exact integrals and exact Fourier coefficients.

pub mod envelope;
pub mod half_energy;
pub mod sphere;
pub mod torus;
pub mod walsh;

use crate::error::{Error, Param, Result};
use crate::params::{Key, Spec, SpecKind, key_names};
use crate::theory::IntegrandClass;
pub use envelope::Envelope;
use rustfft::num_complex::Complex64;

/// Where an integrand's energy sits: the smallest set holding at least half
/// of ∫F² (a superlevel set of |F|, largest |F| first: the bathtub
/// principle), its measure as a fraction of the domain (the probability
/// that one uniform sample point lands in it), and the share of ∫F² it
/// holds. Every integrand reports it: in closed form (disk, cap, the narrow
/// Gaussian), by quadrature ([`half_energy`]: Y_l^m, the wide Gaussian) or
/// from its pixels (largest first, whole pixels). A Monte Carlo trial of N
/// points lands in it about N·`measure` times; when the trials of a study
/// together expect few such hits, their sample variance misses most of the
/// true variance (a heavy tail), and its z-score is meaningless: the HDR
/// map's sun is one such set (a pixel of 1024 × 512 with 75% of ∫F²), and
/// so is the disk of radius σ√(ln 2) of a Gaussian with small σ.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Concentration {
    /// The set's measure, as a fraction of the domain's.
    pub measure: f64,
    /// The share of ∫F² in it (≥ 1/2).
    pub share: f64,
}

impl Concentration {
    /// An indicator whose support has `support` (a fraction of the domain)
    /// and does not overlap its copies: F² = F, so any half of the support
    /// holds half of ∫F², and no smaller set can (F² ≤ 1). The disk, ball,
    /// box and cap share it.
    pub fn of_indicator(support: f64) -> Self {
        Concentration {
            measure: 0.5 * support,
            share: 0.5,
        }
    }

    /// From pieces (value, measure as a fraction of the domain): the
    /// largest |value| first until half of Σ value²·measure is held. None
    /// when F² integrates to 0.
    pub fn of_pieces(pieces: impl Iterator<Item = (f64, f64)>) -> Option<Self> {
        let mut p: Vec<(f64, f64)> = pieces.map(|(v, m)| (v * v, m)).collect();
        let total: f64 = p.iter().map(|(e, m)| e * m).sum();
        if total.is_nan() || total <= 0.0 {
            return None;
        }
        p.sort_by(|a, b| b.0.total_cmp(&a.0));
        let (mut held, mut measure) = (0.0, 0.0);
        for (e, m) in p {
            held += e * m;
            measure += m;
            if held >= 0.5 * total {
                break;
            }
        }
        Some(Concentration {
            measure,
            share: held / total,
        })
    }
}

/// Checks a W × H grid of pixel values (row-major): nonempty, W·H values,
/// all finite. The image integrands on T² and S² share it.
pub fn check_pixel_grid(w: usize, h: usize, values: &[f64]) -> Result<()> {
    if w == 0 || h == 0 || w.checked_mul(h) != Some(values.len()) {
        return Err(Error::param(
            Param::ImageSize,
            format!("{w} x {h} with {} values", values.len()),
            "a nonempty grid with W·H values",
        ));
    }
    if let Some(bad) = values.iter().find(|v| !v.is_finite()) {
        return Err(Error::param(Param::PixelValue, bad, "finite numbers"));
    }
    Ok(())
}

/// A function F on T^d with exact ∫F, ∫|F|² and Fourier coefficients
/// F̂(ω) = ∫ F(x) e^{−2πiω·x} dx, ω ∈ Z^d.
pub trait TorusIntegrand: Send + Sync {
    /// Canonical spec with every parameter, e.g. `disk:r=0.25,cx=0.5,cy=0.5`.
    fn spec(&self) -> String;
    /// The dimension d.
    fn dim(&self) -> usize;
    /// The name of its descriptor (`disk`): the typed handle by which
    /// studies and figures find it.
    fn name(&self) -> &'static str;
    /// F(x), x ∈ [0, 1)^d.
    fn value(&self, x: &[f64]) -> f64;
    /// ∫F = F̂(0), exact.
    fn integral(&self) -> f64;
    /// ∫|F|² = Σ_ω |F̂(ω)|² (Parseval), exact.
    fn l2_norm_sq(&self) -> f64;
    /// F̂(ω), exact.
    fn fourier(&self, omega: &[i64]) -> Complex64;
    /// |F̂(ω)|², the power spectrum P_F(ω).
    fn power(&self, omega: &[i64]) -> f64 {
        self.fourier(omega).norm_sqr()
    }
    /// A radial, decreasing bound on |F̂(ω)|² valid for |ω| ≥ `rho_min` > 0:
    /// the basis of every truncation bound.
    fn envelope(&self, rho_min: f64) -> Envelope;
    /// The integrand's class in §6, which fixes the theoretical rates.
    fn class(&self) -> IntegrandClass;
    /// Where its energy concentrates ([`Concentration`]); None only when
    /// F² integrates to 0.
    fn concentration(&self) -> Option<Concentration>;
    /// True for the tabulated integrands (pixels read from a file), false
    /// for the analytic ones: the report's real-integrand section selects by it.
    fn tabulated(&self) -> bool;
    /// C(δ) = ∫_{T^d} F(x) F(x + δ) dx, the integrand's periodic
    /// autocorrelation, when it has a closed form (None otherwise). By
    /// Parseval C(δ) = Σ_ω |F̂(ω)|² e^{2πiω·δ}: C(0) = ∫F², and the
    /// variance of a fixed point set under a uniform random shift is a
    /// double sum of C over its pairs ([`crate::variance::real_space`]).
    fn autocorrelation(&self, _delta: &[f64]) -> Option<f64> {
        None
    }
    /// ∫ F over the box Π_j [lo_j, hi_j) ⊆ [0,1)^d, exactly (up to
    /// rounding), when it has a closed form (None otherwise). The base-b
    /// Haar (Walsh) components of [`walsh::walsh_components`] are sums of
    /// squares of these over the b-adic boxes.
    fn box_integral(&self, _lo: &[f64], _hi: &[f64]) -> Option<f64> {
        None
    }
    /// ∫_lo^hi g_axis(t) dt, [lo, hi) ⊆ [0, 1), when F is a product
    /// F(x) = Π_j g_j(x_j) (None otherwise, and for axis ≥ d). Then
    /// [`TorusIntegrand::box_integral`] over Π_j [lo_j, hi_j) must be
    /// Π_j axis_integral(j, lo_j, hi_j), and the Walsh components take
    /// O(d·Σ_k b^k) of these instead of (Σ_k b^k)^d box integrals
    /// ([`walsh::projection_norm_sq`]).
    fn axis_integral(&self, _axis: usize, _lo: f64, _hi: f64) -> Option<f64> {
        None
    }
    /// Σ (∫_box F)² over the b^{l_1}·…·b^{l_d} b-adic boxes with l_j
    /// digits on coordinate j (`levels`, one per coordinate; b = `base`),
    /// when the integrand can skip the boxes on which F is constant (None
    /// otherwise). It must equal the sum of squares of
    /// [`TorusIntegrand::box_integral`] over those boxes up to rounding, and
    /// take at most [`walsh::BOUNDARY_WORK`]·Σ_j b^{l_j} box integrals (the
    /// budget of [`walsh::walsh_components`] counts on it). The disk has it.
    fn box_square_sum(&self, _base: u64, _levels: &[usize]) -> Option<f64> {
        None
    }
}

/// What an integrand is, written once in its own file: name, summary,
/// keys, and how to build it from a spec. `mcvar list`, the recipes and the
/// registry-wide tests read it; nothing else matches on its name.
#[derive(Debug, Clone, Copy)]
pub struct IntegrandDescriptor<B> {
    /// The name used on the command line.
    pub name: &'static str,
    /// One line on what it is.
    pub summary: &'static str,
    /// Its keys with their defaults.
    pub keys: &'static [Key],
    /// Builds it from a spec whose name is this one; reads (and checks) its
    /// keys. The registry rejects keys it did not read.
    pub build: B,
}

impl<B> IntegrandDescriptor<B> {
    /// `k=default (allowed), ...`.
    pub fn keys_text(&self) -> String {
        crate::params::keys_text(self.keys)
    }
}

/// A torus integrand's descriptor: `build` takes the spec and the
/// dimension d, and refuses a d it does not implement (an error naming --dim).
pub type TorusIntegrandDescriptor =
    IntegrandDescriptor<fn(&mut Spec, usize) -> Result<Box<dyn TorusIntegrand>>>;

/// The torus integrands of the paper's Fig. 6, all on T², in the order the
/// recipes and the report show them: `mcvar reproduce` runs these.
pub const PAPER_TORUS_INTEGRANDS: &[TorusIntegrandDescriptor] = &[
    torus::disk::DESCRIPTOR,
    torus::gaussian::DESCRIPTOR,
    torus::image::DESCRIPTOR,
];

/// Every torus integrand, in the order `mcvar list` shows them: the
/// paper's, then those of T^d, d = 1…4 (ball, box, product). A new integrand is a
/// file in torus/ and one line here.
pub const TORUS_INTEGRANDS: &[TorusIntegrandDescriptor] = &[
    torus::disk::DESCRIPTOR,
    torus::gaussian::DESCRIPTOR,
    torus::image::DESCRIPTOR,
    torus::ball::DESCRIPTOR,
    torus::axis_box::DESCRIPTOR,
    torus::product::DESCRIPTOR,
];

/// Builds a torus integrand on T^`dim` from a `NAME[:key=value,...]` spec.
pub fn torus_integrand(text: &str, dim: usize) -> Result<Box<dyn TorusIntegrand>> {
    let mut spec = Spec::parse(SpecKind::Integrand, text)?;
    let Some(d) = TORUS_INTEGRANDS.iter().find(|d| d.name == spec.name) else {
        let names: Vec<&str> = TORUS_INTEGRANDS.iter().map(|s| s.name).collect();
        return Err(Error::param(
            Param::Integrand,
            crate::error::excerpt(&spec.name),
            format!("one of {}", names.join(", ")),
        ));
    };
    let f = (d.build)(&mut spec, dim)?;
    spec.finish(&key_names(d.keys))?;
    Ok(f)
}

#[cfg(test)]
mod tests {
    use super::Concentration;

    #[test]
    fn concentration_takes_the_largest_pieces_until_half_the_energy() {
        // By hand: pieces (value, measure) (10, 0.01), (1, 0.49), (1, 0.5):
        // energies 1, 0.49, 0.5 of 1.99; the first alone holds 1/1.99 > 1/2.
        let c =
            Concentration::of_pieces([(1.0, 0.49), (10.0, 0.01), (-1.0, 0.5)].into_iter()).unwrap();
        assert_eq!(c.measure, 0.01);
        assert!((c.share - 1.0 / 1.99).abs() < 1e-15);
        // A constant: half the energy needs half the measure (0.25 + 0.25).
        let c = Concentration::of_pieces([(2.0, 0.25); 4].into_iter()).unwrap();
        assert_eq!((c.measure, c.share), (0.5, 0.5));
        assert!(Concentration::of_pieces([(0.0, 1.0)].into_iter()).is_none());
    }
}
