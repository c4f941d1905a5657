//! Integration domains: the torus T^d, the sphere S² and the hemisphere H².

pub mod grid;
pub mod power_diagram;
pub mod sphere;
pub mod torus;

pub use torus::PointSet;
