//! Input files: high-dynamic-range images (Radiance .hdr and OpenEXR) for the
//! `image` and `envmap` integrands (issue 7).

pub mod hdr;

pub use hdr::{BUILTIN, BUILTIN_NAME, HdrImage, decode, load_image};
