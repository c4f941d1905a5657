//! Integrands on T², one file each.

pub mod disk;
pub mod gaussian;
pub mod image;
mod pixels;

pub use disk::Disk;
pub use gaussian::Gaussian;
pub use image::Image;
pub use pixels::Pixels;
