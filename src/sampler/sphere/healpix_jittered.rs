//! Jittered sampling on S²: one uniform point in each of the 12·4^depth
//! equal-area HEALPix pixels (Górski et al. 2005, ApJ 622:759), through
//! `cdshealpix`'s `sph_coo`, which is equal-area, so a uniform point of the
//! pixel's unit square is uniform on the pixel.

use super::SphereSampler;
use super::healpix::{DEPTH_KEY, depth_key, healpix_depth};
use crate::domain::PointSet;
use crate::domain::sphere::from_lonlat;
use crate::error::Result;
use crate::rng::{Stream, uniform};
use crate::sampler::descriptor::{Cost, Descriptor, Dims, Family, SlopeCheck, SphereDescriptor};
use crate::theory::bounds::PaperBounds;
use crate::theory::profile::SpectralProfile;

/// One uniform point in each HEALPix pixel.
#[derive(Debug, Clone, Copy)]
pub struct HealpixJittered {
    /// The depth, when fixed by the spec.
    pub depth: Option<u8>,
}

impl SphereSampler for HealpixJittered {
    fn name(&self) -> &'static str {
        DESCRIPTOR.name
    }
    fn spec(&self) -> String {
        match self.depth {
            Some(d) => format!("healpix-jittered:depth={d}"),
            None => "healpix-jittered".into(),
        }
    }
    fn check_n(&self, n: usize) -> Result<()> {
        healpix_depth(n, self.depth, "healpix-jittered").map(|_| ())
    }
    fn profile(&self) -> Option<crate::theory::ProfileClass> {
        // §7.3 and Fig. 5: jittered sampling on S² has a quadratic profile.
        Some(crate::theory::ProfileClass::Polynomial { b: 2.0 })
    }
    fn sample(&self, n: usize, rng: &mut Stream) -> Result<PointSet> {
        let depth = healpix_depth(n, self.depth, "healpix-jittered")?;
        let layer = cdshealpix::nested::get(depth);
        let mut p = PointSet::with_capacity(3, n);
        for hash in 0..n as u64 {
            let (dx, dy) = (uniform(rng), uniform(rng));
            let (lon, lat) = layer.sph_coo(hash, dx, dy);
            p.coords.extend(from_lonlat(lon, lat));
        }
        Ok(p)
    }
    fn homogeneous(&self) -> bool {
        false
    }
}

/// The registry entry: Fig. 5(d), quadratic bounds.
pub const DESCRIPTOR: SphereDescriptor = Descriptor {
    name: "healpix-jittered",
    summary: "one uniform point in each equal-area HEALPix pixel",
    keys: &[DEPTH_KEY],
    valid_n: "N = 12*4^depth",
    dims: Dims::Only(2),
    cost: Cost::Fast,
    family: Family::Paper,
    cache: None,
    paper: Some(|| {
        PaperBounds::new(
            "5(d)",
            SpectralProfile::sphere_quadratic(0.6f64.sqrt(), 0.4),
            SpectralProfile::sphere_quadratic(0.2, 1.0),
        )
    }),
    slope: SlopeCheck::RATE,
    build: |spec| {
        Ok(Box::new(HealpixJittered {
            depth: depth_key(spec)?,
        }))
    },
};
