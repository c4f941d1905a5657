//! Theory of §7: spectral profiles and the convergence rates they imply.

pub mod rates;

pub use rates::{IntegrandClass, Profile, Rate, variance_rate};
