//! Input files: high-dynamic-range images (Radiance .hdr and OpenEXR) for the
//! `image` and `envmap` integrands (issue 7), and point sets in the txt
//! format; output files: [`output`], the one checked way every result is
//! written, and [`npy`], NumPy's array format. Every reader is bounded (issue 13): line and header caps, sizes
//! checked before decoding, and errors that echo only an excerpt.

pub mod hdr;
pub mod json;
pub mod npy;
pub mod output;
pub mod point_files;
pub mod points;

pub use hdr::{BUILTIN, BUILTIN_NAME, HdrImage, decode, load_image};

/// The key `path` of the image integrands (T²'s `image`, S²'s `envmap`).
pub const PATH_KEY: crate::params::Key = crate::params::Key {
    name: "path",
    default: "builtin:venice_sunset_1k.hdr",
    allowed: "a .hdr or .exr file; no ',' in the path",
};
