//! Torus samplers, one file each.

pub mod bnot;
pub mod fpo;
pub mod halton;
pub mod hammersley;
pub mod jittered;
pub mod kronecker;
pub mod latin_hypercube;
pub mod pmj02;
pub mod poisson_disk;
pub mod rank1;
pub mod regular;
pub mod sobol;
pub mod step;
pub mod white;

pub use bnot::Bnot;
pub use fpo::Fpo;
pub use halton::Halton;
pub use hammersley::Hammersley;
pub use jittered::Jittered;
pub use kronecker::Kronecker;
pub use latin_hypercube::LatinHypercube;
pub use pmj02::Pmj02;
pub use poisson_disk::PoissonDisk;
pub use rank1::Rank1;
pub use regular::Regular;
pub use sobol::Sobol;
pub use step::Step;
pub use white::White;

use crate::sampler::descriptor::TorusDescriptor;

/// The torus samplers, in the order `mcvar list`, the recipes and the report
/// show them. A new sampler is a file above and one line here.
pub const REGISTRY: &[TorusDescriptor] = &[
    white::DESCRIPTOR,
    regular::DESCRIPTOR,
    jittered::DESCRIPTOR,
    latin_hypercube::DESCRIPTOR,
    poisson_disk::DESCRIPTOR,
    bnot::DESCRIPTOR,
    fpo::DESCRIPTOR,
    step::DESCRIPTOR,
    sobol::DESCRIPTOR,
    halton::DESCRIPTOR,
    hammersley::DESCRIPTOR,
    kronecker::DESCRIPTOR,
    rank1::DESCRIPTOR,
    pmj02::DESCRIPTOR,
];

/// The largest d any torus sampler is implemented in (sobol's 64): the
/// range of `--dim`, before the sampler's own limit is checked.
pub const MAX_DIM: usize = {
    let mut max = 0;
    let mut i = 0;
    while i < REGISTRY.len() {
        let m = REGISTRY[i].dims.max();
        if m > max {
            max = m;
        }
        i += 1;
    }
    max
};

/// The descriptor named `name` in [`REGISTRY`].
pub fn descriptor(name: &str) -> Option<&'static TorusDescriptor> {
    REGISTRY.iter().find(|d| d.name == name)
}
