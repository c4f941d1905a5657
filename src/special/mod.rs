//! Special functions: thin, tested wrappers of well-tested crates, plus the
//! cancellation-free and scaled forms mcvar needs.

pub mod bessel;
pub mod legendre;
pub mod quadrature;
pub mod sinc;
pub mod sph_harm;
pub mod sum;
