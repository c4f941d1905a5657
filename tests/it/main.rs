//! The integration tests, one module per file, in one test binary: every
//! test binary compiles its own copies of the crate's generics and links the
//! whole crate (about 67 MB each), so one binary instead of one per file is
//! built and linked once. Run one file's tests with its module path, e.g.
//! `cargo test --test it golden::` (`--release` for the heavy ones).

mod angular;
mod angular_fast;
mod anisotropy;
mod array_sampler;
mod bluenoise;
mod budget;
mod ccvt;
mod cli;
mod cornell;
mod determinism;
mod dimd;
mod discrepancy;
mod envmap;
mod external;
mod fuzz;
mod gain_figure;
mod gains;
mod golden;
mod hdr;
mod inputs;
mod integrands;
mod layering;
mod nufft;
mod outputs;
mod pcf;
mod periodogram;
mod pixels;
mod poisson_disk;
mod qmc_halton;
mod qmc_study;
mod real_space;
mod regressions;
mod resume;
mod samplers;
mod shard;
mod sobol;
mod spectra_statistics;
mod spectrum_image;
mod sph_harm;
mod sphere;
mod sphere_integrands;
mod sphere_truncation;
mod step;
mod theory;
mod trial_budget;
mod value_stability;
mod variance;
mod walsh;
mod walsh_predict;
mod with;
