//! HEALPix pixel centres, and what both HEALPix samplers share (Górski et al. 2005, ApJ 622:759): 12·4^depth equal-area
//! pixels, through CDS's `cdshealpix` (nested scheme). `sph_coo(depth, hash,
//! dx, dy)` maps a point of a pixel's unit square to the sphere through the
//! HEALPix projection, which is equal-area, so uniform (dx, dy) is uniform on
//! the pixel.

use super::SphereSampler;
use crate::domain::PointSet;
use crate::domain::sphere::from_lonlat;
use crate::error::{Error, Param, Result};
use crate::params::Spec;
use crate::rng::Stream;
use crate::sampler::MAX_N;
use crate::sampler::descriptor::{
    Cost, Descriptor, Dims, Family, Key, SlopeCheck, SphereDescriptor,
};

/// The depth with 12·4^depth = n, or an error naming the nearest valid N.
pub fn healpix_depth(n: usize, depth: Option<u8>, name: &str) -> Result<u8> {
    let valid = |d: u32| 12usize * 4usize.pow(d);
    if let Some(d) = depth {
        if n != valid(d as u32) {
            return Err(Error::param(
                Param::N,
                n,
                format!("{name}:depth={d} has N = {}", valid(d as u32)),
            ));
        }
        return Ok(d);
    }
    for d in 0..=10u32 {
        if valid(d) == n && n <= MAX_N {
            return Ok(d as u8);
        }
    }
    let below = (0..=10u32).map(valid).filter(|&v| v < n).max();
    let above = (0..=10u32).map(valid).find(|&v| v > n);
    let near = match (below, above) {
        (Some(b), Some(a)) => format!("the nearest valid values are {b} and {a}"),
        (None, Some(a)) => format!("the smallest valid value is {a}"),
        (Some(b), None) => format!("the largest valid value is {b}"),
        (None, None) => String::new(),
    };
    Err(Error::param(
        Param::N,
        n,
        format!("{name} needs N = 12*4^depth (12, 48, 192, 768, 3072, ...); {near}"),
    ))
}

/// The HEALPix pixel centres; deterministic.
#[derive(Debug, Clone, Copy)]
pub struct HealpixRegular {
    /// The depth, when fixed by the spec.
    pub depth: Option<u8>,
}

impl SphereSampler for HealpixRegular {
    fn name(&self) -> &'static str {
        DESCRIPTOR.name
    }
    fn spec(&self) -> String {
        match self.depth {
            Some(d) => format!("healpix-regular:depth={d}"),
            None => "healpix-regular".into(),
        }
    }
    fn check_n(&self, n: usize) -> Result<()> {
        healpix_depth(n, self.depth, "healpix-regular").map(|_| ())
    }
    fn sample(&self, n: usize, _rng: &mut Stream) -> Result<PointSet> {
        let depth = healpix_depth(n, self.depth, "healpix-regular")?;
        let layer = cdshealpix::nested::get(depth);
        let mut p = PointSet::with_capacity(3, n);
        for hash in 0..n as u64 {
            let (lon, lat) = layer.center(hash);
            p.coords.extend(from_lonlat(lon, lat));
        }
        Ok(p)
    }
    fn homogeneous(&self) -> bool {
        false
    }
    fn deterministic_spectrum(&self) -> bool {
        true
    }
}

/// The key `depth` of both HEALPix samplers.
pub const DEPTH_KEY: Key = Key {
    name: "depth",
    default: "set by N",
    allowed: "an integer from 0 to 10: N = 12*4^depth",
};

/// The key `depth` of a HEALPix spec: None when absent (N decides).
pub(crate) fn depth_key(spec: &mut Spec) -> Result<Option<u8>> {
    match spec.f64("depth", -1.0)? {
        -1.0 => Ok(None),
        d if (0.0..=10.0).contains(&d) && d.fract() == 0.0 => Ok(Some(d as u8)),
        d => Err(Error::param(
            Param::sampler_key(&spec.name, "depth"),
            d,
            "an integer from 0 to 10",
        )),
    }
}

/// The registry entry.
pub const DESCRIPTOR: SphereDescriptor = Descriptor {
    name: "healpix-regular",
    summary: "HEALPix pixel centres",
    keys: &[DEPTH_KEY],
    valid_n: "N = 12*4^depth",
    dims: Dims::Only(2),
    cost: Cost::Fast,
    family: Family::Paper,
    cache: None,
    paper: None,
    slope: SlopeCheck::RATE,
    build: |spec| {
        Ok(Box::new(HealpixRegular {
            depth: depth_key(spec)?,
        }))
    },
};
