//! Rendering ambient-occlusion images of the Cornell box (§8, Fig. 6(f)):
//! one primary ray through each pixel centre of a regular W × H grid (the
//! paper's choice, which keeps the aliasing the same for every sampler),
//! then an AO estimate at the primary hit.
//!
//! A pixel whose primary ray misses the box (the image corners look past
//! its open front) has no integrand: it is `None`, excluded from the MSE and
//! drawn black.
//!
//! Point sets. Slow samplers (CCVT: 0.1–0.7 s a realization) cannot make one
//! realization per pixel, so every sampler follows one rule: a pool of R
//! realizations r = 0..R−1, each from the stream (seed, sampler tag, N, r),
//! and pixel p uses realization p mod R with its own random rotation, from
//! the stream (seed, `cornell/<mode>/<sampler>`, N, p): a uniform rotation
//! of SO(3) in sphere mode, a uniform turn about n in hemisphere mode (the
//! folded pattern is already rotated per realization before folding). Each
//! pixel's estimate is then unbiased with the variance of one homogenized
//! realization, so E\[MSE\] = mean per-pixel variance + mean squared reference
//! error, whatever R. Pixels sharing a realization are correlated, which
//! affects only the MSE's standard error (computed as if pixels were
//! independent). Everything depends on (seed, parameters) alone.

use super::ao::{ShadingPoint, ao_hemisphere, ao_sphere, visible};
use super::cornell::{Camera, cornell_scene};
use super::raycast::Scene;
use crate::budget;
use crate::domain::PointSet;
use crate::domain::sphere::Rotation;
use crate::error::{Error, Param, Result};
use crate::rng::{stream, uniform};
use crate::sampler::sphere::{SphereSampler, sphere_sampler};
use rayon::prelude::*;
use std::f64::consts::TAU;

/// The largest image side accepted.
pub const MAX_SIDE: usize = 4096;

/// How the secondary directions are drawn (see `scene::ao`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AoMode {
    /// The paper's: a sphere pattern rotated at random, the visible half kept.
    Sphere,
    /// A folded pattern on H², turned about n at random.
    Hemisphere,
}

impl AoMode {
    /// `sphere` or `hemisphere`.
    pub fn name(self) -> &'static str {
        match self {
            AoMode::Sphere => "sphere",
            AoMode::Hemisphere => "hemisphere",
        }
    }
}

/// Everything but the sampler and N that a Cornell render depends on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CornellRecipe {
    /// Image width, pixels.
    pub width: usize,
    /// Image height, pixels.
    pub height: usize,
    /// The occlusion radius, mm (may be infinite).
    pub radius: f64,
    /// The seed of every stream.
    pub seed: u64,
    /// Secondary rays per pixel of the reference, 2k² (a k × 2k jittered grid).
    pub reference_rays: usize,
    /// The realization pool size R (see the module docs).
    pub pool: usize,
}

/// The default occlusion radius: infinite. The box is closed but for its
/// front, so a ray escapes only through the opening; every visible point
/// then has 0 < AO < 1 and the whole box is noisy, as §8 asks ("designed …
/// to enhance the noise level in the whole box"). A finite radius below the
/// box size (≈ 556 mm) would make the middle of every wall exactly 1 and
/// noise-free.
pub const DEFAULT_RADIUS: f64 = f64::INFINITY;

impl CornellRecipe {
    /// 32 × 32 pixels, 32768 reference rays (= 2·128², the paper's "32k"), pool 64.
    pub fn quick() -> Self {
        CornellRecipe {
            width: 32,
            height: 32,
            radius: DEFAULT_RADIUS,
            seed: 2015,
            reference_rays: 32768,
            pool: 64,
        }
    }

    /// 64 × 64 pixels, otherwise as [`CornellRecipe::quick`].
    pub fn full() -> Self {
        CornellRecipe {
            width: 64,
            height: 64,
            ..Self::quick()
        }
    }

    /// Checks every field.
    pub fn check(&self) -> Result<()> {
        for (name, v) in [(Param::Width, self.width), (Param::Height, self.height)] {
            if v == 0 || v > MAX_SIDE {
                return Err(Error::param(
                    name,
                    v,
                    format!("from 1 to {MAX_SIDE} pixels"),
                ));
            }
        }
        if self.radius.is_nan() || self.radius <= 0.0 {
            return Err(Error::param(
                Param::Radius,
                crate::params::num(self.radius),
                "a positive distance in mm, or inf",
            ));
        }
        self.reference_grid()?;
        if self.pool == 0 || self.pool > 4096 {
            return Err(Error::param(Param::Pool, self.pool, "from 1 to 4096"));
        }
        Ok(())
    }

    /// The reference's jittered grid (k, 2k) with 2k² = `reference_rays`.
    pub fn reference_grid(&self) -> Result<(usize, usize)> {
        let k = ((self.reference_rays / 2) as f64).sqrt().round() as usize;
        if k == 0 || k > 1024 || 2 * k * k != self.reference_rays {
            return Err(Error::param(
                Param::ReferenceRays,
                self.reference_rays,
                "2k² for k from 1 to 1024 (a k × 2k jittered grid), e.g. 32768",
            ));
        }
        Ok((k, 2 * k))
    }

    /// The pixel count W·H.
    pub fn pixels(&self) -> usize {
        self.width * self.height
    }
}

