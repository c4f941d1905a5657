//! Integration domains: the torus T^d, the sphere S² and the hemisphere H².

pub mod grid;
pub mod power_diagram;
pub mod sphere;
pub mod torus;

pub use torus::PointSet;

use serde::Serialize;

/// An integration domain: the one vocabulary for where a sampler, an
/// integrand or a study lives. Serialized (and shown) as `torus`, `sphere`,
/// `hemisphere`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Domain {
    /// The toroidal unit cube T^d.
    Torus,
    /// The unit sphere S².
    Sphere,
    /// The upper unit hemisphere H² (z ≥ 0).
    Hemisphere,
}

impl Domain {
    /// The spherical domain, for sphere and hemisphere.
    pub fn spherical(self) -> Option<SphereDomain> {
        match self {
            Domain::Torus => None,
            Domain::Sphere => Some(SphereDomain::Sphere),
            Domain::Hemisphere => Some(SphereDomain::Hemisphere),
        }
    }

    /// `torus`, `sphere` or `hemisphere`.
    pub fn as_str(self) -> &'static str {
        match self {
            Domain::Torus => "torus",
            Domain::Sphere => "sphere",
            Domain::Hemisphere => "hemisphere",
        }
    }
}

impl std::fmt::Display for Domain {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.pad(self.as_str())
    }
}

/// The spherical domains, where a spherical pattern or integrand lives: a
/// [`Domain`] that is known not to be the torus.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SphereDomain {
    /// The whole sphere S², µ = 4π.
    Sphere,
    /// The upper hemisphere z ≥ 0, µ = 2π.
    Hemisphere,
}

impl From<SphereDomain> for Domain {
    fn from(d: SphereDomain) -> Domain {
        match d {
            SphereDomain::Sphere => Domain::Sphere,
            SphereDomain::Hemisphere => Domain::Hemisphere,
        }
    }
}
