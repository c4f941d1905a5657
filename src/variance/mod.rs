//! Variance: measured over trials (estimate), predicted from spectra (E–10), and slopes.

pub mod estimate;
pub mod moments;
pub mod predict;
pub mod slope;

pub use estimate::{Measurement, measure};
pub use moments::Moments;
pub use predict::{Prediction, PredictionOptions, predict};
pub use slope::{Slope, fit_slope};
