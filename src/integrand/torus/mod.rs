//! Integrands on T², one file each.

mod disk;
mod gaussian;

pub use disk::Disk;
pub use gaussian::Gaussian;
