//! Theory of §6 and §7: spectral profiles, the best- and worst-case
//! integrands, the variance a profile gives at each N, the convergence rates
//! this implies, and profile bounds on measured spectra (Figs. 4 and 5).

pub mod bounds;
pub mod profile;
pub mod rates;
pub mod variance;

pub use bounds::{Bounds, Family, MeasuredProfile, PaperBounds, fit_bounds};
pub use profile::{Space, SpectralProfile};
pub use rates::{IntegrandClass, ProfileClass, Rate, variance_rate};
pub use variance::{
    ModelIntegrand, loglog_slope, model_variance, variance_under_sphere, variance_under_torus,
};
