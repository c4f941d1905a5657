//! Variance: measured over trials (estimate), predicted from spectra (E–10), and slopes.

pub mod estimate;
pub mod moments;
pub mod predict;
pub mod predict_sphere;
pub mod real_space;
pub mod slope;
pub mod under_profile;
pub mod walsh;

pub use estimate::{Measurement, measure, measure_sphere};
pub use moments::Moments;
pub use predict::{Prediction, PredictionOptions, predict};
pub use predict_sphere::predict_sphere;
pub use real_space::{shift_variance, shift_variance_of};
pub use slope::{Slope, fit_slope};
pub use under_profile::{variance_under, variance_under_sphere_integrand};
pub use walsh::predict_walsh;
