//! Integrands on T², one file each.

mod disk;
mod gaussian;
mod image;
mod pixels;

pub use disk::Disk;
pub use gaussian::Gaussian;
pub use image::Image;
pub use pixels::Pixels;
