//! Integrands on T², one file each.

pub mod disk;
pub mod gaussian;
pub mod image;
mod pixels;

pub use disk::Disk;
pub use gaussian::Gaussian;
pub use image::Image;
pub use pixels::Pixels;

use crate::params::Key;

/// The key `cx` of the centred integrands (disk, Gaussian).
pub const CX: Key = Key {
    name: "cx",
    default: "0.5",
    allowed: "",
};

/// The key `cy` of the centred integrands.
pub const CY: Key = Key {
    name: "cy",
    default: "0.5",
    allowed: "",
};
