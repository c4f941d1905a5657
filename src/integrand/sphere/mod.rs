//! Integrands on S² and H², one file each, behind [`SphereIntegrand`].
//!
//! On H² an integrand F is handled through its even extension F_e(x) = F(x)
//! for z ≥ 0, F(−x) below (paper/hemisphere.md): its angular spectrum is
//! that of F_e, which has even degrees only.

pub mod cap;
pub mod envmap;
pub mod sh;

pub use cap::{Cap, HemiCap};
pub use envmap::{Envmap, EnvmapGrid, nodes_per_row};
pub use sh::{HemiSh, Sh};

use crate::domain::SphereDomain;
use crate::error::{Error, Param, Result};
use crate::params::{Spec, SpecKind, key_names};
use crate::theory::IntegrandClass;

use super::IntegrandDescriptor;

/// A function on S² (or H²) with exact integral and exact angular spectrum.
pub trait SphereIntegrand: Send + Sync {
    /// Canonical spec with every parameter.
    fn spec(&self) -> String;
    /// The domain it is defined on.
    fn domain(&self) -> SphereDomain;
    /// The name of its descriptor (`cap`): the typed handle by which
    /// studies and figures find it.
    fn name(&self) -> &'static str;
    /// F(p) at a unit vector p (on H², z ≥ 0).
    fn value(&self, p: &[f64]) -> f64;
    /// ∫F over its domain, exact.
    fn integral(&self) -> f64;
    /// The angular power spectrum P_F(l) = (1/(2l+1))Σ_m |⟨F, Y_l^m⟩|² for
    /// l = 0..=lmax (of F_e on H²), exact.
    fn angular_power(&self, lmax: usize) -> Vec<f64>;
    /// Σ_{l≥1} (2l+1) P_F(l) = ∫F² − (∫F)²/(4π) over S² (of F_e on H²), exact.
    fn spectral_energy(&self) -> f64;
    /// An upper bound on Σ_{l>lmax} (2l+1) P_F(l).
    fn tail_bound(&self, lmax: usize) -> f64;
    /// The class of §6.
    fn class(&self) -> IntegrandClass;
    /// The largest l with P_F(l) ≠ 0, for band-limited integrands.
    fn band_limit(&self) -> Option<usize> {
        None
    }
    /// Where its energy concentrates ([`crate::integrand::Concentration`]),
    /// as a fraction of its own domain (S² or H²); None only when F²
    /// integrates to 0.
    fn concentration(&self) -> Option<crate::integrand::Concentration>;
    /// True for the tabulated integrands (pixels read from a file), false
    /// for the analytic ones: the report's real-integrand section selects by it.
    fn tabulated(&self) -> bool;
}

/// A sphere integrand's descriptor; it builds on S² or H².
pub type SphereIntegrandDescriptor =
    IntegrandDescriptor<fn(&mut Spec, SphereDomain) -> Result<Box<dyn SphereIntegrand>>>;

/// The sphere integrands, in the order `mcvar list`, the recipes and the
/// report show them. A new integrand is a file here and one line below.
pub const SPHERE_INTEGRANDS: &[SphereIntegrandDescriptor] =
    &[sh::DESCRIPTOR, cap::DESCRIPTOR, envmap::DESCRIPTOR];

/// Builds a sphere or hemisphere integrand from a `NAME[:key=value,...]` spec.
pub fn sphere_integrand(text: &str, domain: SphereDomain) -> Result<Box<dyn SphereIntegrand>> {
    let mut spec = Spec::parse(SpecKind::Integrand, text)?;
    let Some(d) = SPHERE_INTEGRANDS.iter().find(|d| d.name == spec.name) else {
        let names: Vec<&str> = SPHERE_INTEGRANDS.iter().map(|s| s.name).collect();
        return Err(Error::param(
            Param::Integrand,
            crate::error::excerpt(&spec.name),
            format!("one of {} on the sphere", names.join(", ")),
        ));
    };
    let f = (d.build)(&mut spec, domain)?;
    spec.finish(&key_names(d.keys))?;
    Ok(f)
}
