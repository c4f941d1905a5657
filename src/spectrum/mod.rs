//! Power spectra of point sets on the torus.
//!
//! - [`periodogram`]: the exact periodogram P_S(ω) = |Σ_k e^{−2πiω·s_k}|²/N on
//!   the integer grid ‖ω‖∞ ≤ K, by a separable matrix-product formulation;
//! - [`naive`]: the direct sum, one sin/cos per point and frequency: the oracle;
//! - [`nufft`]: the periodogram by a type-1 non-uniform FFT to a tolerance ε
//!   (Barnett, Magland & af Klinteberg 2019), and [`estimator`]: the choice
//!   between it and the exact kernel by a measured cost model;
//! - [`gains`]: the gain coefficients Γ_{u,κ} of a set under nested uniform
//!   scrambling (Owen 1997), by prefix counts and by the pair-count oracle;
//! - [`mean`]: the mean periodogram of a sampler over M realizations;
//! - [`radial`]: its radial mean; [`image`]: the 2-D grid as a log-scaled picture;
//! - [`SpectrumModel`]: exact mean spectra ⟨P_S(ω)⟩ of samplers (white noise,
//!   E–40 for jittered, the regular grid, Latin hypercube) and of measured grids.

pub mod angular;
pub mod angular_fast;
pub mod angular_mean;
pub mod angular_model;
pub mod estimator;
pub mod gains;
pub mod grid;
pub mod image;
pub mod jittered;
pub mod latin_hypercube;
pub mod mean;
pub mod measured;
pub mod model;
pub mod naive;
pub mod nufft;
pub mod periodogram;
pub mod radial;
pub mod regular;
pub mod white;

pub use estimator::Estimator;
pub use grid::SpectrumGrid;
pub use jittered::JitteredSpectrum;
pub use latin_hypercube::LatinHypercubeSpectrum;
pub use mean::mean_periodogram;
pub use measured::MeasuredSpectrum;
pub use model::{DualLattice2d, Form, SpectrumModel};
pub use regular::RegularSpectrum;
pub use white::WhiteSpectrum;
