//! Integration domains. Issue by issue: the torus now; the sphere and hemisphere follow.

pub mod torus;

pub use torus::PointSet;