/// An AO image, row-major from the top-left; `None` where the primary ray missed.
#[derive(Debug, Clone, PartialEq)]
pub struct AoImage {
    /// Width, pixels.
    pub width: usize,
    /// Height, pixels.
    pub height: usize,
    /// The AO values.
    pub values: Vec<Option<f64>>,
}

/// The shading points of the recipe's pixels, row-major.
pub fn shading_points(scene: &Scene, recipe: &CornellRecipe) -> Vec<Option<ShadingPoint>> {
    let cam = Camera::cornell();
    (0..recipe.pixels())
        .map(|p| {
            let ray = cam.primary_ray(
                p % recipe.width,
                p / recipe.width,
                recipe.width,
                recipe.height,
            );
            scene.nearest(&ray).map(ShadingPoint::from)
        })
        .collect()
}

/// The sampler of `spec` in `mode`, checked for N: the bare pattern in
/// sphere mode (each pixel rotates it), rotated then folded in hemisphere mode.
pub fn mode_sampler(spec: &str, mode: AoMode, n: usize) -> Result<Box<dyn SphereSampler>> {
    let s = match mode {
        AoMode::Sphere => sphere_sampler(spec, false, false)?,
        AoMode::Hemisphere => sphere_sampler(spec, true, true)?,
    };
    s.check_n(n)?;
    Ok(s)
}

/// The pool of realizations r = 0..min(R, pixels) (see the module docs), in parallel.
pub fn realization_pool(
    sampler: &dyn SphereSampler,
    n: usize,
    recipe: &CornellRecipe,
) -> Result<Vec<PointSet>> {
    let tag = sampler.stream_tag();
    // A file holding R realizations pools at most R.
    let count = recipe
        .pool
        .min(recipe.pixels())
        .min(sampler.realizations(n).unwrap_or(usize::MAX));
    if count == 0 {
        return Err(Error::param(
            Param::Pool,
            0,
            format!("{} holds no realizations of N = {n}", sampler.spec()),
        ));
    }
    sampler.prepare(n, recipe.seed, count)?;
    (0..count)
        .into_par_iter()
        .map(|r| sampler.sample(n, &mut stream(recipe.seed, &tag, n as u64, r as u64)))
        .collect()
}

/// Refuses a render over the memory budget or the work cap, before the
/// reference or the pool is made: N directions per pixel (None: the
/// reference alone).
///
/// Memory: the pool, min(R, W·H) realizations of N unit vectors (3 doubles
/// each); per thread, a realization being drawn and a wrapper's copy of it
/// (rotation, fold); per pixel, its shading point (an Option of two 3-vectors,
/// 56 bytes), its AO value and the reference's (an `Option<f64>` each, 16
/// bytes). Work: a ray per direction per pixel, and the reference's rays
/// (counted even when the reference is cached).
pub fn check_budget(n: Option<usize>, recipe: &CornellRecipe) -> Result<()> {
    let pixels = recipe.pixels() as f64;
    let reference_rays = pixels * recipe.reference_rays as f64;
    let per_pixel = pixels * (56.0 + 16.0 + 16.0);
    let Some(n) = n else {
        budget::check_memory(Param::Width, recipe.width, per_pixel, "the reference image")?;
        return budget::check_work(
            Param::ReferenceRays,
            recipe.reference_rays,
            reference_rays,
            "the reference's rays",
        );
    };
    let pool = recipe.pool.min(recipe.pixels()) as f64;
    let set = budget::bytes_of::<f64>(3.0 * n as f64);
    let threads = rayon::current_num_threads() as f64;
    budget::check_memory(
        Param::N,
        n,
        pool * set + threads * 2.0 * set + per_pixel,
        &format!("the pool of {pool} realizations of N directions"),
    )?;
    budget::check_work(
        Param::N,
        n,
        pixels * n as f64 + reference_rays,
        &format!("{pixels} pixels of N rays each, and the reference's"),
    )
}

/// The AO image of sampler `spec` with N points per pixel in `mode`.
pub fn render_cornell(
    spec: &str,
    mode: AoMode,
    n: usize,
    recipe: &CornellRecipe,
) -> Result<AoImage> {
    recipe.check()?;
    let sampler = mode_sampler(spec, mode, n)?;
    check_budget(Some(n), recipe)?;
    let scene = cornell_scene()?;
    let pool = realization_pool(sampler.as_ref(), n, recipe)?;
    let rot_tag = format!("cornell/{}/{}", mode.name(), sampler.spec());
    let points = shading_points(&scene, recipe);
    let values = points
        .par_iter()
        .enumerate()
        .map(|(p, sp)| {
            sp.map(|sp| {
                let set = &pool[p % pool.len()];
                let mut rng = stream(recipe.seed, &rot_tag, n as u64, p as u64);
                let v = |w| visible(&scene, &sp, w, recipe.radius);
                match mode {
                    AoMode::Sphere => ao_sphere(sp.n, set, &Rotation::uniform(&mut rng), v),
                    AoMode::Hemisphere => ao_hemisphere(sp.n, set, TAU * uniform(&mut rng), v),
                }
            })
        })
        .collect();
    Ok(AoImage {
        width: recipe.width,
        height: recipe.height,
        values,
    })
}
