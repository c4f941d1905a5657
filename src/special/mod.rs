//! Special functions: thin, tested wrappers of well-tested crates, plus the
//! cancellation-free forms mcvar needs.

pub mod bessel;
pub mod sinc;
