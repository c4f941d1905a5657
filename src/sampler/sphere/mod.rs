//! Samplers on the sphere S², and by folding on the hemisphere H²: the
//! [`SphereSampler`] trait, the registry, and the rotation and fold wrappers.

pub mod ccvt;
pub mod fibonacci;
pub mod fold;
pub mod healpix;
pub mod healpix_jittered;
pub mod poisson_disk;
pub mod rotate;
pub mod white;

pub use ccvt::{CcvtStats, Discrete, SphereCcvt};
pub use fibonacci::Fibonacci;
pub use fold::Folded;
pub use healpix::{HealpixRegular, healpix_depth};
pub use healpix_jittered::HealpixJittered;
pub use poisson_disk::{SpherePoissonDisk, theta_max};
pub use rotate::Rotated;
pub use white::SphereWhite;

use super::descriptor::{SphereDescriptor, key_names};
use crate::domain::PointSet;
use crate::error::{Error, Param, Result};
use crate::params::{Spec, SpecKind};
use crate::rng::Stream;
use crate::theory::ProfileClass;

pub use crate::domain::SphereDomain;

/// A sampling pattern on S² (or, folded, on H²); points are unit vectors.
pub trait SphereSampler: Send + Sync {
    /// The name of its descriptor in the registry (`jittered`): the typed
    /// handle by which studies and figures find it.
    fn name(&self) -> &'static str;
    /// Canonical spec, e.g. `healpix-jittered`; wrappers append `+rotate`, `+fold`.
    fn spec(&self) -> String;
    /// Checks that the pattern can produce exactly `n` points.
    fn check_n(&self, n: usize) -> Result<()>;
    /// One realization of `n` unit vectors.
    fn sample(&self, n: usize, rng: &mut Stream) -> Result<PointSet>;
    /// True when the pattern's statistics are invariant under rotation.
    fn homogeneous(&self) -> bool;
    /// True when every realization has the same angular spectrum (a fixed
    /// pattern, rotated or not: the spectrum is rotation-invariant), so one
    /// realization measures the mean spectrum exactly.
    fn deterministic_spectrum(&self) -> bool {
        false
    }
    /// True for white noise, whose mean angular spectrum is 1 for l ≥ 1.
    fn is_white(&self) -> bool {
        false
    }
    /// The domain.
    fn domain(&self) -> SphereDomain {
        SphereDomain::Sphere
    }
    /// The spectral profile class of §7.2, where one is known.
    fn profile(&self) -> Option<ProfileClass> {
        None
    }
    /// The stream tag; wrappers keep the inner pattern's.
    fn stream_tag(&self) -> String {
        format!("sphere/{}", self.spec())
    }
    /// How many distinct realizations the sampler holds at N: `Some(R)` for
    /// point sets read from outside mcvar (a file of R realizations), where
    /// realization r ≥ R does not exist and a study of more trials is an
    /// error or, in the recipes, runs with R; None for generators, which make
    /// as many as asked.
    fn realizations(&self, _n: usize) -> Option<usize> {
        None
    }
    /// Where the points come from when they come from outside mcvar (a
    /// file's path, a command line), for the report; None for the registered
    /// samplers.
    fn external(&self) -> Option<String> {
        None
    }
    /// A digest of the points at N when they come from a file (a hash of
    /// the file's bytes, computed while it is checked), so that a saved
    /// result keyed by it is not reused after the file changes; None for
    /// generators, whose points are a function of their spec and stream.
    fn content_digest(&self, _n: usize) -> Result<Option<u64>> {
        Ok(None)
    }
    /// Called before a study draws realizations 0..`realizations` at N
    /// under `seed`, so that a sampler that makes them all at once (a
    /// generator command run once per N) can make them; the default does
    /// nothing. Wrappers forward it.
    fn prepare(&self, _n: usize, _seed: u64, _realizations: usize) -> Result<()> {
        Ok(())
    }
    /// The only N the sampler makes, when there is one (a file holding sets
    /// of one size), so that a study may leave N out; None for the others.
    fn fixed_n(&self) -> Option<usize> {
        None
    }
}

