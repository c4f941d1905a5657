//! HEALPix samplers (Górski et al. 2005, ApJ 622:759): 12·4^depth equal-area
//! pixels, through CDS's `cdshealpix` (nested scheme). `sph_coo(depth, hash,
//! dx, dy)` maps a point of a pixel's unit square to the sphere through the
//! HEALPix projection, which is equal-area, so uniform (dx, dy) is uniform on
//! the pixel.

use super::SphereSampler;
use crate::domain::PointSet;
use crate::domain::sphere::from_lonlat;
use crate::error::{Error, Result};
use crate::rng::{Stream, uniform};
use crate::sampler::MAX_N;

/// The depth with 12·4^depth = n, or an error naming the nearest valid N.
pub fn healpix_depth(n: usize, depth: Option<u8>, name: &str) -> Result<u8> {
    let valid = |d: u32| 12usize * 4usize.pow(d);
    if let Some(d) = depth {
        if n != valid(d as u32) {
            return Err(Error::param(
                "--n",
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
        "--n",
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

/// One uniform point in each HEALPix pixel.
#[derive(Debug, Clone, Copy)]
pub struct HealpixJittered {
    /// The depth, when fixed by the spec.
    pub depth: Option<u8>,
}

impl SphereSampler for HealpixRegular {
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

impl SphereSampler for HealpixJittered {
    fn spec(&self) -> String {
        match self.depth {
            Some(d) => format!("healpix-jittered:depth={d}"),
            None => "healpix-jittered".into(),
        }
    }
    fn check_n(&self, n: usize) -> Result<()> {
        healpix_depth(n, self.depth, "healpix-jittered").map(|_| ())
    }
    fn profile(&self) -> Option<crate::theory::Profile> {
        // §7.3 and Fig. 5: jittered sampling on S² has a quadratic profile.
        Some(crate::theory::Profile::Polynomial { b: 2.0 })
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
