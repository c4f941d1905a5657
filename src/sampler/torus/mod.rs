//! Torus samplers, one file each.

mod jittered;
mod latin_hypercube;
mod regular;
mod white;

pub use jittered::Jittered;
pub use latin_hypercube::LatinHypercube;
pub use regular::Regular;
pub use white::White;