impl SphereSampler for Box<dyn SphereSampler> {
    fn name(&self) -> &'static str {
        (**self).name()
    }
    fn spec(&self) -> String {
        (**self).spec()
    }
    fn check_n(&self, n: usize) -> Result<()> {
        (**self).check_n(n)
    }
    fn sample(&self, n: usize, rng: &mut Stream) -> Result<PointSet> {
        (**self).sample(n, rng)
    }
    fn homogeneous(&self) -> bool {
        (**self).homogeneous()
    }
    fn deterministic_spectrum(&self) -> bool {
        (**self).deterministic_spectrum()
    }
    fn is_white(&self) -> bool {
        (**self).is_white()
    }
    fn domain(&self) -> SphereDomain {
        (**self).domain()
    }
    fn profile(&self) -> Option<ProfileClass> {
        (**self).profile()
    }
    fn stream_tag(&self) -> String {
        (**self).stream_tag()
    }
    fn realizations(&self, n: usize) -> Option<usize> {
        (**self).realizations(n)
    }
    fn external(&self) -> Option<String> {
        (**self).external()
    }
    fn content_digest(&self, n: usize) -> Result<Option<u64>> {
        (**self).content_digest(n)
    }
    fn prepare(&self, n: usize, seed: u64, realizations: usize) -> Result<()> {
        (**self).prepare(n, seed, realizations)
    }
    fn fixed_n(&self) -> Option<usize> {
        (**self).fixed_n()
    }
}

impl<T: SphereSampler + ?Sized> crate::spectrum::angular_mean::SpherePoints for T {
    fn check_points(&self, n: usize) -> Result<()> {
        self.check_n(n)
    }
    fn on_hemisphere(&self) -> bool {
        self.domain() == SphereDomain::Hemisphere
    }
    fn realization(&self, n: usize, seed: u64, r: u64) -> Result<PointSet> {
        self.sample(
            n,
            &mut crate::rng::stream(seed, &self.stream_tag(), n as u64, r),
        )
    }
    fn prepare_points(&self, n: usize, seed: u64, m: usize) -> Result<()> {
        self.prepare(n, seed, m)
    }
}

/// The sphere samplers (S², and folded H²), in the order `mcvar list`, the
/// recipes and the report show them. A new sampler is a file above and one
/// line here.
pub const REGISTRY: &[SphereDescriptor] = &[
    white::DESCRIPTOR,
    healpix::DESCRIPTOR,
    healpix_jittered::DESCRIPTOR,
    fibonacci::DESCRIPTOR,
    poisson_disk::DESCRIPTOR,
    ccvt::DESCRIPTOR,
];

/// The descriptor named `name` in [`REGISTRY`].
pub fn descriptor(name: &str) -> Option<&'static SphereDescriptor> {
    REGISTRY.iter().find(|d| d.name == name)
}

/// Builds a sphere sampler from a `NAME[:key=value,...]` spec; `rotate`
/// homogenizes it by a uniform random rotation per realization; `hemisphere`
/// folds it onto H² (after the rotation). `file:…` and `cmd:…` are point
/// sets from outside ([`super::external`]; on H² their points must have z ≥ 0).
pub fn sphere_sampler(
    text: &str,
    rotate: bool,
    hemisphere: bool,
) -> Result<Box<dyn SphereSampler>> {
    let base: Box<dyn SphereSampler> = if super::external::is_external(text) {
        // A user's set on H² (z ≥ 0) is a sphere pattern that the fold
        // leaves as it is: rotate and fold homogenize it as any other.
        super::external::sphere(text, hemisphere)?
    } else {
        let mut spec = Spec::parse(SpecKind::Sampler, text)?;
        let Some(d) = descriptor(&spec.name) else {
            let names: Vec<&str> = REGISTRY.iter().map(|s| s.name).collect();
            return Err(Error::param(
                Param::Sampler,
                crate::error::excerpt(&spec.name),
                format!("one of {} on the sphere", names.join(", ")),
            ));
        };
        let base = (d.build)(&mut spec)?;
        spec.finish(&key_names(d.keys))?;
        match d.cache {
            Some(version) => Box::new(super::cache::Cached {
                inner: base,
                version,
            }),
            None => base,
        }
    };
    Ok(homogenized(base, rotate, hemisphere))
}

/// `base` as [`sphere_sampler`] runs it: rotated when `rotate`, then folded
/// onto z ≥ 0 when `hemisphere` (for a sampler built elsewhere, such as an
/// in-memory array, [`super::external::array`]).
pub fn homogenized(
    base: Box<dyn SphereSampler>,
    rotate: bool,
    hemisphere: bool,
) -> Box<dyn SphereSampler> {
    let rotated: Box<dyn SphereSampler> = if rotate {
        Box::new(Rotated { inner: base })
    } else {
        base
    };
    if hemisphere {
        Box::new(Folded { inner: rotated })
    } else {
        rotated
    }
}
